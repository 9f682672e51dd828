# SPDX-License-Identifier: Apache-2.0
"""batdeck in Python: the firmware's echo pipelines and obstacle-avoidance controller, the
recording formats and the simulator, on the same C++ code (so the same bits) as the firmware and
batdeck-replay.

    import batdeck
    rec = batdeck.read_recording("examples/data/synthetic-flight.log")
    out = batdeck.ReferencePipeline().process_recording(rec.frames, keep_filtered=True)
    out.distance_m[out.target]        # the detections, metres

I/Q frames are int16 (q, i) pairs in SonicLib's order, shape (N, 2) or (frames, N, 2);
on-sensor amplitudes are uint16, shape (N,) or (frames, N). A refused recording raises
batdeck.ParseError, whose message is ``file:line:column: reason``.
"""

from __future__ import annotations

import os as _os

from . import _batdeck
from ._batdeck import __version__  # noqa: F401  (include/batdeck/version.hpp's release)
from ._batdeck import (  # noqa: F401  (the public API)
    AdaptivePipeline,
    AdaptiveStaticPipeline,
    Controller,
    Detection,
    FrameStatus,
    LogWriter,
    OaMode,
    ParseError,
    ReferencePipeline,
    RuntimePipeline,
    Setpoint,
    magnitude,
    score_truth,
    sim,
    write_amplitude_csv,
    write_iq_csv,
    write_truth_csv,
)

__all__ = [
    "AdaptivePipeline",
    "AdaptiveStaticPipeline",
    "Controller",
    "Detection",
    "FrameStatus",
    "LogWriter",
    "OaMode",
    "ParseError",
    "Recording",
    "RecordingReader",
    "ReferencePipeline",
    "Results",
    "RuntimePipeline",
    "Setpoint",
    "magnitude",
    "read_recording",
    "score_truth",
    "sim",
    "status_names",
    "write_amplitude_csv",
    "write_iq_csv",
    "write_truth_csv",
]

#: FrameStatus codes (the ``status`` arrays) to names: status_names[out.status]
status_names = tuple(s.name for s in sorted(FrameStatus.__members__.values(), key=int))


class Results(dict):
    """A dict of per-frame arrays whose keys are also attributes (out.distance_m)."""

    def __getattr__(self, key):
        try:
            return self[key]
        except KeyError:
            raise AttributeError(key) from None


def _results(method):
    def wrapped(self, *args, **kwargs):
        return Results(method(self, *args, **kwargs))

    wrapped.__doc__ = method.__doc__
    wrapped.__name__ = method.__name__
    return wrapped


for _cls in (ReferencePipeline, AdaptivePipeline, AdaptiveStaticPipeline, RuntimePipeline):
    _cls.process_recording = _results(_cls.process_recording)
Controller.run = _results(Controller.run)

# the enums' own members, documented like the rest
for _enum in (FrameStatus, OaMode):
    _enum.name = property(_enum.name.fget, doc="The value's name, e.g. 'ok'.")
    _enum.value = property(_enum.value.fget, doc="The value's number (the C++ enumerator).")
ParseError.args = property(BaseException.args.__get__,
                           doc="The exception's arguments: (message,).")


class Recording:
    """A whole recording: ``frames`` ((frames, N, 2) int16 or (frames, N) uint16), ``t_s``
    (float64 seconds; for a CSV its truth file's t_s when every frame has one, else None), ``line`` (each frame's line in the file), ``kind``
    ("iq" or "amp"), ``format`` ("amp", "iq" or "log"), ``samples``, ``header`` (a batdeck
    log's settings as a dict, None for a CSV) and ``truth`` (the ground truth per frame of a
    version-2 log, or of the FILE.truth.csv that ``batdeck-sim record --csv FILE`` writes beside a
    CSV: known, echo_present, distance_m, peak_index, first_index, last_index, obstacle,
    material; known False, NaN, -1 or "" where a frame has none, e.g. every frame of a
    header-only truth file; None without a truth source)."""

    def __init__(self, d):
        self.format = d["format"]
        self.kind = d["kind"]
        self.samples = d["samples"]
        self.name = d["name"]
        self.frames = d["frames"]
        self.t_s = d["t_s"]
        self.line = d["line"]
        self.header = d["header"]
        self.truth = d["truth"]

    def __len__(self):
        return len(self.frames)

    def times(self, period_s=None):
        """Seconds of each frame: the log's (or truth file's) timestamps relative to the first,
        or frame index x period (the header's, or `period_s`, default 0.03 s; fractional, e.g.
        1 / 4.8) for a CSV without them."""
        import numpy as np

        if self.t_s is not None:
            return self.t_s - self.t_s[0] if len(self.t_s) else self.t_s
        if period_s is None:
            period_s = self.header["period_s"] if self.header else 0.03
        return np.arange(len(self.frames)) * period_s

    def __repr__(self):
        return (f"Recording({self.name!r}: {len(self)} frames of {self.samples} "
                f"{'I/Q pairs' if self.kind == 'iq' else 'amplitudes'}, {self.format})")


def _sniff(path, samples, text=None):
    """The format of a recording: a log by its first line, a CSV by its first row's value
    count (as batdeck-replay --format auto)."""
    if text is None:
        with open(path, "rb") as f:
            lines = f.read(1 << 20).decode("utf-8", "replace").splitlines()
    else:
        lines = text[: 1 << 20].splitlines()
    for k, line in enumerate(lines):
        if k == 0 and line.startswith("# batdeck-log"):
            return "log"
        s = line.strip(" \t\r")
        if not s or s.startswith("#"):
            continue
        values = s.count(",") + 1 - (1 if s.endswith(",") else 0)
        if values == samples:
            return "amp"
        if values == 2 * samples:
            return "iq"
        held = f"{values} value" if values == 1 else f"{values} values"
        raise ParseError(f"{path}: cannot tell the format: the first row holds {held}, neither "
                         f"{samples} (amp) nor {2 * samples} (iq); pass format= and samples=")
    return "amp"  # no data rows: zero frames


def _check_log_samples(path, samples, header_samples):
    """A log's header sets N: a `samples` that contradicts it is refused, not ignored."""
    if samples is not None and samples != header_samples:
        raise ValueError(f"{path}: samples={samples}, but the batdeck log's header says "
                         f"{header_samples} samples per frame (a log's header sets N: leave "
                         "samples out)")


def read_recording(path, format="auto", samples=None, text=None):
    """Reads a whole recording (amplitude CSV, IQ CSV or batdeck log) into numpy arrays.

    `format` is "auto" (a log by its header, a CSV by its value count), "amp", "iq" or "log";
    `samples` is N for a CSV (None: 340); a log's header carries it, and a `samples` that
    differs from the header's raises ValueError. With `text`, the recording is that
    string and `path` only names it in messages. Raises ParseError on a malformed file, and on
    one without a measurement (kind "empty", as batdeck-replay refuses it: the C++
    RecordingReader's refusal)."""
    path = _os.fspath(path)
    n = 340 if samples is None else samples
    if format == "auto":
        format = _sniff(path, n, text)
    if text is not None:
        rec = Recording(_batdeck._read_text(text, path, format, n))
    else:
        rec = Recording(_batdeck._read(path, format, n))
    if format == "log":
        _check_log_samples(path, samples, rec.samples)
    return rec


class RecordingReader:
    """Frame by frame over a recording (constant memory): iterating yields dicts with index,
    line, t_s (None for a CSV), data ((N, 2) int16 or (N,) uint16) and truth (the frame's ground
    truth as a dict of echo_present, distance_m, peak_index, first_index, last_index, obstacle
    and material, or None: a version-2 log's, or the FILE.truth.csv beside a CSV). A recording
    without a measurement raises ParseError (kind "empty") on the first step, as read_recording."""

    def __init__(self, path, format="auto", samples=None):
        path = _os.fspath(path)
        n = 340 if samples is None else samples
        if format == "auto":
            format = _sniff(path, n)
        self._reader = _batdeck._Reader(path, format, n)
        self.format = format
        if format == "log" and self._reader.header is not None:
            _check_log_samples(path, samples, self._reader.samples)

    def __iter__(self):
        return self._reader

    @property
    def kind(self):
        """What a frame holds: "iq" or "amp"."""
        return self._reader.kind

    @property
    def samples(self):
        """Samples per frame (N)."""
        return self._reader.samples

    @property
    def header(self):
        """A batdeck log's settings as a dict, None for a CSV."""
        return self._reader.header
