#!/usr/bin/env python3
"""Writes the spatial-perception figures (issue 13) into docs/results.md and the README.

    results_spatial.py flights RUN_DIR... [--check]
        the 100 flights x 3 seeds table from `batdeck-sim explore --sensors` runs (one directory
        a seed, each with its results.csv), and the README's comparison line
    results_spatial.py paths RUN_DIR [--check]
        the four-flight paths table from the run that draws docs/spatial-paths.png
    results_spatial.py current --sim BATDECK_SIM
        checks the paths section against a fresh run (ctest results.spatial_current)

(The cross-talk phantoms are a seeded test's figures: scripts/results_tests.py writes them.)

Every figure is seeded: a run repeats exactly on any machine, so --check (which ctest runs for
the paths section) fails when a page holds other figures than the runs give.
"""
import argparse
import csv
import subprocess
import sys
from collections import Counter
from pathlib import Path

from results_pages import section, wrap

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results.md"
README = ROOT / "README.md"
CONFIGS = ("us-front", "us-x4", "us-front+multiranger", "us-x2+tof")
BASELINE = "us-front"
RESAMPLES = 3000

def read_runs(dirs):
    """{config: [(seed, flight, time_s, distance_m, crashed, cause)]} over every run."""
    flights = {}
    for seed, d in enumerate(dirs, 1):
        path = Path(d) / "results.csv"
        if not path.is_file():
            sys.exit(f"results_spatial: no {path}")
        with path.open(newline="", encoding="utf-8") as f:
            for row in csv.DictReader(f):
                flights.setdefault(row["configuration"], []).append(
                    (seed, int(row["flight"]), float(row["time_s"]), float(row["distance_m"]),
                     row["end"] == "crash", row["cause"]))
    missing = [c for c in CONFIGS if c not in flights]
    if missing:
        sys.exit(f"results_spatial: the runs have no flights of {', '.join(missing)}")
    return flights


def until_crash(rows):
    d = sum(r[3] for r in rows)
    c = sum(r[4] for r in rows)
    return d / c if c else d


def flights(args):
    import numpy as np  # Debian's python3-numpy; only this section needs it

    runs = read_runs(args.dirs)
    seeds = sorted({r[0] for rows in runs.values() for r in rows})
    rng = np.random.default_rng(1)
    base = {(r[0], r[1]): r for r in runs[BASELINE]}
    head = ("| configuration | flights | crashes (95 %) | mean speed | distance until crash (95 %) | "
            "per seed " + ", ".join(map(str, seeds)) + " | vs us-front, same flights (95 %) | "
            "per seed | crashes by obstacle |")
    body = [head, "|---|---:|---|---|---|---|---|---|---|"]
    summary = []
    for name in CONFIGS:
        rows = sorted(runs[name])
        n = len(rows)
        dist = np.array([r[3] for r in rows])
        crash = np.array([r[4] for r in rows], dtype=float)
        paired = [base.get((r[0], r[1])) for r in rows]
        if any(p is None for p in paired):
            sys.exit(f"results_spatial: {name} flew flights that {BASELINE} did not")
        bdist = np.array([p[3] for p in paired])
        bcrash = np.array([p[4] for p in paired], dtype=float)
        idx = rng.integers(0, n, size=(RESAMPLES, n))
        crash_ci = np.percentile(crash[idx].mean(axis=1), [2.5, 97.5]) * 100
        boot = dist[idx].sum(axis=1) / np.maximum(crash[idx].sum(axis=1), 1)
        boot_base = bdist[idx].sum(axis=1) / np.maximum(bcrash[idx].sum(axis=1), 1)
        d_ci = np.percentile(boot, [2.5, 97.5])
        r_ci = np.percentile(boot / boot_base, [2.5, 97.5])
        value = until_crash(rows)
        ratio = value / until_crash(paired)
        per_seed = [until_crash([r for r in rows if r[0] == s]) for s in seeds]
        per_ratio = [until_crash([r for r in rows if r[0] == s]) /
                     until_crash([p for p in paired if p[0] == s]) for s in seeds]
        speed = dist.sum() / sum(r[2] for r in rows)
        causes = Counter(r[5] for r in rows if r[4])
        glass = sum(v for k, v in causes.items() if "glass" in k)
        crashes = int(crash.sum())
        counts = ", ".join(f"{k} {v}" for k, v in causes.most_common())
        is_base = name == BASELINE
        body.append(
            f"| {name} | {n} | {crashes} ({100 * crashes / n:.1f} %; {crash_ci[0]:.1f}-{crash_ci[1]:.1f} %) "
            f"| {speed:.3f} m/s | {value:,.0f} m ({d_ci[0]:,.0f}-{d_ci[1]:,.0f}) | "
            + ", ".join(f"{v:,.0f}" for v in per_seed) + " m | "
            + ("1 | " + ", ".join("1" for _ in seeds) if is_base else
               f"{ratio:.2f} ({r_ci[0]:.2f}-{r_ci[1]:.2f}) | " + ", ".join(f"{v:.2f}" for v in per_ratio))
            + f" | {counts or 'none'}; glass {glass} |")
        summary.append((name, value, ratio, crashes / n, glass, min(per_ratio)))
    if args.stamp:
        body += ["", f"Run: {args.stamp}."]
    section(RESULTS, "spatial-flights", wrap(body), args.check)
    parts = []
    for name, value, ratio, share, glass, worst in summary:
        extra = "" if name == BASELINE else f"{ratio:.2f}×, worst seed {worst:.2f}×, "
        parts.append(f"`{name}` {value:,.0f} m ({extra}{100 * share:.0f} % of flights crash"
                     + (", none on glass" if glass == 0 and name != BASELINE else "") + ")")
    line = ("Several sensors in the simulated office (`batdeck-sim explore --sensors`, "
            f"{len(runs[BASELINE])} flights over {len(seeds)} seeds, "
            "[results](docs/results.md#spatial-perception)), distance until crash:\n"
            + ", ".join(parts) + ".")
    section(README, "spatial", line, args.check)


def paths(args):
    text = (Path(args.dir) / "sensors.md").read_text(encoding="utf-8")
    rows = [line for line in text.splitlines() if line.startswith("|")]
    if len(rows) < 3:
        sys.exit(f"results_spatial: no table in {args.dir}/sensors.md")
    cols = [c.strip() for c in rows[0].strip("|").split("|")]
    keep = ["configuration", "slots", "crashes", "mean speed [m/s]", "distance until crash [m]",
            "vs us-front", "cross-talk phantoms (pipeline)"]
    try:
        at = [cols.index(k) for k in keep]
    except ValueError as e:
        sys.exit(f"results_spatial: sensors.md lost a column: {e}")
    body = ["| " + " | ".join(keep) + " |", "|" + "---|" * len(keep)]
    for line in rows[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        body.append("| " + " | ".join(cells[i] for i in at) + " |")
    section(RESULTS, "spatial-paths", "\n".join(body), args.check)


PATHS_RUN = ["explore", "--flights", "4", "--max-time", "90", "--seed", "1", "--sensors", "us-front",
             "us-front+multiranger", "us-x4", "us-x2+tof"]  # as scripts/demo.sh flies them


def current(args):
    """The check ctest runs: a fresh paths run against the page."""
    import tempfile

    args.check = True
    with tempfile.TemporaryDirectory() as tmp:
        run = subprocess.run([args.sim, *PATHS_RUN, "--no-pictures", "--out", tmp],
                             capture_output=True, text=True)
        if run.returncode != 0:
            sys.exit(f"results_spatial: {args.sim} {' '.join(PATHS_RUN)} failed:\n{run.stderr}")
        args.dir = tmp
        paths(args)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("flights")
    p.add_argument("dirs", nargs="+")
    p.add_argument("--stamp", help="the run's machine and revision, printed under the table")
    p = sub.add_parser("paths")
    p.add_argument("dir")
    p = sub.add_parser("current", help="check the paths section against a fresh run (ctest)")
    p.add_argument("--sim", required=True, help="the batdeck-sim executable")
    for p in sub.choices.values():
        p.add_argument("--check", action="store_true", help="compare, do not write")
    args = ap.parse_args()
    {"flights": flights, "paths": paths, "current": current}[args.what](args)


if __name__ == "__main__":
    main()
