# SPDX-License-Identifier: Apache-2.0
# The controller from Python: the paper's rules, settings checks, whole-recording runs.
import numpy as np
import pytest

import batdeck


def test_rules():
    c = batdeck.Controller(seed=1)
    s = c.step_obstacle(3.0, 0.03)
    assert s.mode == batdeck.OaMode.cruising and abs(s.forward_mps - 0.05) < 1e-6
    s = c.step_obstacle(0.3, 0.03)
    assert s.mode == batdeck.OaMode.blocked and s.forward_mps == 0.0 and s.yaw_rate_dps != 0.0
    s = c.step_missing(0.03)
    assert s.mode == batdeck.OaMode.dropout and s.forward_mps == 0.0
    for _ in range(5):
        s = c.step_missing(0.03)
    assert s.mode == batdeck.OaMode.failsafe and s.yaw_rate_dps == 0.0
    s = c.step_free(0.03)
    assert s.mode == batdeck.OaMode.cruising
    assert c.step_free(float("nan")).mode == batdeck.OaMode.bad_time_step


def test_settings():
    c = batdeck.Controller(seed=2, max_forward_mps=0.5, max_speedup_mps=1.0)
    assert c.step_obstacle(4.0, 0.03).forward_mps == pytest.approx(0.5)
    with pytest.raises(ValueError, match="stop < turn"):
        batdeck.Controller(stop_distance_m=1.0, turn_distance_m=0.5)
    with pytest.raises(TypeError, match="unknown setting"):
        batdeck.Controller(speed=1.0)
    # a negative seed in words (as an unsigned argument: pybind11's "incompatible constructor
    # arguments"); the largest 64-bit seed is fine
    with pytest.raises(ValueError, match=r"seed must not be negative \(got -1\)"):
        batdeck.Controller(seed=-1)
    batdeck.Controller(seed=2**64 - 1)


def test_run_equals_steps(bundled_log):
    rec = batdeck.read_recording(bundled_log)
    out = batdeck.ReferencePipeline().process_recording(rec.frames)
    dt = np.r_[0.03, np.diff(rec.t_s)].astype(np.float32)
    run = batdeck.Controller(seed=5).run(out.status, out.target, out.distance_m, dt)
    c = batdeck.Controller(seed=5)
    p = batdeck.ReferencePipeline()
    for k, frame in enumerate(rec.frames):
        s = c.step(p.process(frame), float(dt[k]))
        assert np.float32(s.forward_mps) == run.forward_mps[k]
        assert np.float32(s.yaw_rate_dps) == run.yaw_rate_dps[k]
        assert int(s.mode) == run.mode[k]
    assert run.forward_mps.max() > 1.0
    with pytest.raises(ValueError, match="target needs one value per frame"):
        c.run(out.status, out.target[:5], out.distance_m, 0.03)
