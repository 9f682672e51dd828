# SPDX-License-Identifier: Apache-2.0
# The simulator from Python: record and explore give what batdeck-sim gives.
import csv
import subprocess

import numpy as np
import pytest

import batdeck
from conftest import tool

pytestmark = pytest.mark.skipif(not batdeck.sim.available, reason="built without the simulator")


def test_record_is_what_the_sensing_loop_saw():
    r = batdeck.sim.record(seconds=2.0, seed=2)
    n = len(r["t_s"])
    assert r["iq"].shape == (n, 340, 2) and r["iq"].dtype == np.int16
    # the recording starts with the adaptive detector's calibration hover, and only there
    hover = r["hover"]
    count = int(hover.sum())
    assert 0 < count < n and hover[:count].all() and not hover[count:].any()
    # the reference pipeline on the recorded frames reports what the flight's loop reported
    out = batdeck.ReferencePipeline().process_recording(r["iq"])
    assert np.array_equal(out.target, r["target"])
    assert np.array_equal(out.distance_m[out.target], r["distance_m"][r["target"]])
    again = batdeck.sim.record(seconds=2.0, seed=2)
    assert np.array_equal(again["iq"], r["iq"])
    assert not np.array_equal(batdeck.sim.record(seconds=2.0, seed=3)["iq"], r["iq"])


def test_record_matches_the_tool(tmp_path):
    log = tmp_path / "flight.log"
    subprocess.run([tool("BATDECK_SIM_EXE"), "record", "--seconds", "1.5", "--seed", "2",
                    "--log", str(log)], check=True, capture_output=True)
    rec = batdeck.read_recording(log)
    r = batdeck.sim.record(seconds=1.5, seed=2)
    assert np.array_equal(rec.frames, r["iq"])
    assert np.allclose(rec.t_s, r["t_s"])
    # the log's ground truth is the record's
    assert rec.truth is not None
    seen = np.isfinite(r["truth_distance_m"])
    assert seen.any()
    assert np.array_equal(rec.truth["echo_present"], seen)
    assert np.allclose(rec.truth["distance_m"][seen], r["truth_distance_m"][seen], atol=1e-4)
    assert list(rec.truth["obstacle"]) == r["truth_obstacle"]
    assert list(rec.truth["material"]) == r["truth_material"]


def test_explore_matches_the_tool(tmp_path):
    flights = batdeck.sim.explore(flights=2, seed=3, max_time_s=12.0, jobs=1)
    assert len(flights) == 2
    subprocess.run([tool("BATDECK_SIM_EXE"), "explore", "--flights", "2", "--seed", "3",
                    "--max-time", "12", "--no-pictures", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "results.csv") as f:
        rows = list(csv.DictReader(f))
    for fl, row in zip(flights, rows):
        assert f"{fl['time_s']:.2f}" == row["time_s"]
        assert f"{fl['distance_m']:.2f}" == row["distance_m"]
        assert fl["path"]["x_m"].shape == fl["path"]["t_s"].shape
    with pytest.raises(ValueError, match="sensor"):
        batdeck.sim.explore(flights=1, sensor="radar")


def test_a_scene_without_a_free_start_is_refused(tmp_path):
    # every flight started inside the block and "crashed" at 0 s; refused as batdeck-sim does
    scene = tmp_path / "blocked.json"
    scene.write_text('{"name": "blocked", "area": {"min": [0.1, 0.1], "max": [9.9, 6.9]}, '
                     '"flight_height_m": 0.7, "floor": "carpet", "obstacles": [{"name": "block", '
                     '"shape": "box", "material": "concrete", "center": [5, 3.5], "size": [12, 9], '
                     '"z": [0, 2.8], "yaw_deg": 0}]}')
    with pytest.raises(ValueError, match="scene 'blocked': no point of its area is 0.50 m clear"):
        batdeck.sim.explore(flights=1, scene=str(scene), jobs=1)
    with pytest.raises(ValueError, match="scene 'blocked': no point of its area is 0.50 m clear"):
        batdeck.sim.record(seconds=1.0, scene=str(scene))


def test_negative_seeds_and_jobs_are_refused_in_words():
    # as unsigned arguments they raised pybind11's "incompatible function arguments"
    with pytest.raises(ValueError, match=r"seed must not be negative \(got -1\)"):
        batdeck.sim.record(seconds=0.5, seed=-1)
    with pytest.raises(ValueError, match=r"jobs must not be negative \(got -2\)"):
        batdeck.sim.explore(flights=1, seed=1, jobs=-2)
    with pytest.raises(ValueError, match="seed must be at most 18446744073709551615"):
        batdeck.sim.explore(flights=1, seed=2**64, jobs=1)
