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

Budgets: bench/m4/budgets.json holds every limit (today's figures + 1 % for the existing paths,
the targets of the issues); an enforced budget that is exceeded makes the exit status 1.
With --readme FILE the report's tables replace the generated section of FILE (between the
markers below); with --check-readme the section must already be what this run produced (exit
status 1 otherwise), so the committed figures cannot go stale.
"""

import argparse
import json
import re
import subprocess
import sys

DIVISION = re.compile(r"^(sdiv|udiv|vdiv)")
BRANCH = re.compile(r"^(b|b(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)|cbz|cbnz)(\.[nw])?$")


def parse_counts(path, paused=None):
    """Region counts by id; `paused` (a dict) receives each region's uncounted instructions."""
    regions = {}
    with open(path) as f:
        for line in f:
            m = re.match(r"region (\d+) hits (\d+) total (\d+) min (\d+) max (\d+)", line)
            if m:
                rid, hits, total, lo, hi = (int(x) for x in m.groups())
                regions[rid] = (hits, total, lo, hi)
            m = re.match(r"paused (\d+) total (\d+)", line)
            if m and paused is not None:
                paused[int(m.group(1))] = int(m.group(2))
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


README_BEGIN = "<!-- cost-report: begin (generated by scripts/m4-cost.sh, do not edit) -->"
README_END = "<!-- cost-report: end -->"


def fmt(x):
    return f"{x:,.0f}" if isinstance(x, float) else f"{x:,}"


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
    ap.add_argument("--budgets", default=None, help="budgets file (bench/m4/budgets.json)")
    ap.add_argument("--readme", default=None, help="Markdown file with the generated section")
    ap.add_argument("--check-readme", action="store_true",
                    help="fail when the generated section of --readme is not current")
    args = ap.parse_args()

    paused = {}
    regions = parse_counts(args.counts, paused)
    names, facts = parse_image_output(args.image_output)
    if not regions or 1 not in regions:
        sys.exit("m4-cost: no region counts (did the plugin load?)")
    overhead = regions[1][2]  # the calibration region's minimum: marker and call overhead
    by_name = {name: rid for rid, name in names.items()}

    def per_frame(rid):
        hits, total, lo, hi = regions[rid]
        return total / hits - overhead, lo - overhead, hi - overhead, hits

    md = []  # the report in Markdown: printed, and the README's generated section

    def table(rids):
        md.append("| region | instructions / frame (mean) | min | max | frames |")
        md.append("|---|---:|---:|---:|---:|")
        for rid in rids:
            if rid in regions:
                mean, lo, hi, hits = per_frame(rid)
                md.append(f"| {names.get(rid, f'region {rid}')} | {mean:,.0f} | {lo:,} | {hi:,} | {hits} |")

    def rid_of(prefix):
        return next((rid for name, rid in by_name.items() if name.startswith(prefix)), None)

    frames = regions[10][0] if 10 in regions else 0
    md.append(f"{frames} golden frames of 340 samples (walls and free range) after the first one, which "
              f"seeds the filter and is measured on its own; marker overhead of {overhead} "
              f"instructions subtracted. The amplitude rows run the same scenes as on-sensor "
              f"amplitudes (floor(|iq|), what CH_OUTPUT_AMP delivers).")
    md.append("")
    reference = [14, 2, 3, 4, 5, 6, 7, 8, 9, 10, 13]
    amplitude = [rid for rid in (rid_of("pipeline: reference_pipeline::process (on-sensor"),
                                 rid_of("pipeline: reference_pipeline::process_portable (on-sensor"),
                                 rid_of("pipeline + controller (reference, on-sensor")) if rid]
    table(reference + amplitude + [11, 12])
    ratios = []
    a_rid = rid_of("pipeline: reference_pipeline::process (on-sensor")
    ap_rid = rid_of("pipeline: reference_pipeline::process_portable (on-sensor")
    if a_rid and 8 in regions:
        a, k = per_frame(a_rid), per_frame(8)
        ratios.append(f"amplitude kernel / I/Q kernel {a[0] / k[0]:.2f} (mean), {a[2] / k[2]:.2f} (worst)")
        if ap_rid:
            p = per_frame(ap_rid)
            ratios.append(f"amplitude kernel / amplitude portable loop {a[0] / p[0]:.2f} (mean), "
                          f"{a[2] / p[2]:.2f} (worst)")
    if ratios:
        md.append("")
        md.append("Ratios in this run: " + "; ".join(ratios) + ".")

    md.append("")
    md.append("Adaptive pipeline (learned ringdown, noise-following threshold) over the adaptive golden "
              "sequence, in order, then over the burst stream; the reference row is the baseline of the "
              "same run.")
    md.append("")
    table([17, 16, 15, 20, 21, 28, 27, 18, 19, 22, 23, 24, 29, 25, 30, 26, 10])
    if args.runs:
        # one run of regions 15, 16, 17, 20 or 21 per frame of the adaptive sequence, in order
        seq = []
        burst = []
        with open(args.runs) as f:
            for line in f:
                rid, n = (int(x) for x in line.split())
                if rid in (15, 16, 17, 20, 21):
                    seq.append((n - overhead, len(seq), rid))
                if rid in (27, 28):
                    burst.append((n - overhead, len(burst), rid))
        worst = sorted((x for x in seq if x[2] in (15, 16, 17)), reverse=True)[:5]
        md.append("")
        md.append("Most expensive frames of the adaptive sequence (adaptive + controller): " +
                  ", ".join(f"frame {k} ({names.get(rid, rid).split(': ')[-1]}) {n:,}" for n, k, rid in worst) + ".")
        if burst:
            top = sorted(burst, reverse=True)[:5]
            over6k = [x for x in burst if x[0] > 6000]
            md.append("Most expensive frames of the burst stream (adaptive + controller): " +
                      ", ".join(f"frame {k} {n:,}" for n, k, rid in top) +
                      f"; {len(over6k)} of {len(burst)} frames above 6,000.")

    spatial = sorted(rid for name, rid in by_name.items() if name.startswith("spatial:"))
    if spatial:
        md.append("")
        md.append("Spatial perception (issue 13): four ICU-30201s in a SensorArray (one pipeline and "
                  "cross-talk gate each), the Multi-ranger's four ToF ranges, the obstacle picture and "
                  "the direction-aware controller; one row per 30 ms period (not per frame). State: "
                  f"{facts.get('sizeof spatial_reference', 0):,} B with reference pipelines, "
                  f"{facts.get('sizeof spatial_adaptive', 0):,} B with adaptive ones (array, four "
                  "pipelines, picture, controller, the shared 1,360 B frame buffer)" +
                  (f"; pitch-catch {facts['sizeof spatial_pitch_catch']:,} B with reference "
                   "pipelines (four listen pipelines, the bistatic geometry and four more picture "
                   "sources on top)" if "sizeof spatial_pitch_catch" in facts else "") + ".")
        md.append("The test port's frame copies (a memcpy standing in for the deck's SPI DMA, which "
                  "moves the frames on the drone without the CPU) are not counted: the plugin pauses "
                  "the region around them; their last column says what they would add.")
        md.append("")
        unpaused = [names.get(rid, str(rid)) for rid in spatial
                    if rid in regions and "fusion alone" not in names.get(rid, "") and
                    paused.get(rid, 0) == 0]
        if unpaused:  # the port's copies would be counted as the pipelines' work
            sys.exit("m4-cost: no paused port copies in " + "; ".join(unpaused) +
                     " (does the plugin know the pause markers 62/63?)")
        md.append("| region | instructions / period (mean) | min | max | periods | port copies, not counted (mean) |")
        md.append("|---|---:|---:|---:|---:|---:|")
        for rid in spatial:
            if rid in regions:
                mean, lo, hi, hits = per_frame(rid)
                copies = paused.get(rid, 0) / hits
                md.append(f"| {names.get(rid, f'region {rid}')} | {mean:,.0f} | {lo:,} | {hi:,} | "
                          f"{hits} | {copies:,.0f} |")

    text_full, ram_full, _ = section_sizes(args.size, args.footprint)
    text_base, ram_base, _ = section_sizes(args.size, args.footprint_base)
    text_adaptive, ram_adaptive, _ = section_sizes(args.size, args.footprint_adaptive)
    sizes = {
        "flash reference": text_full - text_base,
        "state reference": facts.get("sizeof reference_pipeline", 0),
        "flash adaptive": text_adaptive - text_base,
        "state adaptive": facts.get("sizeof adaptive_pipeline", 0),
        "state spatial reference": facts.get("sizeof spatial_reference", 0),
        "state spatial adaptive": facts.get("sizeof spatial_adaptive", 0),
    }
    ctrl = facts.get("sizeof OaController", 0)
    md.append("")
    md.append("| footprint (pipeline + OaController) | reference | adaptive |")
    md.append("|---|---:|---:|")
    md.append(f"| flash (text, footprint image minus base image) | {sizes['flash reference']:,} | {sizes['flash adaptive']:,} |")
    md.append(f"| RAM (data + bss, footprint image minus base image) | {ram_full - ram_base:,} | {ram_adaptive - ram_base:,} |")
    md.append(f"| state: sizeof(pipeline), per sensor | {sizes['state reference']:,} | {sizes['state adaptive']:,} |")
    md.append(f"| state: sizeof(OaController) | {ctrl} | {ctrl} |")
    md.append(f"| worst stack depth of pipeline + controller (stack painting) | "
              f"{facts.get('stack pipeline+controller', 0)} | {facts.get('stack adaptive+controller', 0)} |")

    bad = []
    loops_total = 0
    division_lines = []
    for label, image in (("batdeck_m4_footprint", args.footprint),
                         ("batdeck_m4_footprint_adaptive", args.footprint_adaptive)):
        functions = disassemble(args.objdump, image)
        loops, image_bad, others = division_check(functions)
        bad += image_bad
        loops_total += len(loops)
        division_lines.append(f"division check ({len(loops)} loops in {label}, calls followed):")
        if image_bad:
            for lo, hi, addr, mnem, src in image_bad:
                division_lines.append(f"  FAIL: {mnem} at 0x{addr:x} inside the loop 0x{lo:x}..0x{hi:x} ({short(src)})")
        else:
            division_lines.append("  no SDIV/UDIV/VDIV inside any per-sample loop")
        for lo, hi, name in sorted(loops):
            division_lines.append(f"  loop 0x{lo:x}..0x{hi:x} in {name[:60]}")
        for addr, mnem, name, src in others:
            division_lines.append(f"  outside loops: {mnem} at 0x{addr:x} ({short(src)})")
    md.append("")
    md.append(f"Division check: {'FAILED, see the output of scripts/m4-cost.sh' if bad else 'no SDIV, UDIV or VDIV'} "
              f"in the per-sample loops of either footprint image (calls followed).")

    # Budgets (bench/m4/budgets.json).
    failed = []
    if args.budgets:
        with open(args.budgets) as f:
            budgets = json.load(f)
        md.append("")
        md.append("Budgets (bench/m4/budgets.json; regression: main's figure + 1 %):")
        md.append("")
        md.append("| budget | measured | limit | baseline | status |")
        md.append("|---|---:|---:|---:|---|")
        for b in budgets.get("regions", []) + budgets.get("sizes", []):
            enforced = b.get("enforced", True)
            if "region" in b:
                rid = by_name.get(b["region"])
                if rid is None or rid not in regions:
                    failed.append(f"budget region not measured: {b['region']}")
                    continue
                mean, lo, hi, hits = per_frame(rid)
                value = mean if b["stat"] == "mean" else hi
                label = f"{b['region']}, {b['stat']}"
            else:
                value = sizes[b["size"]]
                label = f"{b['size']} (bytes)"
            ok = value <= b["max"]
            status = "met" if ok else ("EXCEEDED" if enforced else "not met (not enforced yet)")
            kind = b.get("kind", "")
            md.append(f"| {label} ({kind}) | {fmt(value)} | {b['max']:,} | {b.get('baseline', 0):,} | {status} |")
            if not ok and enforced:
                failed.append(f"{label}: {fmt(value)} > {b['max']:,}")
    if bad:
        failed.append("a division instruction in a per-sample loop")
    if facts.get("verdict") != "PASS":
        failed.append("the cost image's kernels and portable loops disagree (or it did not finish)")

    print("batdeck on the emulated Cortex-M4F (qemu-system-arm -M netduinoplus2, TCG plugin count of "
          "executed instructions; GCC 12 -Os with the Crazyflie's flags)\n")
    print("\n".join(md))
    print()
    print("\n".join(division_lines))
    print()
    if failed:
        print("m4-cost: FAILED")
        for f in failed:
            print(f"  {f}")
    else:
        print("m4-cost: every enforced budget met")

    status = 1 if failed else 0
    if args.readme:
        with open(args.readme) as f:
            text = f.read()
        if README_BEGIN not in text or README_END not in text:
            print(f"m4-cost: {args.readme} has no generated section ({README_BEGIN} ... {README_END})")
            return 1
        before = text[:text.index(README_BEGIN) + len(README_BEGIN)]
        after = text[text.index(README_END):]
        new = before + "\n\n" + "\n".join(md) + "\n\n" + after
        if args.check_readme:
            if new != text:
                print(f"m4-cost: the figures in {args.readme} are stale: run scripts/m4-cost.sh "
                      f"(it rewrites them) and commit the file")
                status = 1
            else:
                print(f"m4-cost: the figures in {args.readme} are current")
        elif new != text:
            with open(args.readme, "w") as f:
                f.write(new)
            print(f"m4-cost: wrote the figures into {args.readme}")
    return status


if __name__ == "__main__":
    sys.exit(main())
