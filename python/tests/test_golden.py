# SPDX-License-Identifier: Apache-2.0
# The module against the golden vectors (tests/golden/golden_vectors.hpp): the bits the host
# and the emulated Cortex-M4 are held to, frame by frame and for whole recordings.
import numpy as np

import batdeck


def f32(bits):
    """A float32 from its IEEE-754 bit pattern."""
    return float(np.array([bits], dtype=np.uint32).view(np.float32)[0])


def bits(x):
    return int(np.array([x], dtype=np.float32).view(np.uint32)[0])


def check_detection(d, g, k):
    assert int(d.status) == g["status"][k], f"frame {k}: status"
    assert int(d.target) == g["target"][k], f"frame {k}: target"
    assert d.index == g["index"][k], f"frame {k}: index"
    assert bits(d.refined_index) == g["refined_index_bits"][k], f"frame {k}: refined index"
    assert bits(d.distance_m) == g["distance_bits"][k], f"frame {k}: distance"
    assert bits(d.amplitude) == g["amplitude_bits"][k], f"frame {k}: amplitude"


def check_setpoint(s, g, k):
    assert bits(s.forward_mps) == g["forward_bits"][k], f"frame {k}: forward velocity"
    assert bits(s.lateral_mps) == g["lateral_bits"][k], f"frame {k}: lateral velocity"
    assert bits(s.yaw_rate_dps) == g["yaw_bits"][k], f"frame {k}: yaw rate"
    assert int(s.hold_height) == g["hold_height"][k]
    assert int(s.mode) == g["mode"][k], f"frame {k}: mode"


def check_frame_by_frame(g, seed):
    """The reference pipeline and the controller frame by frame over a sequence (I/Q or
    amplitudes), against its committed bits; returns the statuses seen."""
    p = batdeck.ReferencePipeline()
    c = batdeck.Controller(seed=seed)
    statuses = set()
    for k in range(len(g["frames"])):
        if g["reset"][k]:
            p.reset()
        d = p.process(g["frames"][k, : g["length"][k]])
        check_detection(d, g, k)
        check_setpoint(c.step(d, f32(g["dt_bits"][k])), g, k)
        statuses.add(d.status)
    return statuses


def segments(g):
    """Runs of frames between resets; a wrong-length frame touches no state, so a recording of
    the full-length frames of a run gives their committed outputs."""
    start = 0
    n = len(g["frames"])
    for k in range(1, n + 1):
        if k == n or g["reset"][k]:
            idx = np.array([j for j in range(start, k) if g["length"][j] == 340])
            yield idx
            start = k


def check_whole_recordings(g):
    """The reference pipeline's whole-recording call over each run of a sequence; returns the
    frames covered."""
    p = batdeck.ReferencePipeline()
    covered = 0
    for idx in segments(g):
        p.reset()
        out = p.process_recording(g["frames"][idx])
        assert np.array_equal(out.status, g["status"][idx])
        assert np.array_equal(out.target, g["target"][idx].astype(bool))
        assert np.array_equal(out.index, g["index"][idx])
        for key, col in (("refined_index", "refined_index_bits"), ("distance_m", "distance_bits"),
                         ("amplitude", "amplitude_bits")):
            assert out[key].dtype == np.float32
            assert np.array_equal(out[key].view(np.uint32), g[col][idx].astype(np.uint32)), key
        covered += len(idx)
    return covered


def test_reference_sequence_frame_by_frame(golden):
    g = golden.reference()
    assert g["frames"].shape == (72, 340, 2)
    statuses = check_frame_by_frame(g, golden.controller_seed)
    # the sequence covers rejections of several kinds
    assert {batdeck.FrameStatus.ok, batdeck.FrameStatus.wrong_length,
            batdeck.FrameStatus.all_zero, batdeck.FrameStatus.saturated} <= statuses


def test_reference_sequence_whole_recordings(golden):
    assert check_whole_recordings(golden.reference()) >= 60


def test_amplitude_sequence(golden):
    """The reference pipeline on on-sensor amplitudes (its amplitude kernel), frame by frame and
    as whole recordings, with the controller: the committed bits of the amplitude sequence."""
    g = golden.amplitude()
    assert g["frames"].dtype == np.uint16 and g["frames"].shape[1] == 340
    check_frame_by_frame(g, golden.controller_seed)
    assert check_whole_recordings(g) >= 80 and g["target"].sum() > 20


def test_controller_over_the_whole_sequence(golden):
    g = golden.reference()
    dt = g["dt_bits"].astype(np.uint32).view(np.float32)
    c = batdeck.Controller(seed=golden.controller_seed)
    out = c.run(g["status"].astype(np.uint8), g["target"].astype(bool),
                g["distance_bits"].astype(np.uint32).view(np.float32), dt)
    assert np.array_equal(out.forward_mps.view(np.uint32), g["forward_bits"].astype(np.uint32))
    assert np.array_equal(out.yaw_rate_dps.view(np.uint32), g["yaw_bits"].astype(np.uint32))
    assert np.array_equal(out.mode, g["mode"])


def test_adaptive_sequence_frame_by_frame(golden):
    g = golden.adaptive()
    p = batdeck.AdaptivePipeline()
    defaults = batdeck.AdaptivePipeline()  # the C++ defaults, whatever they are
    c = batdeck.Controller(seed=golden.controller_seed)
    calibrated_at = None
    actions = set()
    for k in range(len(g["frames"])):
        if g["reset"][k]:
            p.reset()
        action = int(g["action"][k])
        actions.add(action)
        if action == 2:  # reconfigure
            p.configure(peak_spreads=1.6, cfar_spreads=2.5, min_threshold=2500.0)
        elif action == 3:  # set_threshold
            p.set_threshold(7000.0)
        elif action == 4:  # defaults: PipelineSettings{}, then AdaptiveSettings{}
            p.configure(**defaults.settings)
            p.configure(**defaults.adaptive_settings)
        frame = g["frames"][k, : g["length"][k]]
        if action == 1:  # on-sensor amplitudes: the driver's integer magnitude
            frame = batdeck.magnitude(frame, kind="exact")
            assert frame.dtype == np.uint16
        d = p.process(frame)
        check_detection(d, g, k)
        check_setpoint(c.step(d, f32(g["dt_bits"][k])), g, k)
        assert int(p.ringdown_calibrated) == g["calibrated"][k], f"frame {k}: calibrated"
        assert p.mask == g["mask"][k], f"frame {k}: mask"
        assert p.ringdown_end == g["ringdown_end"][k], f"frame {k}: ringdown end"
        if calibrated_at is None and p.ringdown_calibrated:
            calibrated_at = k
    assert calibrated_at is not None
    assert {0, 1, 2, 3, 4} <= actions


def test_adaptive_whole_recording_equals_frame_by_frame(golden):
    g = golden.adaptive()
    # the first run without actions or resets
    n = 1
    while n < len(g["frames"]) and not g["reset"][n] and g["action"][n] == 0 \
            and g["length"][n] == 340:
        n += 1
    assert n >= 40
    out = batdeck.AdaptivePipeline().process_recording(g["frames"][:n], keep_filtered=True)
    assert np.array_equal(out.distance_m.view(np.uint32), g["distance_bits"][:n].astype(np.uint32))
    assert np.array_equal(out.index, g["index"][:n])
    one = batdeck.AdaptivePipeline()
    rejected = 0
    for k in range(n):
        d = one.process(g["frames"][k])
        if d.valid:
            assert np.array_equal(one.filtered(), out.filtered[k])
            assert np.array_equal(one.threshold(), out.threshold[k])
        else:  # a rejected frame touched no state: no filtered values of its own
            assert np.isnan(out.filtered[k]).all() and np.isnan(out.threshold[k]).all()
            rejected += 1
    assert rejected < n // 4
