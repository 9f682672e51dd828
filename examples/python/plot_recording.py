#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Plots a recording with the batdeck module: a range-time image of the filtered magnitude with
the detections and where it exceeds the threshold, one frame's filtered magnitude against its
threshold, and the distance and velocity against time.

    PYTHONPATH=build/dev/python /usr/bin/python3 examples/python/plot_recording.py \\
        examples/data/synthetic-flight.log --out recording.png [--detector adaptive]

The frames go through the firmware's pipeline (batdeck.ReferencePipeline, or
batdeck.AdaptivePipeline) and controller (batdeck.Controller) as batdeck-replay runs them: with a
log's timestamps, process_recording keeps the sensing loop's clock (a frame that repeats the
previous timestamp is stale and not processed) and gives the loop's time steps to the controller.
"""

import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import batdeck  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording", help="amplitude CSV, IQ CSV or batdeck log")
    ap.add_argument("--out", default="recording.png", help="PNG to write")
    ap.add_argument("--detector", choices=("fixed", "adaptive"), default="fixed")
    ap.add_argument("--format", default="auto", choices=("auto", "amp", "iq", "log"))
    ap.add_argument("--samples", type=int, default=None,
                    help="samples per frame of a CSV (default 340; a log's header sets it)")
    args = ap.parse_args(argv)

    rec = batdeck.read_recording(args.recording, format=args.format, samples=args.samples)
    if len(rec) == 0:
        sys.exit(f"{args.recording}: no frames")
    header = rec.header or {}
    settings = dict(f_op_hz=header.get("f_op_hz", 50000.0), odr_div=header.get("odr_div", 4))
    pipeline = (batdeck.AdaptivePipeline(**settings) if args.detector == "adaptive"
                else batdeck.ReferencePipeline(**settings))

    t = rec.times()
    period_s = header.get("period_s", 0.03)
    out = pipeline.process_recording(rec.frames, keep_filtered=True, t_s=rec.t_s,
                                     period_s=period_s)
    # a CSV has no timestamps: no stale frame, one period per step
    stale = out.stale if rec.t_s is not None else np.zeros(len(t), bool)
    dt = out.dt_s if rec.t_s is not None else np.float32(period_s)
    control = batdeck.Controller(seed=1).run(out.status, out.target, out.distance_m, dt)
    ok = out.status == int(batdeck.FrameStatus.ok)
    hit = out.target & ok
    distances = pipeline.distances()

    fig = plt.figure(figsize=(12, 10), constrained_layout=True)
    grid = fig.add_gridspec(3, 2, height_ratios=(2.2, 1, 1), width_ratios=(3, 1))
    rti = fig.add_subplot(grid[0, 0])
    ascan = fig.add_subplot(grid[0, 1], sharey=rti)
    dist = fig.add_subplot(grid[1, :])
    vel = fig.add_subplot(grid[2, :], sharex=dist)

    # range-time image: dB of the filtered magnitude (rejected frames blank)
    db = 20 * np.log10(np.maximum(out.filtered, 1.0))
    extent = (t[0], t[-1] if len(t) > 1 else t[0] + 0.03, distances[0], distances[-1])
    image = rti.imshow(db.T, origin="lower", aspect="auto", extent=extent, cmap="viridis",
                       vmin=60, vmax=90, interpolation="nearest")
    above = np.where(ok[:, None], out.filtered > out.threshold, False).astype(float)
    rti.contour(t, distances, above.T, levels=[0.5], colors="red", linewidths=0.9)
    rti.plot(t[hit], out.distance_m[hit], ".", color="white", ms=2, label="detection")
    rti.plot([], [], color="red", lw=1, label="filtered > threshold")
    rti.set(title=f"{rec.name}: filtered magnitude ({args.detector} detector)",
            xlabel="time [s]", ylabel="range [m]", ylim=(0, distances[-1]))
    rti.legend(loc="upper right", fontsize=8)
    fig.colorbar(image, ax=rti, label="dB (20 log10 LSB)", pad=0.005, fraction=0.03)

    # one frame: the median-distance detection, its filtered magnitude and its threshold
    k = np.flatnonzero(hit)[np.argsort(out.distance_m[hit])[hit.sum() // 2]] if hit.any() \
        else int(np.flatnonzero(ok)[0])
    ascan.plot(out.filtered[k], distances, lw=1, label="filtered")
    ascan.plot(out.threshold[k], distances, "r--", lw=1, label="threshold")
    if hit[k]:
        ascan.plot(out.amplitude[k], out.distance_m[k], "ko", ms=4, label="first peak")
    ascan.set(title=f"frame at {t[k]:.2f} s", xlabel="LSB")
    ascan.legend(fontsize=8)

    dist.plot(t[hit], out.distance_m[hit], ".", ms=3, label="first peak")
    dist.plot(t[~ok], np.zeros((~ok).sum()), "rx", label="rejected or stale frame")
    dist.set(ylabel="distance [m]", ylim=(0, None), title=(
        f"{hit.sum()} detections in {len(t)} measurements, {(~ok & ~stale).sum()} rejected, "
        f"{stale.sum()} stale"))
    dist.legend(loc="upper right", fontsize=8)

    # velocity: the controller's command, and the closing speed: the slope of a straight line
    # through the detections within 0.15 s (one sample is 1.4 cm, so frame-to-frame differences
    # step by 0.46 m/s at 33 Hz)
    closing = np.full(len(t), np.nan)
    th, dh = t[hit], out.distance_m[hit].astype(float)
    for j in range(len(th)):
        near = np.abs(th - th[j]) <= 0.15
        if near.sum() >= 5:
            closing[np.flatnonzero(hit)[j]] = -np.polyfit(th[near], dh[near], 1)[0]
    vel.plot(t, control.forward_mps, lw=1.2, label="forward command (controller)")
    vel.plot(t, closing, ".", ms=2, alpha=0.6, label="closing speed (-d distance / dt)")
    vel.set(xlabel="time [s]", ylabel="velocity [m/s]", ylim=(-0.5, 2.0))
    vel.legend(loc="upper right", fontsize=8)

    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}: {len(t)} measurements ({stale.sum()} stale), "
          f"{hit.sum()} detections")
    return 0


if __name__ == "__main__":
    sys.exit(main())
