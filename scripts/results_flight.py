#!/usr/bin/env python3
"""The README's in-flight comparison of the detectors, from docs/results.md's Table I section.

`scripts/results.sh explore` flies the paper's Table I (100 flights x 3 seeds, the fixed and the
adaptive detector on the same flights) and writes docs/results.md's `explore` section; this
script turns that section's per-seed tables into the README's `flight` section: every metric of
the same runs (distance until crash, crashes, phantoms, noise alarms, detections with no echo,
obstacles closer than 0.8 m not reported), for both detectors. `--check` fails when the README
holds other figures than the page (ctest `results.flight_current`).

    scripts/results_flight.py [--check] [--results docs/results.md] [--readme README.md]
"""
import argparse
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import results_pages  # noqa: E402

ROWS = {  # row label in the page's tables -> key
    "distance until crash": "until",
    "crashes": "crashes",
    "phantom detections": "phantoms",
    "noise alarms": "noise",
    "detections with no real echo in range": "no_echo",
    "obstacle < 0.8 m not reported": "near_missed",
}


def seeds_of(results):
    """Per seed: {key: (fixed, adaptive)} as the page's cells hold them."""
    text = Path(results).read_text(encoding="utf-8")
    begin, end = results_pages.markers("explore")
    if begin not in text or end not in text:
        sys.exit(f"results_flight: {results} has no 'explore' section")
    body = text.split(begin, 1)[1].split(end, 1)[0]
    seeds = []
    for part in re.split(r"^#### Seed \d+$", body, flags=re.M)[1:]:
        rows = {}
        for line in part.splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) != 3:
                continue
            label = cells[0].split(" (")[0]
            if label in ROWS:
                rows[ROWS[label]] = (cells[1], cells[2])
        if set(rows) != set(ROWS.values()):
            sys.exit(f"results_flight: a seed of {results} lacks rows {set(ROWS.values()) - set(rows)}")
        seeds.append(rows)
    if len(seeds) < 2:
        sys.exit(f"results_flight: {results} holds {len(seeds)} seeds, expected 3")
    return seeds


def number(cell):
    """The first number of a cell ('187.2 m', '57 of 100 (57 %)', '0.83 % (1255 of 152121)')."""
    m = re.search(r"[0-9][0-9,]*(?:\.[0-9]+)?", cell)
    if not m:
        sys.exit(f"results_flight: no number in '{cell}'")
    return float(m.group(0).replace(",", ""))


def percent(cell):
    m = re.search(r"\(([0-9.]+) %\)", cell) or re.search(r"([0-9.]+) %", cell)
    if not m:
        sys.exit(f"results_flight: no percentage in '{cell}'")
    return float(m.group(1))


def spread(values, digits, unit):
    lo, hi = min(values), max(values)
    a, b = f"{lo:.{digits}f}", f"{hi:.{digits}f}"
    return f"{a}{unit}" if a == b else f"{a}-{b}{unit}"


def line(seeds):
    def both(key, fmt):
        return fmt([s[key][1] for s in seeds]), fmt([s[key][0] for s in seeds])

    per_seed = lambda cells: " / ".join(f"{number(c):,.0f}" for c in cells) + " m"  # noqa: E731
    crashes = lambda cells: " / ".join(f"{percent(c):.0f}" for c in cells) + " %"  # noqa: E731

    def pct(d):
        return lambda cells: spread([number(c) for c in cells], d, " %")

    until = both("until", per_seed)
    crash = both("crashes", crashes)
    ph = both("phantoms", pct(2))
    noise = both("noise", pct(2))
    no_echo = both("no_echo", pct(2))
    near = both("near_missed", pct(2))
    n = len(seeds)
    return (
        f"In flight (`batdeck-sim explore`, the same 100 flights × {n} seeds for both detectors, "
        f"[Table I](docs/results.md#random-exploration-the-papers-table-i)), `adaptive_pipeline` "
        f"against the fixed chain, per seed: distance until crash {until[0]} against {until[1]}, "
        f"crashes {crash[0]} against {crash[1]}; phantoms (closer than every real echo) {ph[0]} "
        f"against {ph[1]}, of them noise alarms (closer than every echo above the floor's mean) "
        f"{noise[0]} against {noise[1]}; detections with no real echo in range {no_echo[0]} against "
        f"{no_echo[1]}; obstacles closer than 0.8 m not reported {near[0]} against {near[1]}."
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="fail unless the README is current")
    ap.add_argument("--results", default="docs/results.md")
    ap.add_argument("--readme", default="README.md")
    args = ap.parse_args()
    results_pages.section(args.readme, "flight", line(seeds_of(args.results)), check=args.check)


if __name__ == "__main__":
    main()
