# SPDX-License-Identifier: Apache-2.0
"""What the module refuses, and says, where a user trial found silent traps: adaptive settings
named in their own words, negative magnitudes, truth files that cover part of a recording, spans
that end before they start, truth times, and the scoring example's --truth-distance."""

import importlib.util

import numpy as np
import pytest

import batdeck
from conftest import SOURCE_DIR

HEADER = ("frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb,"
          "saturated,obstacle,material\n")


def test_refused_adaptive_timing_names_the_adaptive_settings():
    # the firmware's bad_timing also covers the controller's periods: say which settings
    with pytest.raises(ValueError,
                       match=r"calibration_frames \(0\) must exceed floor_frames \(4\)"):
        batdeck.AdaptivePipeline(calibration_frames=0)
    p = batdeck.AdaptiveStaticPipeline()
    with pytest.raises(ValueError, match=r"calibration_frames \(6\) must exceed floor_frames \(6\)"):
        p.configure(calibration_frames=6, floor_frames=6)


def test_a_negative_magnitude_is_non_finite_as_documented():
    frame = np.full(340, 100.0, np.float32)
    frame[200] = -1.0
    d = batdeck.RuntimePipeline().process(frame)
    assert d.status == batdeck.FrameStatus.non_finite
    # the firmware has one status for NaN, infinity and a negative magnitude: its doc says so
    doc = batdeck.FrameStatus.__doc__
    assert "non_finite : a float magnitude is out of range: negative, NaN or infinite" in doc


def _csv(tmp_path, frames=3):
    path = tmp_path / "wall.csv"
    batdeck.write_amplitude_csv(str(path), np.full((frames, 340), 1500, np.uint16))
    return path


def test_a_header_only_truth_file_is_truth_for_no_frame(tmp_path):
    # batdeck-replay says "truth for 0 of 3 frames"; Python gives the truth, all unknown (not
    # None, which reads as "this recording has no truth file")
    path = _csv(tmp_path)
    (tmp_path / "wall.truth.csv").write_text(HEADER)
    t = batdeck.read_recording(path).truth
    assert t is not None and t["known"].tolist() == [False, False, False]


def test_a_span_that_ends_before_it_starts_is_refused(tmp_path):
    path = _csv(tmp_path)
    (tmp_path / "wall.truth.csv").write_text(HEADER + "0,0,1,2.0,149,156,143,1,0,wall,concrete\n")
    with pytest.raises(batdeck.ParseError,
                       match=r"wall.truth.csv:2:15: first_index 156 after last_index 143"):
        batdeck.read_recording(path)
    results = {"status": np.zeros(1, np.uint8), "target": np.ones(1, bool),
               "index": np.array([150], np.uint16)}
    truth = {"known": np.ones(1, bool), "echo_present": np.ones(1, bool),
             "first_index": np.array([156]), "last_index": np.array([143])}
    with pytest.raises(ValueError, match="frame 0: first_index 156 after last_index 143"):
        batdeck.score_truth(results, truth)
    with pytest.raises(ValueError, match="first_index 156 after last_index 143"):
        batdeck.write_truth_csv(str(tmp_path / "x.truth.csv"), truth)


def test_half_a_span_is_refused(tmp_path):
    # a truth CSV without last_index placed no echo: every frame scored "without an echo"
    path = _csv(tmp_path)
    (tmp_path / "wall.truth.csv").write_text("frame,echo_present,first_index\n0,1,143\n")
    with pytest.raises(batdeck.ParseError,
                       match=r"wall.truth.csv:2:5: first_index 143 without a last_index"):
        batdeck.read_recording(path)
    truth = {"known": np.ones(1, bool), "echo_present": np.ones(1, bool),
             "first_index": np.array([143]), "last_index": np.array([-1])}
    with pytest.raises(ValueError, match="first_index 143 without a last_index"):
        batdeck.write_truth_csv(str(tmp_path / "x.truth.csv"), truth)


def test_truth_times_are_the_csv_frames_times(tmp_path):
    path = _csv(tmp_path)
    truth = {"known": np.ones(3, bool), "echo_present": np.zeros(3, bool)}
    batdeck.write_truth_csv(str(tmp_path / "wall.truth.csv"), truth, t_s=np.arange(3) / 4.8)
    rows = (tmp_path / "wall.truth.csv").read_text().splitlines()
    assert rows[2].startswith("1,0.208333,0,")  # 6 decimals, not 0.20833333333333334
    rec = batdeck.read_recording(path)
    assert np.allclose(rec.t_s, [0.0, 0.208333, 0.416667], atol=1e-9)
    assert np.allclose(rec.times(), rec.t_s)
    # without times the t_s fields stay empty (0 in every row would repeat a timestamp)
    batdeck.write_truth_csv(str(tmp_path / "wall.truth.csv"), truth)
    assert (tmp_path / "wall.truth.csv").read_text().splitlines()[1] == "0,,0,,,,,0,0,,"
    assert batdeck.read_recording(path).t_s is None


def _score_detectors():
    spec = importlib.util.spec_from_file_location(
        "score_detectors", SOURCE_DIR / "examples" / "python" / "score_detectors.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_score_detectors_refuses_a_wall_beyond_the_frame(tmp_path, capsys):
    path = _csv(tmp_path)
    with pytest.raises(SystemExit) as e:
        _score_detectors().main([str(path), "--truth-distance", "10"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "samples 727-739" in err and "the frame covers echoes up to 4.514 m" in err


def test_score_detectors_says_how_many_frames_have_truth(tmp_path, capsys):
    path = _csv(tmp_path)
    (tmp_path / "wall.truth.csv").write_text(HEADER + "1,0,0,,,,,0,0,,\n")
    assert _score_detectors().main([str(path)]) == 0
    assert "truth for 1 of 3 frames" in capsys.readouterr().out


def test_score_detectors_truth_distance_uses_the_logs_geometry(tmp_path, capsys):
    # An ODR-8 log (metres per sample doubled): the wall's sample at 2 m is ~77, not ~150.
    # static_truth used the default 50 kHz / ODR 4 geometry, so every detection on the wall
    # counted as "ahead" of a truth echo placed at sample ~150.
    odr8 = batdeck.ReferencePipeline(odr_div=8).distances()
    wall = int(np.argmin(np.abs(odr8 - 2.0)))
    frames = np.full((12, 340), 1200, np.uint16)
    frames[:, wall:wall + 8] = 20000
    path = tmp_path / "odr8.log"
    with batdeck.LogWriter(str(path), kind="amp", samples=340, odr_div=8,
                           period_s=0.06) as w:
        w.write_recording(np.arange(12) * 0.06, frames)
    assert _score_detectors().main([str(path), "--truth-distance", "2.0"]) == 0
    fixed = [line for line in capsys.readouterr().out.splitlines() if line.startswith("fixed")]
    assert fixed and fixed[0].split()[1:4] == ["12", "of", "12"], fixed
    # the refusal names the largest distance in the log's geometry (9.03 m at ODR 8)
    with pytest.raises(SystemExit):
        _score_detectors().main([str(path), "--truth-distance", "20"])
    assert "covers echoes up to 9.0" in capsys.readouterr().err
