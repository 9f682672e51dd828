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


def replay_rows(path, *args):
    text = subprocess.run([tool("BATDECK_REPLAY_EXE"), *args, str(path)], check=True,
                          capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(text)))


@pytest.mark.parametrize("pipeline,detector", [(batdeck.ReferencePipeline, "fixed"),
                                               (batdeck.AdaptivePipeline, "adaptive")])
def test_replay_tool_reports_what_the_module_computes(recording, bundled_log, pipeline, detector):
    """With the timestamps, process_recording runs the sensing loop's clock as batdeck-replay
    (the firmware's SensingLoop over a ReplayPort) does: the stale frame (a repeated timestamp)
    is dropped before the pipeline, and Controller.run on the outputs and their dt_s gives the
    loop's setpoints and modes, frame for frame."""
    rows = replay_rows(bundled_log, "--detector", detector)
    assert len(rows) == len(recording)
    out = pipeline().process_recording(recording.frames, t_s=recording.t_s,
                                       period_s=recording.header["period_s"])
    assert out.stale.dtype == bool and out.dt_s.dtype == np.float32
    assert np.flatnonzero(out.stale).tolist() == [90]
    assert [row["status"] for row in rows if row["status"] == "stale"] == ["stale"]
    ctl = batdeck.Controller().run(out.status, out.target, out.distance_m, out.dt_s)
    modes = {int(m): m.name for m in batdeck.OaMode.__members__.values()}
    for k, row in enumerate(rows):
        status = "stale" if out.stale[k] else batdeck.status_names[out.status[k]]
        assert row["status"] == status, k
        if out.target[k]:
            assert int(row["index"]) == out.index[k], k
            assert row["distance_m"] == f"{out.distance_m[k]:.4f}", k
            assert row["amplitude"] == f"{out.amplitude[k]:.1f}", k
        else:
            assert row["index"] == "", k
        assert row["v_mps"] == f"{ctl.forward_mps[k]:.3f}", k
        assert row["yaw_dps"] == f"{ctl.yaw_rate_dps[k]:.2f}", k
        assert row["mode"] == modes[ctl.mode[k]], k
        rule = ("adaptive" if out.adaptive_rule[k] else "calibrating") if "adaptive_rule" in out \
            else "fixed"
        assert row["detector"] == rule, k


def test_a_stale_frame_touches_no_state(recording):
    """A stale frame is not processed: the other frames' outputs are those of the recording
    without it, bit for bit, and its own are a rejection (status missing, NaN filter state)."""
    p = batdeck.ReferencePipeline()
    out = p.process_recording(recording.frames, keep_filtered=True, t_s=recording.t_s)
    fresh = ~out.stale
    ref = batdeck.ReferencePipeline().process_recording(recording.frames[fresh],
                                                        keep_filtered=True)
    for key in ("status", "target", "index", "refined_index", "distance_m", "amplitude"):
        assert np.array_equal(out[key][fresh], ref[key]), key
    assert np.array_equal(out.filtered[fresh], ref.filtered, equal_nan=True)
    assert batdeck.status_names[out.status[90]] == "missing" and not out.target[90]
    assert np.isnan(out.filtered[90]).all()
    # without timestamps every frame is processed (a CSV has none; replay never finds it stale)
    untimed = batdeck.ReferencePipeline().process_recording(recording.frames)
    assert "stale" not in untimed and untimed.status[90] == 0
    # the loop's time steps: the period first, then the time since the previous frame
    assert out.dt_s[0] == np.float32(30) * np.float32(1e-3) and out.dt_s[90] == 0.0
    assert out.dt_s[1] == np.float32(30000) * np.float32(1e-6)


def test_timestamps_are_checked(recording):
    p = batdeck.ReferencePipeline()
    with pytest.raises(ValueError, match="t_s needs one value per frame"):
        p.process_recording(recording.frames, t_s=recording.t_s[:-1])
    t = recording.t_s.copy()
    t[3] = np.nan
    with pytest.raises(ValueError, match=r"t_s\[3\] is not a finite number"):
        p.process_recording(recording.frames, t_s=t)
    with pytest.raises(ValueError, match="period_s must be within"):
        p.process_recording(recording.frames, t_s=recording.t_s, period_s=0.0)
    # finite but beyond the loop's microsecond clock: it wrapped, the frames turned stale
    t = recording.t_s.copy()
    t[2:] = 1e300
    with pytest.raises(ValueError, match=r"t_s\[2\] = 1e\+300 is out of range \(at most 9e9 s"):
        p.process_recording(recording.frames, t_s=t)
    # a timestamp earlier than the previous one (it gave dt_s 0 and a frame at t = 0, silently)
    t = recording.t_s.copy()
    t[5] = t[4] - 0.01
    with pytest.raises(ValueError, match=r"t_s\[5\] = .* is earlier than t_s\[4\] = "):
        p.process_recording(recording.frames, t_s=t)
    t = recording.t_s.copy()
    t[1:] = t[1:] - 1.0  # below the first frame's: the clock clamped it to 0
    with pytest.raises(ValueError, match=r"t_s\[1\] = .* is earlier than t_s\[0\]"):
        p.process_recording(recording.frames, t_s=t)
    assert p.process_recording(recording.frames, t_s=recording.t_s).status.size == len(recording)


def test_the_adaptive_detector_calibrates_on_the_recording(recording):
    p = batdeck.AdaptivePipeline()
    out = p.process_recording(recording.frames, keep_filtered=True)
    assert p.ringdown_calibrated
    assert out.filtered.shape == (len(recording), 340)
    assert np.all(out.threshold[out.status == 0] >= 1500.0)


def test_the_adaptive_detector_reports_its_calibration_and_noise_statistics(recording):
    p = batdeck.AdaptivePipeline()
    assert not p.calibrated and p.valid_frames == 0 and p.noise_level == 0.0
    for k in range(9):
        p.process(recording.frames[k])
    assert not p.calibrated and p.valid_frames == 9  # the reference rule until frame 10
    p.process(recording.frames[9])
    assert p.calibrated and p.valid_frames == 10 and p.amplitude_frames == 0
    assert p.noise_level > 0.0 and p.noise_spread > 0.0
    # the level term: max(min_threshold, L + level_spreads x S), within the Mag16 half-LSB steps
    expected = max(1500.0, p.noise_level + 0.9 * p.noise_spread)
    assert abs(p.level_threshold - expected) <= 1.0
    p.reset()
    assert not p.calibrated and p.valid_frames == 0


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
    with pytest.raises(ValueError, match=r"magnitude must be sqrtf, exact or fast \(got 'x'\)"):
        batdeck.RuntimePipeline(magnitude="x")
    with pytest.raises(ValueError, match="kind must be sqrtf, exact or fast"):
        batdeck.magnitude(np.zeros((3, 2), np.int16), kind="slow")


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


def test_a_whole_recording_call_releases_the_gil(recording):
    """With a switch interval far beyond the test, a thread hands the GIL over only where it
    releases it: the main thread, waiting for the worker to start, can run again before the
    worker's calls end only if process_recording releases the GIL while it runs."""
    import sys
    import threading

    frames = np.ascontiguousarray(np.tile(recording.frames, (20, 1, 1)))
    started = threading.Event()
    state = {"finished": False}

    def worker():
        p = batdeck.AdaptivePipeline()
        started.set()
        for _ in range(40):
            p.process_recording(frames)
        state["finished"] = True

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        t = threading.Thread(target=worker)
        t.start()
        started.wait()
        finished_when_woken = state["finished"]
        t.join()
    finally:
        sys.setswitchinterval(interval)
    assert state["finished"]
    assert not finished_when_woken


def test_adaptive_static_pipeline_is_the_k_s_8_detector():
    # The same frames through both adaptive shapes: K_s 8 filters more, so its filtered
    # values differ from K_s 3's once the filter has seen more than one frame; its settings
    # take the spread keywords like AdaptivePipeline's.
    rng = np.random.default_rng(5)
    frames = rng.integers(2000, 9000, size=(12, 340), dtype=np.uint16)
    fast = batdeck.AdaptivePipeline()
    slow = batdeck.AdaptiveStaticPipeline(level_spreads=1.2, peak_spreads=2.0)
    assert slow.adaptive_settings["level_spreads"] == pytest.approx(1.2)
    assert slow.adaptive_settings["peak_spreads"] == pytest.approx(2.0)
    a = fast.process_recording(frames)
    b = slow.process_recording(frames)
    assert len(a["status"]) == len(b["status"]) == 12
    assert not np.array_equal(fast.filtered(), slow.filtered())
    with pytest.raises(ValueError):
        batdeck.AdaptiveStaticPipeline(level_spreads=-1.0)


def test_a_mask_beyond_the_frame_is_refused_not_replaced():
    # min_mask 400 of a 340-sample frame was accepted and became the ringdown mask R silently
    with pytest.raises(ValueError, match="min mask must be below"):
        batdeck.AdaptivePipeline(min_mask=400)
    p = batdeck.AdaptivePipeline(min_mask=30)
    with pytest.raises(ValueError, match="min mask must be below"):
        p.configure(min_mask=340)
    assert p.adaptive_settings["min_mask"] == 30
