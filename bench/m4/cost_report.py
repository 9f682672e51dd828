#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Cost table of batdeck on the emulated Cortex-M4F, from the runs of scripts/m4-cost.sh.

Inputs: the instruction-count plugin's output (regions), the cost image's semihosting output
(region names, sizeof, stack depth), the sizes of the two footprint images, and the disassembly
of the footprint image (with line numbers) for the division check.

Division check: the disassembly of batdeck_m4_footprint and batdeck_m4_footprint_adaptive (the
reference and the adaptive pipeline with the controller as firmware links them, each called once
per frame, no loop around them) is turned
into a control-flow graph per function (branches, conditional branches, CBZ/CBNZ, returns). Every
strongly connected component with a cycle is a loop; within a frame the only loops are the
per-sample (and per-group) loops. No loop may contain SDIV, UDIV or VDIV, nor call (BL) a
function that contains one (followed transitively). Divisions elsewhere are listed with their
source line: they run once per frame or per configuration.
"""

import argparse
import re
import subprocess
import sys

DIVISION = re.compile(r"^(sdiv|udiv|vdiv)")
BRANCH = re.compile(r"^(b|b(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)|cbz|cbnz)(\.[nw])?$")


def parse_counts(path):
    regions = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"region (\d+) hits (\d+) total (\d+) min (\d+) max (\d+)", line)
            if m:
                rid, hits, total, lo, hi = (int(x) for x in m.groups())
                regions[rid] = (hits, total, lo, hi)
    return regions


def parse_image_output(path):
    names, facts = {}, {}
    with open(path, errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            m = re.match(r"region (\d+) (.+)$", line)
            if m:
                names[int(m.group(1))] = m.group(2)
                continue
            m = re.match(r"(sizeof \S+|frames|stack pipeline\+controller|stack adaptive\+controller) (\d+)$", line)
            if m:
                facts[m.group(1)] = int(m.group(2))
            if line in ("PASS", "FAIL"):
                facts["verdict"] = line
    return names, facts


def section_sizes(size_tool, image):
    out = subprocess.run([size_tool, "-A", image], check=True, capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    flash = sum(v for k, v in sizes.items() if k in (".isr_vector", ".text", ".ARM.exidx", ".ARM.extab", ".init_array", ".data"))
    ram = sizes.get(".data", 0) + sizes.get(".bss", 0)
    text = sum(v for k, v in sizes.items() if k in (".isr_vector", ".text", ".ARM.exidx", ".ARM.extab"))
    return text, ram, flash


def disassemble(objdump, image):
    out = subprocess.run([objdump, "-d", "-l", "-C", "--no-show-raw-insn", image], check=True,
                         capture_output=True, text=True).stdout
    functions = {}  # start address -> (name, [(addr, mnemonic, operands, source)])
    current = None
    source = "?"
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if m:
            current = int(m.group(1), 16)
            functions[current] = (m.group(2), [])
            continue
        m = re.match(r"^(/\S+):(\d+)", line)
        if m:
            source = f"{m.group(1)}:{m.group(2)}"
            continue
        m = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if m and current is not None:
            functions[current][1].append((int(m.group(1), 16), m.group(2), m.group(3), source))
    return functions


RETURN = re.compile(r"^(pop|ldm\S*)$")


def successors(insns, k):
    """Control-flow successors (indices) of instruction k of a function, and its call target."""
    addr, mnem, ops, _ = insns[k]
    index = {a: i for i, (a, _, _, _) in enumerate(insns)}
    nxt = [k + 1] if k + 1 < len(insns) else []
    target = None
    t = re.search(r"\b([0-9a-f]{4,})\b", ops)
    if t:
        target = int(t.group(1), 16)
    if mnem.startswith("bl") and not mnem.startswith("blx") and not mnem.startswith("bls") \
            and not mnem.startswith("ble") and not mnem.startswith("blt"):
        return nxt, target  # a call: execution continues after it
    if BRANCH.match(mnem):
        succ = [index[target]] if target in index else []
        if mnem not in ("b", "b.n", "b.w"):
            succ += nxt  # conditional
        return succ, None
    if mnem.startswith("bx") or (RETURN.match(mnem) and "pc" in ops) or \
            (mnem.startswith("ldr") and ops.startswith("pc")):
        return [], None
    return nxt, None


def cycles(insns):
    """Strongly connected components with a cycle (Tarjan, iterative): the function's loops."""
    n = len(insns)
    succ = [successors(insns, k)[0] for k in range(n)]
    index, low, on, stack, out = [None] * n, [0] * n, [False] * n, [], []
    counter = 0
    for root in range(n):
        if index[root] is not None:
            continue
        work = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on[v] = True
            recurse = False
            for j in range(i, len(succ[v])):
                w = succ[v][j]
                if index[w] is None:
                    work.append((v, j + 1))
                    work.append((w, 0))
                    recurse = True
                    break
                if on[w]:
                    low[v] = min(low[v], index[w])
            if recurse:
                continue
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on[w] = False
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1 or v in succ[v]:
                    out.append(sorted(comp))
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return out


def division_check(functions):
    def divisions_in_function(start, seen):
        if start in seen or start not in functions:
            return []
        seen.add(start)
        found = []
        insns = functions[start][1]
        for k, (addr, mnem, ops, src) in enumerate(insns):
            if DIVISION.match(mnem):
                found.append((addr, mnem, src))
            _, call = successors(insns, k)
            if call is not None:
                found += divisions_in_function(call, seen)
        return found

    loops, bad, in_loops = [], [], set()
    for start, (name, insns) in functions.items():
        for comp in cycles(insns):
            lo, hi = insns[comp[0]][0], insns[comp[-1]][0]
            loops.append((lo, hi, name))
            for k in comp:
                addr, mnem, ops, src = insns[k]
                if DIVISION.match(mnem):
                    bad.append((lo, hi, addr, mnem, src))
                    in_loops.add(addr)
                _, call = successors(insns, k)
                if call is not None:  # the callee runs on every iteration
                    for d in divisions_in_function(call, set()):
                        bad.append((lo, hi) + d)
                        in_loops.add(d[0])
    others = []
    for start, (name, insns) in functions.items():
        for addr, mnem, ops, src in insns:
            if DIVISION.match(mnem) and addr not in in_loops:
                others.append((addr, mnem, name, src))
    return loops, bad, others


def short(path):
    m = re.search(r"/(include|bench|examples|tests)/(.+)$", path)
    return f"{m.group(1)}/{m.group(2)}" if m else path


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--counts", required=True)
    ap.add_argument("--runs", default=None)
    ap.add_argument("--image-output", required=True)
    ap.add_argument("--footprint", required=True)
    ap.add_argument("--footprint-base", required=True)
    ap.add_argument("--footprint-adaptive", required=True)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    ap.add_argument("--size", default="arm-none-eabi-size")
    args = ap.parse_args()

    regions = parse_counts(args.counts)
    names, facts = parse_image_output(args.image_output)
    if not regions or 1 not in regions:
        sys.exit("m4-cost: no region counts (did the plugin load?)")
    overhead = regions[1][2]  # the calibration region's minimum: marker and call overhead

    def per_frame(rid):
        hits, total, lo, hi = regions[rid]
        return total / hits - overhead, lo - overhead, hi - overhead, hits

    print(f"batdeck on the emulated Cortex-M4F (qemu-system-arm -M netduinoplus2, TCG plugin count of "
          f"executed instructions; GCC 12 -Os with the Crazyflie's flags)")
    steady = regions[10][0] if 10 in regions else 0
    print(f"{steady} golden frames of 340 samples (walls and free range) after the first one, which "
          f"seeds the filter and is measured on its own; marker overhead of {overhead} "
          f"instructions subtracted\n")
    print("| region | instructions / frame (mean) | min | max | frames |")
    print("|---|---:|---:|---:|---:|")
    order = [14, 2, 3, 4, 5, 6, 7, 8, 9, 10, 13, 11, 12]
    for rid in order:
        if rid in regions:
            mean, lo, hi, hits = per_frame(rid)
            print(f"| {names.get(rid, f'region {rid}')} | {mean:,.0f} | {lo:,} | {hi:,} | {hits} |")

    print()
    print("adaptive pipeline (learned ringdown, noise-following threshold) over the adaptive golden "
          "sequence, in order; the reference row is the baseline of the same run\n")
    print("| region | instructions / frame (mean) | min | max | frames |")
    print("|---|---:|---:|---:|---:|")
    for rid in [17, 16, 15, 20, 21, 28, 27, 18, 19, 22, 23, 24, 29, 25, 30, 26, 10]:
        if rid in regions:
            mean, lo, hi, hits = per_frame(rid)
            print(f"| {names.get(rid, f'region {rid}')} | {mean:,.0f} | {lo:,} | {hi:,} | {hits} |")
    if args.runs:
        # one run of regions 15, 16, 17, 20 or 21 per frame of the adaptive sequence, in order
        frames = []
        with open(args.runs) as f:
            for line in f:
                rid, n = (int(x) for x in line.split())
                if rid in (15, 16, 17, 20, 21):
                    frames.append((n - overhead, len(frames), rid))
        worst = sorted((x for x in frames if x[2] in (15, 16, 17)), reverse=True)[:5]
        print()
        print("most expensive frames of the adaptive sequence (adaptive + controller): " +
              ", ".join(f"frame {k} ({names.get(rid, rid).split(': ')[-1]}) {n:,}" for n, k, rid in worst))
        # one run of region 27 or 28 per frame of the burst stream, in order
        burst = []
        with open(args.runs) as f:
            for line in f:
                rid, n = (int(x) for x in line.split())
                if rid in (27, 28):
                    burst.append((n - overhead, len(burst), rid))
        if burst:
            top = sorted(burst, reverse=True)[:5]
            over = [x for x in burst if x[0] > 6500]
            over6k = [x for x in burst if x[0] > 6000]
            print("most expensive frames of the burst stream (adaptive + controller): " +
                  ", ".join(f"frame {k} {n:,}" for n, k, rid in top) +
                  f"; {len(over6k)} of {len(burst)} frames above 6,000, {len(over)} above 6,500")

    text_full, ram_full, _ = section_sizes(args.size, args.footprint)
    text_base, ram_base, _ = section_sizes(args.size, args.footprint_base)
    flash = text_full - text_base
    ram = ram_full - ram_base
    pipe = facts.get("sizeof reference_pipeline", 0)
    ctrl = facts.get("sizeof OaController", 0)
    stack = facts.get("stack pipeline+controller", 0)
    print()
    print("| footprint of reference pipeline + OaController | bytes | target |")
    print("|---|---:|---|")
    print(f"| flash (text, footprint image minus base image) | {flash:,} | <= 2,048 |")
    print(f"| RAM (data + bss, footprint image minus base image) | {ram:,} | |")
    print(f"| state: sizeof(reference_pipeline), per sensor | {pipe} | <= 700 |")
    print(f"| state: sizeof(OaController) | {ctrl} | |")
    print(f"| worst stack depth of pipeline + controller (stack painting) | {stack} | |")

    text_adaptive, ram_adaptive, _ = section_sizes(args.size, args.footprint_adaptive)
    a_flash = text_adaptive - text_base
    a_ram = ram_adaptive - ram_base
    a_pipe = facts.get("sizeof adaptive_pipeline", 0)
    a_stack = facts.get("stack adaptive+controller", 0)
    print()
    print("| footprint of adaptive pipeline + OaController | bytes | target |")
    print("|---|---:|---|")
    print(f"| flash (text, footprint image minus base image) | {a_flash:,} | |")
    print(f"| RAM (data + bss, footprint image minus base image) | {a_ram:,} | |")
    print(f"| state: sizeof(adaptive_pipeline), per sensor | {a_pipe:,} | <= 1,400 |")
    print(f"| state: sizeof(OaController) | {ctrl} | |")
    print(f"| worst stack depth of adaptive pipeline + controller (stack painting) | {a_stack} | |")

    bad = []
    for label, image in (("batdeck_m4_footprint", args.footprint),
                         ("batdeck_m4_footprint_adaptive", args.footprint_adaptive)):
        functions = disassemble(args.objdump, image)
        loops, image_bad, others = division_check(functions)
        bad += image_bad
        print()
        print(f"division check ({len(loops)} loops in {label}, calls followed):")
        if image_bad:
            for lo, hi, addr, mnem, src in image_bad:
                print(f"  FAIL: {mnem} at 0x{addr:x} inside the loop 0x{lo:x}..0x{hi:x} ({short(src)})")
        else:
            print("  no SDIV/UDIV/VDIV inside any per-sample loop")
        for lo, hi, name in sorted(loops):
            print(f"  loop 0x{lo:x}..0x{hi:x} in {name[:60]}")
        for addr, mnem, name, src in others:
            print(f"  outside loops: {mnem} at 0x{addr:x} ({short(src)})")

    headline = per_frame(10)[0] if 10 in regions else float("inf")
    worst = per_frame(10)[2] if 10 in regions else float("inf")
    a_steady = per_frame(17) if 17 in regions else (float("inf"),) * 3
    a_cal = per_frame(16) if 16 in regions else (float("inf"),) * 3
    a_harsh = per_frame(28) if 28 in regions else (float("inf"),) * 3
    a_harsh_cal = per_frame(27) if 27 in regions else (float("inf"),) * 3
    a_worst = max(a_steady[2], a_cal[2], a_harsh[2], a_harsh_cal[2])
    a_ok = a_worst <= 6500 and 0 < a_pipe <= 1400
    ok = worst <= 4800 and flash <= 2048 and pipe <= 700 and not bad and facts.get("verdict") == "PASS" \
        and a_ok
    print()
    print(f"targets: pipeline + controller {headline:,.0f} (worst {worst:,}) <= 4,800 instructions/frame: "
          f"{'met' if worst <= 4800 else 'MISSED'}; flash {flash:,} <= 2,048 B: "
          f"{'met' if flash <= 2048 else 'MISSED'}; per-sensor state {pipe} <= 700 B: "
          f"{'met' if pipe <= 700 else 'MISSED'}; no division in per-sample loops: "
          f"{'met' if not bad else 'MISSED'}; kernel == portable on every frame: "
          f"{facts.get('verdict', '?')}")
    print(f"targets: adaptive pipeline + controller {a_steady[0]:,.0f} in steady state (worst "
          f"{a_steady[2]:,}), {a_cal[0]:,.0f} during the start-up (worst {a_cal[2]:,}), burst stream "
          f"{a_harsh[0]:,.0f} (worst {max(a_harsh[2], a_harsh_cal[2]):,}) <= 6,500 "
          f"instructions/frame: {'met' if a_worst <= 6500 else 'MISSED'}; per-sensor state {a_pipe:,} "
          f"<= 1,400 B: {'met' if 0 < a_pipe <= 1400 else 'MISSED'} (the first frame after a reset, "
          f"which seeds every filter, is reported but not held to the target)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
