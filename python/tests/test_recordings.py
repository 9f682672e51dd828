# SPDX-License-Identifier: Apache-2.0
# The recording formats from Python: reading, writing, round trips, located errors.
import numpy as np
import pytest

import batdeck


def test_bundled_log(bundled_log):
    rec = batdeck.read_recording(bundled_log)
    assert rec.format == "log" and rec.kind == "iq"
    assert rec.frames.shape == (200, 340, 2) and rec.frames.dtype == np.int16
    assert rec.header["f_op_hz"] == 50000.0 and rec.header["odr_div"] == 4
    assert rec.t_s[0] == 0.0 and rec.t_s[90] == rec.t_s[89]  # the stale frame
    frames = list(batdeck.RecordingReader(bundled_log))
    assert len(frames) == 200
    assert np.array_equal(frames[7]["data"], rec.frames[7])
    assert frames[7]["line"] == rec.line[7]


def test_log_round_trip(tmp_path, bundled_log):
    rec = batdeck.read_recording(bundled_log)
    out = tmp_path / "copy.log"
    with batdeck.LogWriter(str(out), kind="iq", samples=340, f_op_hz=50000.0,
                           extra={"source": "test"}) as w:
        w.write_recording(rec.t_s[:10], rec.frames[:10])
        w.write(rec.t_s[10], rec.frames[10])
        assert w.rows_written == 11
    back = batdeck.read_recording(out)
    assert np.array_equal(back.frames, rec.frames[:11])
    assert np.array_equal(back.t_s, rec.t_s[:11])
    assert back.header["extra"] == {"source": "test"}


def test_csv_round_trips(tmp_path):
    rng = np.random.default_rng(3)
    amp = rng.integers(0, 65535, size=(5, 340), dtype=np.uint16)
    iq = rng.integers(-32768, 32767, size=(4, 340, 2), dtype=np.int16)
    batdeck.write_amplitude_csv(str(tmp_path / "a.csv"), amp)
    batdeck.write_iq_csv(str(tmp_path / "q.csv"), iq)
    a = batdeck.read_recording(tmp_path / "a.csv")
    q = batdeck.read_recording(tmp_path / "q.csv")
    assert a.format == "amp" and np.array_equal(a.frames, amp) and a.t_s is None
    assert q.format == "iq" and np.array_equal(q.frames, iq)


def test_errors_carry_file_line_column(tmp_path):
    with pytest.raises(batdeck.ParseError) as e:
        batdeck.read_recording("bad.csv", text="1,2,3\n4,x,6\n", format="amp", samples=3)
    assert str(e.value).startswith("bad.csv:2:3: ")
    assert (e.value.file, e.value.line, e.value.column) == ("bad.csv", 2, 3)
    assert e.value.kind == "not a number"
    assert isinstance(e.value, ValueError)
    log = tmp_path / "bad.log"
    log.write_text("# batdeck-log 1\n# f_op_hz: 50000\n# odr_div: 5\n")
    with pytest.raises(batdeck.ParseError, match=r"bad.log:3:\d+: bad ODR divider"):
        batdeck.read_recording(log)
    with pytest.raises(batdeck.ParseError, match="cannot open"):
        batdeck.read_recording(tmp_path / "missing.log", format="log")
    # an empty recording is refused, as batdeck-replay refuses it (it was 0 frames, no error)
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(batdeck.ParseError, match=r"empty.csv: no measurement in the input") as e:
        batdeck.read_recording(empty)
    assert (e.value.kind, e.value.line) == ("empty", 0)
    with pytest.raises(batdeck.ParseError, match="empty recording"):
        batdeck.read_recording("h.log", text="# batdeck-log 1\n# f_op_hz: 50000\n# odr_div: 4\n"
                               "# samples: 3\n# period_s: 0.03\n# kind: amp\n", format="log")
    # the format sniffer counts in words: "1 value" (it said "holds 1 values")
    with pytest.raises(batdeck.ParseError, match=r"the first row holds 1 value, neither 340"):
        batdeck.read_recording("one.csv", text="7\n")
    with pytest.raises(batdeck.ParseError, match=r"the first row holds 2 values, neither 340"):
        batdeck.read_recording("two.csv", text="7,8\n")
    # frame by frame, the same refusal on the first step (it yielded nothing, without an error)
    with pytest.raises(batdeck.ParseError, match=r"empty.csv: no measurement in the input") as e:
        list(batdeck.RecordingReader(empty, format="amp", samples=3))
    assert (e.value.kind, e.value.line) == ("empty", 0)
    comments = tmp_path / "comments.csv"
    comments.write_text("# only a comment\n\n")
    with pytest.raises(batdeck.ParseError, match="empty recording"):
        next(iter(batdeck.RecordingReader(comments, format="amp", samples=3)))
    with pytest.raises(batdeck.ParseError, match="x.csv:2:"):
        batdeck.read_recording("x.csv", text="1,2,3\n4,5\n", format="amp", samples=3)
    short = tmp_path / "short.csv"
    short.write_text("1,2,3\n4,5\n")
    reader = iter(batdeck.RecordingReader(short, format="amp", samples=3))
    assert list(next(reader)["data"]) == [1, 2, 3]
    with pytest.raises(batdeck.ParseError, match=r"short.csv:2:\d+: "):
        next(reader)


def test_writer_refuses_bad_rows(tmp_path):
    w = batdeck.LogWriter(str(tmp_path / "w.log"), kind="amp", samples=4)
    w.write(0.0, np.arange(4, dtype=np.uint16))
    with pytest.raises(ValueError, match="timestamp"):
        w.write(-1.0, np.arange(4, dtype=np.uint16))
    with pytest.raises(ValueError, match="sample count"):
        w.write(1.0, np.arange(5, dtype=np.uint16))
    with pytest.raises(ValueError, match="kind"):
        w.write(1.0, np.zeros((4, 2), np.int16))
    w.close()
    with pytest.raises(ValueError, match="odr_div"):
        batdeck.LogWriter(str(tmp_path / "x.log"), odr_div=3)
    with pytest.raises(ValueError, match=r"kind must be iq or amp \(got 'i'\)"):
        batdeck.LogWriter(str(tmp_path / "x.log"), kind="i")


def test_ground_truth_of_a_version_2_log(tmp_path):
    """batdeck-sim record --profile real writes a version-2 log with the truth of every frame."""
    import subprocess

    from conftest import tool

    log = tmp_path / "real.log"
    subprocess.run([tool("BATDECK_SIM_EXE"), "record", "--profile", "real", "--frames", "5",
                    "--seed", "2", "--log", str(log)], check=True, capture_output=True)
    rec = batdeck.read_recording(log)
    assert rec.kind == "amp" and len(rec) > 0
    t = rec.truth
    assert t is not None and t["known"].all()
    assert t["echo_present"].any()
    present = t["echo_present"]
    assert np.all(np.isfinite(t["distance_m"][present]))
    assert np.all(t["first_index"][present] <= t["peak_index"][present])
    assert np.all(t["peak_index"][present] <= t["last_index"][present])
    assert "concrete" in set(t["material"])
    # the Python writer writes the same version-2 log back, truth and all
    copy = tmp_path / "copy.log"
    with batdeck.LogWriter(str(copy), kind="amp", samples=rec.samples,
                           f_op_hz=rec.header["f_op_hz"], odr_div=rec.header["odr_div"],
                           period_s=rec.header["period_s"], extra=rec.header["extra"],
                           truth=True) as w:
        assert w.version == 2
        w.write_recording(rec.t_s, rec.frames, truth=t)
    back = batdeck.read_recording(copy)
    assert np.array_equal(back.frames, rec.frames) and np.array_equal(back.t_s, rec.t_s)
    assert back.header == rec.header
    for key in ("known", "echo_present", "peak_index", "first_index", "last_index"):
        assert np.array_equal(back.truth[key], t[key]), key
    assert np.array_equal(back.truth["distance_m"], t["distance_m"], equal_nan=True)
    assert back.truth["obstacle"] == t["obstacle"] and back.truth["material"] == t["material"]
    assert copy.read_bytes() == log.read_bytes()


def test_writer_truth_frame_by_frame(tmp_path):
    path = tmp_path / "t.log"
    frame = np.arange(4, dtype=np.uint16) + 1
    with batdeck.LogWriter(str(path), kind="amp", samples=4, truth=True) as w:
        w.write(0.0, frame, truth={"echo_present": True, "distance_m": 1.25, "peak_index": 2,
                                   "obstacle": "glass, door", "material": "glass"})
        w.write(0.03, frame)  # a row without truth
        w.write(0.06, frame, truth={"distance_m": float("nan"), "first_index": -1})
        with pytest.raises(ValueError, match="unknown key 'distance'"):
            w.write(0.09, frame, truth={"distance": 1.0})
    assert path.read_text().startswith("# batdeck-log 2\n")
    t = batdeck.read_recording(path).truth
    assert t["known"].tolist() == [True, False, True]
    assert t["echo_present"].tolist() == [True, False, False]
    assert t["distance_m"][0] == 1.25 and np.isnan(t["distance_m"][2])
    assert t["peak_index"].tolist() == [2, -1, -1] and t["first_index"].tolist() == [-1] * 3
    assert t["obstacle"] == ["glass, door", "", ""] and t["material"] == ["glass", "", ""]
    v1 = batdeck.LogWriter(str(tmp_path / "v1.log"), kind="amp", samples=4)
    assert v1.version == 1
    with pytest.raises(ValueError, match="truth=True"):
        v1.write(0.0, frame, truth={"echo_present": True})
    v1.close()
    assert (tmp_path / "v1.log").read_text().startswith("# batdeck-log 1\n")



def test_no_truth_without_truth_lines(bundled_log):
    assert batdeck.read_recording(bundled_log).truth is None


def test_ground_truth_beside_a_csv(tmp_path):
    # batdeck-sim record --csv FILE writes FILE.truth.csv beside the amplitudes
    amps = np.full((3, 340), 1500, np.uint16)
    path = tmp_path / "wall.csv"
    batdeck.write_amplitude_csv(str(path), amps)
    assert batdeck.read_recording(path).truth is None  # no truth file: no truth
    header = "frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb," \
             "saturated,obstacle,material\n"
    (tmp_path / "wall.truth.csv").write_text(
        header + "0,0,1,2.0000,149,143,156,5680,0,concrete wall,concrete\n"
                 "2,0.416,0,,,,,0,0,,\n")
    t = batdeck.read_recording(path).truth
    assert t["known"].tolist() == [True, False, True]
    assert t["echo_present"].tolist() == [True, False, False]
    assert t["distance_m"][0] == 2.0 and np.isnan(t["distance_m"][1:]).all()
    assert t["peak_index"].tolist() == [149, -1, -1]
    assert t["first_index"][0] == 143 and t["last_index"][0] == 156
    assert t["obstacle"] == ["concrete wall", "", ""] and t["material"][0] == "concrete"
    # frame by frame, the same truth per frame
    rows = list(batdeck.RecordingReader(path))
    assert rows[0]["truth"]["distance_m"] == 2.0 and rows[0]["truth"]["obstacle"] == "concrete wall"
    assert rows[1]["truth"] is None and rows[2]["truth"]["echo_present"] is False
    (tmp_path / "wall.truth.csv").write_text(header + "2,0,1,2.0,149,143,156,1,0,wall,concrete\n"
                                                      "1,0,1,2.0,149,143,156,1,0,wall,concrete\n")
    with pytest.raises(batdeck.ParseError, match=r"wall.truth.csv:3:1: frame 1 after frame 2"):
        batdeck.read_recording(path)
    (tmp_path / "wall.truth.csv").write_text(header + "0,0,yes,2.0,149,143,156,1,0,wall,concrete\n")
    with pytest.raises(batdeck.ParseError, match=r"wall.truth.csv:2:5: echo_present: expected 0 or 1"):
        batdeck.read_recording(path)
    (tmp_path / "wall.truth.csv").write_text(header + "7,0,1,2.0,149,143,156,1,0,wall,concrete\n")
    with pytest.raises(batdeck.ParseError, match=r"wall.truth.csv:2:1: frame 7 outside"):
        batdeck.read_recording(path)


def test_score_truth_counts_as_batdeck_replay_does():
    # frame 0 on the echo, 1 ahead of it (a false alarm), 2 without an echo, 3 rejected
    results = {"status": np.array([0, 0, 0, 1], np.uint8),
               "target": np.array([True, True, False, False]),
               "index": np.array([150, 100, 0, 0], np.uint16)}
    truth = {"known": np.array([True, True, True, True]),
             "echo_present": np.array([True, True, False, True]),
             "first_index": np.array([143, 143, -1, 143]),
             "last_index": np.array([156, 156, -1, 156])}
    s = batdeck.score_truth(results, truth)
    assert (s["frames"], s["with_echo"], s["on_echo"], s["ahead"]) == (3, 2, 1, 1)
    assert (s["missed"], s["behind"], s["without_echo"], s["detected_without_echo"]) == (0, 0, 1, 0)
    assert s["detection_rate"] == 0.5 and abs(s["false_alarm_rate"] - 1 / 3) < 1e-12
    only = batdeck.score_truth(results, truth, frames=np.array([True, False, False, False]))
    assert (only["frames"], only["on_echo"], only["ahead"]) == (1, 1, 0)
    with pytest.raises(ValueError, match="one value per frame"):
        batdeck.score_truth(results, truth, frames=np.array([True]))
    assert batdeck.score_truth(results, truth, frames=[True, False, False, False]) == only
    # frame indices (or numbers) are no mask: cast to bool they would pick the wrong frames
    with pytest.raises(TypeError, match="bool mask"):
        batdeck.score_truth(results, truth, frames=np.array([0, 1, 2, 3]))
    with pytest.raises(TypeError, match="bool mask"):
        batdeck.score_truth(results, truth, frames=[object()] * 4)
    with pytest.raises(ValueError, match="truth has no 'echo_present'"):
        batdeck.score_truth(results, {"known": truth["known"]})
    # a recording without ground truth has Recording.truth None: said in words (it was
    # pybind11's "incompatible function arguments")
    with pytest.raises(ValueError, match="truth is None: the recording has no ground truth"):
        batdeck.score_truth(results, None)
    with pytest.raises(TypeError, match="truth must be a dict of per-frame arrays"):
        batdeck.score_truth(results, [truth])


def test_write_truth_csv_for_a_real_recording(tmp_path):
    # a real recording of a wall at a measured 2.00 m: its truth written from Python, then read
    # beside the CSV by read_recording (and batdeck-replay)
    amps = np.full((4, 340), 1500, np.uint16)
    path = tmp_path / "stand.csv"
    batdeck.write_amplitude_csv(str(path), amps)
    truth = {"known": np.array([True, True, False, True]), "echo_present": np.ones(4, bool),
             "distance_m": np.full(4, 2.0), "peak_index": np.full(4, 150),
             "first_index": np.full(4, 144), "last_index": np.full(4, 156),
             "obstacle": ["wall, west"] * 4, "material": ["concrete"] * 4}
    batdeck.write_truth_csv(str(tmp_path / "stand.truth.csv"), truth, t_s=np.arange(4) * 0.2)
    back = batdeck.read_recording(path).truth
    assert back["known"].tolist() == [True, True, False, True]
    assert back["obstacle"][0] == "wall, west" and back["distance_m"][3] == 2.0
    assert back["first_index"].tolist() == [144, 144, -1, 144]
    with pytest.raises(ValueError, match="one per frame"):
        batdeck.write_truth_csv(str(tmp_path / "x.truth.csv"),
                                {"known": np.ones(3, bool), "echo_present": np.ones(4, bool)})
    with pytest.raises(ValueError, match="'echo_present' holds 1 value, another key 3"):
        batdeck.write_truth_csv(str(tmp_path / "x.truth.csv"),
                                {"known": np.ones(3, bool), "echo_present": np.ones(1, bool)})
    with pytest.raises(ValueError, match="t_s must hold one time per frame"):
        batdeck.write_truth_csv(str(tmp_path / "x.truth.csv"), truth, t_s=[0.0])
    # what the reader would refuse is refused before the file is touched (a t_s of 1e300 wrote
    # 64 uninitialised bytes into the file; a decreasing one a file no reader takes)
    two = {"known": np.ones(2, bool), "echo_present": np.ones(2, bool)}
    bad = tmp_path / "bad.truth.csv"
    with pytest.raises(ValueError, match=r"frame 1: t_s 1e\+300 is not within 0 \.\. 1e9 s"):
        batdeck.write_truth_csv(str(bad), two, t_s=[0.0, 1e300])
    with pytest.raises(ValueError, match="frame 1: t_s 0.5 is earlier than the previous row's 1"):
        batdeck.write_truth_csv(str(bad), two, t_s=[1.0, 0.5])
    assert not bad.exists()
    batdeck.write_truth_csv(str(bad), two, t_s=[0.0, float("nan")])  # NaN: no time, fine
    assert bad.read_text().endswith("\n1,,1,,,,,0,0,,\n")


def test_a_log_refuses_a_sample_count_its_header_contradicts(tmp_path, bundled_log):
    # A log's header sets N; samples= used to be ignored silently for a log (340 frames
    # returned for samples=100). Now it is refused, and the header's own N is accepted.
    for read in (lambda **kw: batdeck.read_recording(bundled_log, **kw),
                 lambda **kw: batdeck.RecordingReader(bundled_log, **kw)):
        with pytest.raises(ValueError, match="header says 340 samples"):
            read(samples=100)
        with pytest.raises(ValueError, match="header says 340 samples"):
            read(format="log", samples=100)
        assert read(samples=340).samples == 340
        assert read().samples == 340
    # a 4-sample log reads without samples= (the CSV default, 340, does not apply to it)
    path = tmp_path / "four.log"
    with batdeck.LogWriter(str(path), kind="amp", samples=4) as w:
        w.write(0.0, np.array([1, 2, 3, 4], np.uint16))
    assert batdeck.read_recording(path).frames.shape == (1, 4)
    assert len(list(batdeck.RecordingReader(path))) == 1
