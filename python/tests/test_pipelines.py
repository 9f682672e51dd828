# SPDX-License-Identifier: Apache-2.0
# The pipelines' Python interface: input checks, views, the shapes, and agreement between the
# whole-recording call, frame-by-frame calls and batdeck-replay.
import csv
import io
import subprocess

import numpy as np
import pytest

import batdeck
from conftest import tool


@pytest.fixture(scope="module")
def recording(bundled_log):
    return batdeck.read_recording(bundled_log)


def test_whole_recording_equals_frame_by_frame(recording):
    out = batdeck.ReferencePipeline().process_recording(recording.frames)
    p = batdeck.ReferencePipeline()
    for k, frame in enumerate(recording.frames):
        d = p.process(frame)
        assert int(d.status) == out.status[k]
        assert d.target == out.target[k]
        assert d.index == out.index[k]
        assert np.float32(d.distance_m) == out.distance_m[k]
        assert np.float32(d.amplitude) == out.amplitude[k]
    assert out.target.sum() > 150
    assert batdeck.status_names[out.status[60]] == "all_zero"


def test_runtime_pipeline_of_the_reference_shape_is_the_reference(recording):
    a = batdeck.ReferencePipeline().process_recording(recording.frames, keep_filtered=True)
    b = batdeck.RuntimePipeline().process_recording(recording.frames, keep_filtered=True)
    for key in ("status", "target", "index", "distance_m", "amplitude"):
        assert np.array_equal(a[key], b[key]), key
    assert np.array_equal(a.filtered, b.filtered, equal_nan=True)
    c = batdeck.RuntimePipeline(ks=5, kf=3, ringdown=25).process_recording(recording.frames)
    assert not np.array_equal(a.index, c.index)


def test_replay_tool_reports_what_the_module_computes(recording, bundled_log):
    """batdeck-replay runs the sensing loop, which drops a stale frame (a repeated timestamp)
    before the pipeline: the others are the pipeline's frames."""
    text = subprocess.run([tool("BATDECK_REPLAY_EXE"), str(bundled_log)], check=True,
                          capture_output=True, text=True).stdout
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(recording)
    stale = np.r_[False, np.diff(recording.t_s) == 0]
    assert stale.sum() == 1
    out = batdeck.ReferencePipeline().process_recording(recording.frames[~stale])
    fresh = [row for k, row in enumerate(rows) if not stale[k]]
    assert [row["status"] for k, row in enumerate(rows) if stale[k]] == ["stale"]
    for k, row in enumerate(fresh):
        assert row["status"] == batdeck.status_names[out.status[k]]
        if out.target[k]:
            assert int(row["index"]) == out.index[k]
            assert row["distance_m"] == f"{out.distance_m[k]:.4f}"
            assert row["amplitude"] == f"{out.amplitude[k]:.1f}"
        else:
            assert row["index"] == ""


def test_the_adaptive_detector_calibrates_on_the_recording(recording):
    p = batdeck.AdaptivePipeline()
    out = p.process_recording(recording.frames, keep_filtered=True)
    assert p.ringdown_calibrated
    assert out.filtered.shape == (len(recording), 340)
    assert np.all(out.threshold[out.status == 0] >= 1500.0)


def test_filtered_values_is_a_read_only_view():
    p = batdeck.ReferencePipeline()
    frame = np.zeros((340, 2), np.int16)
    frame[:, 1] = 3000
    p.process(frame)
    v = p.filtered_values()
    assert v.dtype == np.uint16 and v.shape == (320,)
    assert not v.flags.writeable
    assert v.base is not None
    frame[:, 1] = 9000
    p.process(frame)
    assert v[0] == p.filtered_values()[0]  # the same memory: the view follows the state
    assert np.array_equal(p.filtered()[20:], v / 2.0)


def test_inputs_are_checked():
    p = batdeck.ReferencePipeline()
    with pytest.raises(TypeError, match="int16"):
        p.process(np.zeros((340, 2), np.int32))
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        p.process(np.zeros((340, 3), np.int16))
    with pytest.raises(ValueError, match=r"\(frames, N\)"):
        p.process_recording(np.zeros(340, np.uint16))
    assert p.process(np.zeros((200, 2), np.int16)).status == batdeck.FrameStatus.wrong_length
    assert p.process(np.zeros((340, 2), np.int16)).status == batdeck.FrameStatus.all_zero
    with pytest.raises(ValueError, match="threshold"):
        batdeck.ReferencePipeline(threshold=-1.0)
    with pytest.raises(ValueError, match="odd or a power of two"):
        batdeck.RuntimePipeline(ks=6)
    with pytest.raises(ValueError, match="odr_div"):
        batdeck.ReferencePipeline(odr_div=3)


def test_a_strided_recording_is_read_as_its_frames(recording):
    every_other = recording.frames[::2]
    assert not every_other.flags.c_contiguous
    a = batdeck.ReferencePipeline().process_recording(every_other)
    b = batdeck.ReferencePipeline().process_recording(np.ascontiguousarray(every_other))
    assert np.array_equal(a.index, b.index)


def test_amplitudes_and_magnitudes(recording):
    amp = batdeck.magnitude(recording.frames, kind="exact")
    assert amp.shape == (len(recording), 340) and amp.dtype == np.uint16
    out = batdeck.ReferencePipeline().process_recording(amp)
    assert out.target.sum() > 100
    mag = batdeck.magnitude(recording.frames, kind="sqrtf")
    assert mag.dtype == np.float32
    f = batdeck.RuntimePipeline().process_recording(mag)
    assert f.target.sum() > 100
    assert abs(float(mag[0, 5]) - float(np.hypot(*recording.frames[0, 5].astype(float)))) < 0.01
