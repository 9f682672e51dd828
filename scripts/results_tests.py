#!/usr/bin/env python3
"""Writes the figures that batdeck's seeded tests print into docs/results.md and the README.

- the detectors' rates (tests/pipeline/adaptive_real_test.cpp, adaptive_pipeline_test.cpp):
  results.md's tables and the README's summary;
- the real-sensor profile's statistics against SPEC.md's table (tests/sim/real_sensor_test.cpp);
- the cross-talk phantoms over 20 seeds (tests/sim/spatial_test.cpp).

The tests pin these figures and are seeded, so they do not depend on the machine: with --check
this script fails when a page holds other figures than the tests print, which ctest runs
(results.tests_current) so that the pages cannot go stale.

    scripts/results_tests.py --tests build/dev/tests/batdeck_tests [--check] [--root DIR]
"""
import argparse
import re
import subprocess
import sys
from pathlib import Path

from results_pages import section, wrap

FILTER = ("*AdaptiveRealProfile*:*AdaptiveConditions*:RealSensor.EveryPresetMatchesTheTableOverSeeds:"
          "Crosstalk.TheComputedScheduleKeepsPhantomsUnderHalfAPercentOverTwentySeeds")
NUM = r"\s*([0-9.]+)"
# circular 2.0 m (3.3) 4.8 Hz adaptive K_s=3 on wall 100.0 % (worst  99.0, 95 %  99.8-100.0) |
#   ahead  0.05 % (worst  1.00, 0.00-0.15) | behind  0.0 % | missed  0.0 % (worst  0.0) |
#   no-echo det  0.0 %
REAL = re.compile(
    r"^(?P<rec>(circular|horizontal) [0-9.]+ m \((?P<ratio>[0-9.]+)\)) (?P<hz>[0-9.]+) Hz "
    r"(?P<det>adaptive K_s=\d+|fixed)\s+on wall" + NUM + r" % \(worst" + NUM + r", 95 %" + NUM +
    r"-" + NUM + r"\) \| ahead" + NUM + r" % \(worst" + NUM + r"," + NUM + r"-" + NUM +
    r"\) \| behind" + NUM + r" % \| missed" + NUM + r" % \(worst" + NUM + r"\) \| no-echo det" +
    NUM + r" %$")
REAL_FIELDS = ("wall", "wall_worst", "wall_lo", "wall_hi", "ahead", "ahead_worst", "ahead_lo",
               "ahead_hi", "behind", "missed", "missed_worst", "noecho")
# floor 4000 AU, ringdown 50 samples, bursts 15 %: adaptive false alarms 1.42 % (worst 3.33),
#   detection 96.2 % (worst 90.0); fixed 100.00 % (worst 100.00), 0.0 % (worst 0.0)
IQ = re.compile(
    r"^floor (?P<floor>\d+) AU, ringdown (?P<ring>\d+) samples, bursts (?P<bursts>\d+) %: "
    r"adaptive false alarms" + NUM + r" % \(worst" + NUM + r"\), detection" + NUM + r" % \(worst" +
    NUM + r"\); fixed" + NUM + r" % \(worst" + NUM + r"\)," + NUM + r" % \(worst" + NUM + r"\)$")
IQ_FIELDS = ("fa", "fa_worst", "det", "det_worst", "fixed_fa", "fixed_fa_worst", "fixed_det",
             "fixed_det_worst")
LABEL = {"circular": "circular horn", "horizontal": "horizontal horn"}
# profile circular 2.0 m: floor 4407 echo_p10 11650 ... ahead_peak 6321
PROFILE = re.compile(r"^profile ((?:circular|horizontal) [0-9.]+ m): (.*)$")
# SPEC.md "Real sensors": floor, raw echo p10 / p50 / p90, echo/floor, noise peak ahead (K_s 3)
SPEC = {
    "circular 2.0 m": (4456, 12100, 14800, 17000, 3.3, 6377),
    "circular 2.5 m": (4508, 8800, 11300, 13900, 2.5, 6437),
    "horizontal 2.0 m": (5670, 8200, 11600, 13900, 2.0, 8616),
    "horizontal 2.5 m": (5081, 2600, 9700, 11500, 1.9, 7938),
}
CROSSTALK = re.compile(
    r"cross-talk phantoms over 20 seeds: computed (\d+) / (\d+), trusted (\d+) \(worst seed "
    r"([0-9.]+)\); all together (\d+) / (\d+), trusted (\d+) \(per seed mean ([0-9.]+), 95 % "
    r"interval ([0-9.-]+)-([0-9.]+), lowest ([0-9.]+)\)")


def run_tests(exe):
    out = subprocess.run([exe, f"--gtest_filter={FILTER}"], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"results_tests: {exe} failed (exit {out.returncode}):\n{out.stdout[-2000:]}")
    real, iq, profile = {}, [], {}
    m = CROSSTALK.search(out.stdout)
    if not m:
        sys.exit(f"results_tests: {exe} printed no cross-talk figures (its format changed?)")
    crosstalk = [float(v) for v in m.groups()]
    for line in out.stdout.splitlines():
        m = PROFILE.match(line.strip())
        if m:
            f = m[2].split()
            profile[m[1]] = {f[i]: float(f[i + 1]) for i in range(0, len(f), 2)}
            continue
        m = REAL.match(line.strip())
        if m:
            values = dict(zip(REAL_FIELDS, (float(v) for v in m.groups()[5:])))
            real[(m["rec"], m["hz"], m["det"])] = values
            continue
        m = IQ.match(line.strip())
        if m:
            values = dict(zip(IQ_FIELDS, (float(v) for v in m.groups()[3:])))
            values.update(floor=int(m["floor"]), ring=int(m["ring"]), bursts=int(m["bursts"]))
            iq.append(values)
    if not real or not iq or len(profile) != len(SPEC):
        sys.exit(f"results_tests: missing rows in the output of {exe} (its format changed?)")
    return real, iq, profile, crosstalk


def pct(v):
    """A rate as the README shows it: whole percent, one decimal just below 100 or below 1."""
    if 99.0 <= v < 100.0 or 0.0 < v < 1.0:
        return f"{v:.1f}".rstrip("0").rstrip(".")
    return f"{v:.0f}"


def tables(real, iq):
    recordings = list(dict.fromkeys(k[0] for k in real))
    rates = sorted({k[1] for k in real}, key=float)
    detectors = list(dict.fromkeys(k[2] for k in real))
    # the frame rates give the same figures (the profile's correlations are per frame): say so
    # only when it holds, else show every rate
    same = all(real[(r, rates[0], d)] == real[(r, hz, d)] for r in recordings for hz in rates
               for d in detectors if (r, hz, d) in real)
    shown = rates[:1] if same else rates
    doc, readme = [], []
    rate_words = " and ".join(f"{float(hz):g} Hz" for hz in rates)
    doc.append(f"Measured at {rate_words}: "
               + ("every frame rate gives the same figures (the profile's correlations are per "
                  "frame, and the detector counts frames)." if same else "the figures differ "
                  "by frame rate; each is shown."))
    for d in detectors:
        if d == "fixed":
            continue
        ks = d.split("=")[1]
        name = "adaptive_static_pipeline" if ks == "8" else "adaptive_pipeline"
        doc += ["", f"`{name}` (K_s = {ks}):", "",
                "| recording (echo/floor) | frame rate | on wall: mean (worst; 95 %) | ahead: mean "
                "(worst; 95 %) | missed: mean (worst) | behind | no-echo det. |",
                "|---|---|---|---|---|---|---|"]
        for r in recordings:
            for hz in shown:
                v = real[(r, hz, d)]
                doc.append(
                    f"| {r} | {'any' if same else f'{float(hz):g} Hz'} | {v['wall']:.1f} % ({v['wall_worst']:.1f}; "
                    f"{v['wall_lo']:.1f}-{v['wall_hi']:.1f}) | {v['ahead']:.2f} % "
                    f"({v['ahead_worst']:.2f}; {v['ahead_lo']:.2f}-{v['ahead_hi']:.2f}) | "
                    f"{v['missed']:.1f} % ({v['missed_worst']:.1f}) | {v['behind']:.1f} % | "
                    f"{v['noecho']:.1f} % |")
    fixed = [real[(r, rates[0], "fixed")] for r in recordings if (r, rates[0], "fixed") in real]
    doc += ["", "The fixed chain (`reference_pipeline`, threshold 6000) on the same frames: on the "
            "wall in " + ", ".join(f"{v['wall']:.1f} %" for v in fixed) + " of the frames (in the "
            "order above), ahead of it in " + ", ".join(f"{v['ahead']:.1f} %" for v in fixed) + "."]
    iq_doc = ["I/Q, the simulator's noisy sensor (`tests/pipeline/adaptive_pipeline_test.cpp`: "
            "floors 4-6k, ±25 % level variation along the frame, motor-noise bursts, 20-60-sample "
            "ringdown), 20 seeds, an echo in view from frame 0 (no free-space start), then 300 "
            "target-free frames and five echoes 6 dB above the local noise peaks:", "",
            "| condition | adaptive false alarms: mean (worst) | adaptive detection: mean (worst) "
            "| fixed false alarms: mean (worst) | fixed detection: mean (worst) |",
            "|---|---|---|---|---|"]
    for v in iq:
        iq_doc.append(f"| {v['floor'] // 1000}k floor, {v['ring']}-sample ringdown, bursts "
                   f"{v['bursts']} % | {v['fa']:.2f} % ({v['fa_worst']:.2f}) | {v['det']:.1f} % "
                   f"({v['det_worst']:.1f}) | {v['fixed_fa']:.1f} % ({v['fixed_fa_worst']:.1f}) | "
                   f"{v['fixed_det']:.1f} % ({v['fixed_det_worst']:.1f}) |")
    # the README's summary: on the wall mean / worst seed, ahead in the worst seed
    k3, k8 = "adaptive K_s=3", "adaptive K_s=8"
    readme += ["| recording (echo/floor) | `adaptive_pipeline` (K_s 3) | "
               "`adaptive_static_pipeline` (K_s 8) | fixed 6000 |", "|---|---|---|---|"]
    for r in recordings:
        cells = []
        for d in (k3, k8):
            v = real[(r, rates[0], d)]
            cells.append(f"{pct(v['wall'])} / {pct(v['wall_worst'])} %, ahead "
                         f"{pct(v['ahead_worst'])} %")
        f = real[(r, rates[0], "fixed")]
        cells.append(f"{pct(f['wall'])} %, ahead {pct(f['ahead'])} %")
        kind, rest = r.split(" ", 1)
        readme.append(f"| {LABEL[kind]} {rest} | " + " | ".join(cells) + " |")
    return wrap(doc), wrap(iq_doc), "\n".join(readme)


def profile_table(profile):
    names = list(SPEC)
    k = lambda v: f"{v / 1000:.1f}"  # noqa: E731 - thousands, one decimal

    def row(label, cell):
        return f"| {label} | " + " | ".join(cell(profile[n], SPEC[n]) for n in names) + " |"

    body = ["| | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|",
            row("floor median (table)", lambda p, t: f"{p['floor']:.0f} ({t[0]})"),
            row("echo p10/p50/p90 (table)", lambda p, t:
                f"{k(p['echo_p10'])}/{k(p['echo_p50'])}/{k(p['echo_p90'])}k "
                f"({k(t[1])}/{k(t[2])}/{k(t[3])}k)"),
            row("echo / floor (table)", lambda p, t: f"{p['echo_to_floor']:.2f} ({t[4]})"),
            row("width at half height (table 9-13)", lambda p, t: f"{p['width']:.0f}"),
            row("noise p10/p90/p99 × median (table 0.65/1.5/2.0)",
                lambda p, t: f"{p['p10']:.2f}/{p['p90']:.2f}/{p['p99']:.2f}"),
            row("spread × median (~0.35)", lambda p, t: f"{p['spread']:.2f}"),
            row("fast lag-1 / lag-2 (0.8 / 0.5)", lambda p, t: f"{p['fast1']:.2f} / {p['fast2']:.2f}"),
            row("slow lag-1 (0.01-0.09)", lambda p, t: f"{p['slow1']:.2f}"),
            row("per-sample means spread (150-550)", lambda p, t: f"{p['means_sd']:.0f}"),
            row("blanking max 0-13 (800-950)", lambda p, t: f"{p['blank_max']:.0f}"),
            row("ringdown tail peak / sample (6.4-7.9k / 20-29)",
                lambda p, t: f"{p['tail_peak']:.0f} / {p['tail_index']:.0f}"),
            row("noise peak ahead of the echo after K_s = 3 (table)",
                lambda p, t: f"{p['ahead_peak']:.0f} ({t[5]})")]
    return "\n".join(body)


def crosstalk_table(c):
    cp, cm, ct, cworst, ap, am, at = c[:7]
    mean, lo, hi, lowest = (v * 100 for v in c[7:])
    # with no phantom among n measurements the rule of three bounds the rate at 3 / n (95 %)
    bound = f"0 %; < {300 / cm:.2f} % at 95 %, rule of three" if cp == 0 else f"{100 * cp / cm:.2f} %"
    ratio = (ap / am) / (3 / cm) if cp == 0 else (ap / am) / (cp / cm)
    body = [
        "| schedule | ultrasound measurements | cross-talk phantoms (pipeline) | trusted after the "
        "gate | worst seed | per-seed mean, 95 % interval |",
        "|---|---:|---:|---:|---:|---|",
        f"| computed (`us-x4`: one sensor per slot) | {cm:,.0f} | {cp:,.0f} ({bound}) | {ct:,.0f} "
        f"| {cworst * 100:.2f} % | - |",
        f"| all together (`us-x4:all`) | {am:,.0f} | {ap:,.0f} ({100 * ap / am:.1f} %) | {at:,.0f} "
        f"({100 * at / am:.1f} %) | lowest {lowest:.1f} % | {mean:.1f} %, {lo:.1f}-{hi:.1f} % |",
        "",
        f"All together against the computed schedule: {ratio:,.0f}x"
        + (" its 95 % upper bound" if cp == 0 else "") + " (the target: >= 10x).",
    ]
    return wrap(body)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tests", required=True, help="the batdeck_tests executable")
    ap.add_argument("--root", default=Path(__file__).resolve().parent.parent, type=Path)
    ap.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args()
    real, iq, profile, crosstalk = run_tests(args.tests)
    doc, iq_doc, readme = tables(real, iq)
    section(args.root / "docs" / "results.md", "detectors", doc, args.check)
    section(args.root / "docs" / "results.md", "detectors-iq", iq_doc, args.check)
    section(args.root / "README.md", "detectors", readme, args.check)
    section(args.root / "docs" / "results.md", "profile", profile_table(profile), args.check)
    section(args.root / "docs" / "results.md", "crosstalk", crosstalk_table(crosstalk), args.check)


if __name__ == "__main__":
    main()
