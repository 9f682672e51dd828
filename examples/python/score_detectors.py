#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Scores batdeck's detectors on a recording against its ground truth: the paper's fixed chain,
adaptive_pipeline (K_s 3) and adaptive_static_pipeline (K_s 8), over every frame and over the
frames the adaptive rule decided (from its calibration on).

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/score_detectors.py wall.csv
    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/score_detectors.py \\
        my-stand-recording.csv --truth-distance 2.0

The truth is the recording's own (a version-2 log's truth lines, or the FILE.truth.csv that
`batdeck-sim record --format amp --csv FILE` writes beside it), or with --truth-distance M a
static scene's: an echo at M metres in every frame (a real sensor before a wall whose distance
you measured), 13 samples wide as batdeck-replay --truth-distance takes it; a distance whose echo
does not fit the frame is refused (exit 2), as batdeck-replay refuses it. The counts are
batdeck.score_truth's, the same as batdeck-replay's summary; a truth file may leave frames out
(they are not scored), and the output says for how many frames it gives the truth.
"""

import argparse
import sys

import numpy as np

import batdeck


def static_truth(frames, distance_m, samples=340, f_op_hz=50000.0, odr_div=4):
    """An echo at distance_m in every frame, 13 samples wide around its sample (the sample
    batdeck-replay computes: distance / metres per sample + the CIC delay, rounded, in the
    recording's geometry: a log header's f_op and ODR divider). Raises ValueError when that span
    does not lie inside the frame's samples."""
    d = batdeck.ReferencePipeline(f_op_hz=f_op_hz, odr_div=odr_div).distances()
    per_sample = float(d[-1] - d[-2])
    delay = (len(d) - 1) - float(d[-1]) / per_sample
    peak = int(np.floor(distance_m / per_sample + delay + 0.5))
    if peak + 6 >= samples:
        largest = (samples - 7 - delay) * per_sample
        raise ValueError(f"--truth-distance {distance_m:g} m: its echo (samples {peak - 6}-"
                         f"{peak + 6}) lies beyond the frame's {samples} samples; the frame "
                         f"covers echoes up to {largest:.3f} m")
    return {"known": np.ones(frames, bool), "echo_present": np.ones(frames, bool),
            "first_index": np.full(frames, max(peak - 6, 0)),
            "last_index": np.full(frames, peak + 6)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", help="amplitude CSV, IQ CSV or batdeck log")
    ap.add_argument("--truth-distance", type=float, metavar="M",
                    help="a static scene's echo distance in metres (instead of the recording's "
                         "own truth)")
    ap.add_argument("--format", default="auto", choices=("auto", "amp", "iq", "log"))
    ap.add_argument("--samples", type=int, default=None,
                    help="samples per frame of a CSV (default 340; a log's header sets it)")
    args = ap.parse_args(argv)

    rec = batdeck.read_recording(args.recording, format=args.format, samples=args.samples)
    if len(rec) == 0:
        sys.exit(f"{args.recording}: no frames")
    if args.truth_distance is not None:
        if not 0.05 <= args.truth_distance <= 50.0:
            ap.error("--truth-distance must be 0.05-50 m")
        try:
            header = rec.header or {}
            truth = static_truth(len(rec), args.truth_distance, rec.samples,
                                 header.get("f_op_hz", 50000.0), header.get("odr_div", 4))
        except ValueError as e:
            ap.error(str(e))
        source = f"an echo at {args.truth_distance:.3f} m in every frame"
    elif rec.truth is not None:
        truth = rec.truth
        source = "the recording's truth"
    else:
        sys.exit(f"{args.recording}: no ground truth (a version-2 log, a FILE.truth.csv beside a "
                 "CSV, or --truth-distance M)")

    known = int(np.count_nonzero(truth["known"]))
    print(f"{args.recording}: {len(rec)} frames, against {source} (truth for {known} of "
          f"{len(rec)} frames" + (")" if known == len(rec) else "; the others are not scored)"))
    print(f"{'detector':<16} {'on the echo':>14} {'ahead':>8} {'missed':>8}"
          f" | {'adaptive rule: on the echo':>27} {'ahead':>8}")
    for name, pipeline in (("fixed", batdeck.ReferencePipeline()),
                           ("adaptive", batdeck.AdaptivePipeline()),
                           ("adaptive-static", batdeck.AdaptiveStaticPipeline())):
        out = pipeline.process_recording(rec.frames)
        s = batdeck.score_truth(out, truth)
        line = (f"{name:<16} {s['on_echo']:>5} of {s['with_echo']:<5} {s['ahead']:>8}"
                f" {s['missed']:>8}")
        if "adaptive_rule" in out:
            a = batdeck.score_truth(out, truth, frames=out["adaptive_rule"])
            line += f" | {a['on_echo']:>15} of {a['with_echo']:<8} {a['ahead']:>8}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
