// SPDX-License-Identifier: Apache-2.0
// The recording formats in Python: the readers of amplitude CSV, IQ CSV and batdeck logs (a
// whole recording into numpy arrays, or frame by frame), the batdeck-log writer and the CSV row
// writers. A refused recording raises batdeck.ParseError with `file:line:column: reason`.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <batdeck/host/formats.hpp>

#include "bindings.hpp"

namespace batdeck_python {

namespace {

namespace host = batdeck::host;

host::RecordingFormat format_from(const std::string& s) {
    host::RecordingFormat f{};
    if (!host::recording_format_from(s, f)) {
        throw py::value_error("format must be amp, iq or log (got '" + s + "')");
    }
    return f;
}

py::object header_dict(const host::LogHeader* h) {
    if (h == nullptr) { return py::none(); }
    py::dict d;
    d["f_op_hz"] = h->f_op_hz;
    d["odr_div"] = batdeck::divisor(h->odr);
    d["samples"] = h->samples;
    d["period_s"] = h->period_s;
    d["kind"] = std::string(batdeck::to_string(h->kind));
    py::dict extra;
    for (const auto& [k, v] : h->extra) { extra[py::str(k)] = v; }
    d["extra"] = extra;
    return d;
}

// A truth index as Python holds it: -1 where unknown.
std::int64_t truth_index(const std::optional<std::size_t>& v) {
    return v ? static_cast<std::int64_t>(*v) : std::int64_t{-1};
}

// Reads every frame of `reader` (without the GIL) into one block per array, with the ground
// truth per frame when the recording has one.
py::dict read_all(host::RecordingReader& reader) {
    const bool iq = reader.kind() == host::SampleKind::iq;
    const std::size_t n = reader.samples();
    std::vector<std::int16_t> pairs;
    std::vector<std::uint16_t> amplitudes;
    std::vector<double> t_s;
    std::vector<std::int64_t> lines;
    std::vector<std::optional<host::LogTruth>> truth;
    bool timed = true;
    {
        py::gil_scoped_release release;
        host::Frame f;
        while (reader.next(f)) {
            if (iq) {
                const auto* q = reinterpret_cast<const std::int16_t*>(f.iq.data());
                pairs.insert(pairs.end(), q, q + 2 * f.iq.size());
            } else {
                amplitudes.insert(amplitudes.end(), f.amplitudes.begin(), f.amplitudes.end());
            }
            timed = timed && f.t_s.has_value();
            t_s.push_back(f.t_s.value_or(0.0));
            lines.push_back(static_cast<std::int64_t>(f.line));
            truth.push_back(reader.truth());
        }
    }
    if (const auto& err = reader.error()) { raise_parse_error(*err); }
    const auto frames = static_cast<py::ssize_t>(lines.size());
    const auto samples = static_cast<py::ssize_t>(n);
    py::dict r;
    r["format"] = std::string(host::to_string(reader.format()));
    r["header"] = header_dict(reader.log_header());
    r["kind"] = std::string(batdeck::to_string(reader.kind()));
    r["samples"] = n;
    r["name"] = reader.name();
    r["frames"] = iq ? py::object(to_numpy(std::move(pairs), {frames, samples, 2}))
                     : py::object(to_numpy(std::move(amplitudes), {frames, samples}));
    r["t_s"] = timed && frames > 0 ? py::object(to_numpy(std::move(t_s), {frames}))
                                   : py::object(py::none());
    r["line"] = to_numpy(std::move(lines), {frames});
    // None without a truth source; a truth file (or version-2 log) that covers no frame gives
    // known all False, as batdeck-replay says "truth for 0 of N frames"
    if (!reader.has_truth()) {
        r["truth"] = py::none();
        return r;
    }
    // the ground truth: NaN / -1 / "" where a frame has no truth row or a field is empty
    using Truth = std::optional<host::LogTruth>;
    const auto index = [](std::optional<std::size_t> host::LogTruth::*i) {
        return [i](const Truth& t) { return t ? truth_index((*t).*i) : std::int64_t{-1}; };
    };
    const auto text = [&truth](std::string host::LogTruth::*s) {
        py::list l;
        for (const Truth& t : truth) { l.append(t ? (*t).*s : std::string()); }
        return l;
    };
    py::dict d;
    d["known"] = column(truth, [](const Truth& t) { return t.has_value(); });
    d["echo_present"] = column(truth, [](const Truth& t) { return t && t->echo_present; });
    d["distance_m"] = column(
        truth, [](const Truth& t) { return t && t->distance_m ? *t->distance_m : std::nan(""); });
    d["peak_index"] = column(truth, index(&host::LogTruth::peak_index));
    d["first_index"] = column(truth, index(&host::LogTruth::first_index));
    d["last_index"] = column(truth, index(&host::LogTruth::last_index));
    d["obstacle"] = text(&host::LogTruth::obstacle);
    d["material"] = text(&host::LogTruth::material);
    r["truth"] = d;
    return r;
}

// A recording of any format, with its ground truth (a version-2 log's truth lines, or the
// FILE.truth.csv beside a CSV read from a path).
py::dict read_any(std::istream* in, const std::string& path, const std::string& format,
                  std::size_t samples) {
    const host::RecordingFormat f = format_from(format);
    auto reader = in != nullptr ? host::RecordingReader(*in, path, f, samples)
                                : host::RecordingReader::open(path, f, samples);
    if (const auto& err = reader.error()) { raise_parse_error(*err); }
    return read_all(reader);
}

// One frame's ground truth as Recording.truth holds it per frame (None without one).
py::object truth_dict(const std::optional<host::LogTruth>& t) {
    if (!t) { return py::none(); }
    py::dict d;
    d["echo_present"] = t->echo_present;
    d["distance_m"] = t->distance_m ? *t->distance_m : std::nan("");
    d["peak_index"] = truth_index(t->peak_index);
    d["first_index"] = truth_index(t->first_index);
    d["last_index"] = truth_index(t->last_index);
    d["obstacle"] = t->obstacle;
    d["material"] = t->material;
    return d;
}

// A reader over a file or a text, frame by frame (Python iteration).
class Reader {
public:
    Reader(const std::string& path, const std::string& format, std::size_t samples)
        : reader_(std::make_unique<host::RecordingReader>(
              host::RecordingReader::open(path, format_from(format), samples))) {
        if (const auto& err = reader_->error()) { raise_parse_error(*err); }
    }

    py::dict next() {
        bool ok = false;
        {
            py::gil_scoped_release release;
            ok = reader_->next(frame_);
        }
        if (!ok) {
            if (const auto& err = reader_->error()) { raise_parse_error(*err); }
            throw py::stop_iteration();
        }
        py::dict d;
        d["index"] = frame_.index;
        d["line"] = frame_.line;
        d["t_s"] = frame_.t_s ? py::object(py::float_(*frame_.t_s)) : py::object(py::none());
        const auto n = static_cast<py::ssize_t>(frame_.samples());
        if (frame_.kind == host::SampleKind::iq) {
            std::vector<std::int16_t> v(2 * frame_.iq.size());
            std::memcpy(v.data(), frame_.iq.data(), v.size() * sizeof(std::int16_t));
            d["data"] = to_numpy(std::move(v), {n, 2});
        } else {
            d["data"] = to_numpy(std::vector<std::uint16_t>(frame_.amplitudes), {n});
        }
        d["truth"] = truth_dict(reader_->truth());
        return d;
    }

    [[nodiscard]] const host::RecordingReader& get() const { return *reader_; }

private:
    std::unique_ptr<host::RecordingReader> reader_;
    host::Frame frame_;
};

// One frame's ground truth from Python: a dict of echo_present, distance_m, peak_index,
// first_index, last_index, obstacle and material (what Recording.truth holds per frame; a missing
// key, None, NaN, a negative index or "" is unknown). `frame` picks element `frame` of array
// values (write_recording), -1 takes scalars (write).
std::optional<host::LogTruth> truth_of(const py::dict& d, py::ssize_t frame) {
    static constexpr const char* keys[] = {"known",      "echo_present", "distance_m",
                                           "peak_index", "first_index",  "last_index",
                                           "obstacle",   "material"};
    for (const auto& [k, v] : d) {
        const auto key = py::str(k).cast<std::string>();
        if (std::find_if(std::begin(keys), std::end(keys),
                         [&](const char* name) { return key == name; }) == std::end(keys)) {
            throw py::value_error("truth: unknown key '" + key +
                                  "' (known, echo_present, distance_m, peak_index, first_index, "
                                  "last_index, obstacle, material)");
        }
    }
    const auto field = [&](const char* key) -> py::object {
        if (!d.contains(key)) { return py::none(); }
        py::object v = d[key];
        return frame < 0 || v.is_none() ? v : py::object(v[py::int_(frame)]);
    };
    if (const py::object known = field("known"); !known.is_none() && !known.cast<bool>()) {
        return std::nullopt;
    }
    host::LogTruth t;
    const py::object present = field("echo_present");
    t.echo_present = !present.is_none() && present.cast<bool>();
    if (const py::object v = field("distance_m"); !v.is_none()) {
        const auto m = v.cast<double>();
        if (std::isfinite(m)) { t.distance_m = m; }
    }
    const auto index = [&](const char* key, std::optional<std::size_t>& out) {
        if (const py::object v = field(key); !v.is_none()) {
            const auto i = v.cast<std::int64_t>();
            if (i >= 0) { out = static_cast<std::size_t>(i); }
        }
    };
    index("peak_index", t.peak_index);
    index("first_index", t.first_index);
    index("last_index", t.last_index);
    if (const std::string why = host::detail::span_problem(t); !why.empty()) {
        throw py::value_error("truth" +
                              (frame < 0 ? std::string() : " of frame " + std::to_string(frame)) +
                              ": " + why);
    }
    if (const py::object v = field("obstacle"); !v.is_none()) {
        t.obstacle = v.cast<std::string>();
    }
    if (const py::object v = field("material"); !v.is_none()) {
        t.material = v.cast<std::string>();
    }
    return t;
}

// The batdeck-log writer over a file.
class LogWriter {
public:
    LogWriter(const std::string& path, const std::string& kind, std::size_t samples, double f_op_hz,
              unsigned odr_div, double period_s, const py::dict& extra, bool truth)
        : path_(path), out_(path, std::ios::binary) {
        if (!out_) { throw py::value_error(path + ": cannot open for writing"); }
        host::LogHeader h;
        h.kind = require_one_of("kind", kind, {"iq", "amp"}) == 0 ? host::SampleKind::iq
                                                                  : host::SampleKind::amplitude;
        h.samples = samples;
        h.f_op_hz = f_op_hz;
        h.odr = odr_divider(odr_div);
        h.period_s = period_s;
        h.truth = truth;
        for (const auto& [k, v] : extra) {
            h.extra.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
        }
        if (const std::string why = host::log_header_problem(h); !why.empty()) {
            throw py::value_error(path + ": " + why);
        }
        writer_.emplace(out_, std::move(h));
    }

    void write(double t_s, const py::array& frame, const std::optional<py::dict>& truth) {
        const Samples kind = kind_of(frame, 1, "write");
        check_kind(kind);
        check_truth(truth);
        const std::optional<host::LogTruth> t = truth ? truth_of(*truth, -1) : std::nullopt;
        const py::array a = kind == Samples::iq ? py::array(carray<std::int16_t>::ensure(frame))
                                                : py::array(carray<std::uint16_t>::ensure(frame));
        check(row(t_s, a.data(), static_cast<std::size_t>(a.shape(0)), t));
    }

    void write_recording(const carray<double>& t_s, const py::array& frames,
                         const std::optional<py::dict>& truth) {
        const Samples kind = kind_of(frames, 2, "write_recording");
        require_per_frame("write_recording: t_s", t_s, frames.shape(0));
        check_kind(kind);
        check_truth(truth);
        const auto count = static_cast<std::size_t>(frames.shape(0));
        std::vector<std::optional<host::LogTruth>> truths;
        if (truth) {
            for (std::size_t f = 0; f < count; ++f) {
                truths.push_back(truth_of(*truth, static_cast<py::ssize_t>(f)));
            }
        }
        const py::array a = kind == Samples::iq ? py::array(carray<std::int16_t>::ensure(frames))
                                                : py::array(carray<std::uint16_t>::ensure(frames));
        const auto n = static_cast<std::size_t>(a.shape(1));
        const std::size_t bytes = static_cast<std::size_t>(a.strides(0));
        const auto* data = static_cast<const std::byte*>(a.data());
        host::WriteStatus s = host::WriteStatus::ok;
        {
            py::gil_scoped_release release;
            for (std::size_t f = 0; f < count && s == host::WriteStatus::ok; ++f) {
                s = row(t_s.data()[f], data + f * bytes, n,
                        truths.empty() ? std::nullopt : truths[f]);
            }
        }
        check(s);
    }

    void close() {
        if (writer_ && !writer_->flush()) { check(writer_->status()); }
        out_.close();
        if (!out_) {
            throw py::value_error(path_ + ": " + host::to_string(host::WriteStatus::stream_error));
        }
    }

    [[nodiscard]] std::size_t rows() const { return writer_->rows_written(); }
    [[nodiscard]] int version() const { return writer_->header().truth ? 2 : 1; }

private:
    void check_truth(const std::optional<py::dict>& truth) const {
        if (truth && !writer_->header().truth) {
            throw py::value_error(path_ + ": ground truth needs LogWriter(..., truth=True), a "
                                          "version-2 log");
        }
    }

    void check_kind(Samples kind) const {
        const bool iq = writer_->header().kind == host::SampleKind::iq;
        if (iq != (kind == Samples::iq) || kind == Samples::magnitudes) {
            check(host::WriteStatus::wrong_kind);
        }
    }

    // One row of `n` samples of the header's kind at `data`, with its truth line when given.
    host::WriteStatus row(double t_s, const void* data, std::size_t n,
                          const std::optional<host::LogTruth>& truth) {
        if (writer_->header().kind == host::SampleKind::iq) {
            const std::span<const batdeck::IqSample> iq(static_cast<const batdeck::IqSample*>(data),
                                                        n);
            return truth ? writer_->write(t_s, iq, *truth) : writer_->write(t_s, iq);
        }
        const std::span<const std::uint16_t> amp(static_cast<const std::uint16_t*>(data), n);
        return truth ? writer_->write(t_s, amp, *truth) : writer_->write(t_s, amp);
    }

    void check(host::WriteStatus s) const {
        if (s != host::WriteStatus::ok) {
            throw py::value_error(path_ + ": " + host::to_string(s));
        }
    }

    std::string path_;
    std::ofstream out_;
    std::optional<host::BatdeckLogWriter> writer_;
};

// One CSV row of `n` samples: uint16 amplitudes, or int16 (q, i) pairs as I/Q samples.
bool csv_row(std::ostream& o, const std::uint16_t* frame, std::size_t n) {
    return host::write_amplitude_csv_row(o, std::span(frame, n));
}
bool csv_row(std::ostream& o, const std::int16_t* frame, std::size_t n) {
    return host::write_iq_csv_row(o,
                                  std::span(reinterpret_cast<const batdeck::IqSample*>(frame), n));
}

// write_amplitude_csv (T = uint16) and write_iq_csv (T = int16): one row per frame.
template <class T>
void write_csv(const std::string& path, const py::array& frames) {
    constexpr bool iq = std::is_same_v<T, std::int16_t>;
    if (kind_of(frames, 2, "write") != (iq ? Samples::iq : Samples::amplitudes)) {
        throw py::type_error(iq ? "write_iq_csv: expected (frames, N, 2) int16"
                                : "write_amplitude_csv: expected (frames, N) uint16");
    }
    const auto a = carray<T>::ensure(frames);
    std::ofstream out(path, std::ios::binary);
    if (!out) { throw py::value_error(path + ": cannot open for writing"); }
    const auto count = static_cast<std::size_t>(a.shape(0));
    const auto n = static_cast<std::size_t>(a.shape(1));
    const std::size_t stride = iq ? 2 * n : n;  // int16 values per frame
    bool ok = true;
    {
        py::gil_scoped_release release;
        for (std::size_t f = 0; f < count && ok; ++f) {
            ok = csv_row(out, a.data() + f * stride, n);
        }
        out.flush();
        ok = ok && static_cast<bool>(out);
    }
    if (!ok) { throw py::value_error(path + ": write failed"); }
}

}  // namespace

void bind_recordings(py::module_& m) {
    m.def(
        "_read",
        [](const std::string& path, const std::string& format, std::size_t samples) {
            return read_any(nullptr, path, format, samples);
        },
        py::arg("path"), py::arg("format"), py::arg("samples"));
    m.def(
        "_read_text",
        [](const std::string& text, const std::string& name, const std::string& format,
           std::size_t samples) {
            std::istringstream in(text);
            return read_any(&in, name, format, samples);
        },
        py::arg("text"), py::arg("name"), py::arg("format"), py::arg("samples"));

    py::class_<Reader>(m, "_Reader")
        .def(py::init<const std::string&, const std::string&, std::size_t>(), py::arg("path"),
             py::arg("format"), py::arg("samples"))
        .def("__iter__", [](py::object self) { return self; })
        .def("__next__", &Reader::next)
        .def_property_readonly("kind",
                               [](const Reader& r) { return batdeck::to_string(r.get().kind()); })
        .def_property_readonly("samples", [](const Reader& r) { return r.get().samples(); })
        .def_property_readonly("frames_read", [](const Reader& r) { return r.get().frames_read(); })
        .def_property_readonly("header",
                               [](const Reader& r) { return header_dict(r.get().log_header()); });

    py::class_<LogWriter>(
        m, "LogWriter",
        "Writes a batdeck log (what read_recording and batdeck-replay read back exactly): the "
        "header on construction, then one row per write(). With truth=True it writes version 2, "
        "whose rows may carry ground truth (as batdeck-sim record writes it); without, version 1, "
        "as the C++ writer (host::BatdeckLogWriter) does for a header without truth. Use it as a "
        "context manager or call close().")
        .def(py::init<const std::string&, const std::string&, std::size_t, double, unsigned, double,
                      const py::dict&, bool>(),
             py::arg("path"), py::arg("kind") = "iq", py::arg("samples") = 340,
             py::arg("f_op_hz") = 50000.0, py::arg("odr_div") = 4, py::arg("period_s") = 0.03,
             py::arg("extra") = py::dict(), py::arg("truth") = false)
        .def("write", &LogWriter::write, py::arg("t_s"), py::arg("frame"),
             py::arg("truth") = py::none(),
             "One row: a timestamp (s, not decreasing) and a (N, 2) int16 or (N,) uint16 frame; "
             "truth (a version-2 log only) is a dict of echo_present, distance_m, peak_index, "
             "first_index, last_index, obstacle and material (missing, None, NaN, -1 or '': "
             "unknown).")
        .def("write_recording", &LogWriter::write_recording, py::arg("t_s"), py::arg("frames"),
             py::arg("truth") = py::none(),
             "Every frame of a (frames, N, 2) int16 or (frames, N) uint16 array; truth (a "
             "version-2 log only) is a dict of per-frame arrays as Recording.truth holds them "
             "(a frame whose 'known' is False gets no truth line).")
        .def_property_readonly("version", &LogWriter::version,
                               "The log's version: 2 with truth, else 1.")
        .def("close", &LogWriter::close, "Flushes and closes the file; a failure raises.")
        .def_property_readonly("rows_written", &LogWriter::rows, "Rows written so far.")
        .def("__enter__", [](py::object self) { return self; })
        .def("__exit__", [](LogWriter& w, const py::args&) { w.close(); });

    m.def(
        "write_truth_csv",
        [](const std::string& path, const py::dict& truth, const py::object& t_s) {
            py::ssize_t frames = -1;
            for (const auto& [k, v] : truth) {
                if (py::isinstance<py::str>(v) || v.is_none()) { continue; }
                const auto n = static_cast<py::ssize_t>(py::len(v));
                if (frames >= 0 && n != frames) {
                    throw py::value_error(
                        "write_truth_csv: '" + py::str(k).cast<std::string>() + "' holds " +
                        host::counted(static_cast<std::size_t>(n), "value") + ", another key " +
                        std::to_string(frames) + " (one per frame)");
                }
                frames = n;
            }
            if (frames < 0) {
                throw py::value_error("write_truth_csv: truth holds no per-frame arrays");
            }
            carray<double> times;
            const bool timed = !t_s.is_none();
            if (timed) {
                times = carray<double>::ensure(t_s);
                if (!times || times.size() != frames) {
                    PyErr_Clear();
                    throw py::value_error("write_truth_csv: t_s must hold one time per frame (" +
                                          std::to_string(frames) + ")");
                }
            }
            // every row checked before the file is touched: what the reader would refuse is
            // refused here (a t_s of 1e300 wrote garbage), and no half-written file is left
            std::vector<host::TruthCsvRow> rows;
            std::optional<double> last_t_s;  // of the latest row with a time
            for (py::ssize_t f = 0; f < frames; ++f) {
                const std::optional<host::LogTruth> t = truth_of(truth, f);
                if (!t) { continue; }
                host::TruthCsvRow row;
                row.frame = static_cast<std::size_t>(f);
                row.t_s = timed ? times.at(f) : std::nan("");  // no time: an empty t_s field
                row.truth = *t;
                std::string why = host::truth_csv_row_problem(row);
                if (why.empty() && row.t_s == row.t_s) {
                    if (last_t_s && row.t_s < *last_t_s) {
                        why = "t_s " + host::detail::format_double(row.t_s) +
                              " is earlier than the previous row's " +
                              host::detail::format_double(*last_t_s);
                    }
                    last_t_s = row.t_s;
                }
                if (!why.empty()) {
                    throw py::value_error("write_truth_csv: frame " + std::to_string(f) + ": " +
                                          why);
                }
                rows.push_back(std::move(row));
            }
            std::ofstream out(path, std::ios::binary);
            if (!out) { throw py::value_error(path + ": cannot open for writing"); }
            bool ok = host::write_truth_csv_header(out);
            for (const host::TruthCsvRow& row : rows) {
                if (!ok) { break; }
                ok = host::write_truth_csv_row(out, row);
            }
            out.flush();
            if (!ok || !out) { throw py::value_error(path + ": write failed"); }
        },
        py::arg("path"), py::arg("truth"), py::arg("t_s") = py::none(),
        "Writes a truth CSV (the FILE.truth.csv read_recording and batdeck-replay read beside "
        "FILE.csv) from a dict of per-frame arrays as Recording.truth holds them (a frame whose "
        "'known' is False gets no row; missing keys, NaN, -1 and \"\" are unknown); t_s: the "
        "frames' times, written with 6 decimals (without: empty fields), which read_recording and "
        "batdeck-replay take as the CSV's frame times. E.g. the measured distance of a wall for a "
        "real recording.");
    m.def(
        "score_truth",
        [](const py::dict& results, const py::object& truth_arg, const py::object& frames) {
            // Recording.truth is None without ground truth: say so, not pybind11's signature
            if (truth_arg.is_none()) {
                throw py::value_error("score_truth: truth is None: the recording has no ground "
                                      "truth (a version-2 log's truth lines, or a FILE.truth.csv "
                                      "beside a CSV: batdeck.write_truth_csv writes one)");
            }
            if (!py::isinstance<py::dict>(truth_arg)) {
                throw py::type_error("score_truth: truth must be a dict of per-frame arrays, as "
                                     "Recording.truth holds them");
            }
            const auto truth = truth_arg.cast<py::dict>();
            const auto get = [](const py::dict& d, const char* key,
                                const char* what) -> py::object {
                if (!d.contains(key)) {
                    throw py::value_error(std::string("score_truth: ") + what + " has no '" + key +
                                          "'");
                }
                return d[key];
            };
            const auto status = carray<std::uint8_t>::ensure(get(results, "status", "results"));
            const auto target = carray<bool>::ensure(get(results, "target", "results"));
            const auto index = carray<std::uint16_t>::ensure(get(results, "index", "results"));
            const auto known = carray<bool>::ensure(get(truth, "known", "truth"));
            const auto present = carray<bool>::ensure(get(truth, "echo_present", "truth"));
            const auto first = carray<std::int64_t>::ensure(get(truth, "first_index", "truth"));
            const auto last = carray<std::int64_t>::ensure(get(truth, "last_index", "truth"));
            const bool masked = !frames.is_none();
            carray<bool> mask;
            if (masked) {
                // A mask of frame indices or of numbers cast to bool would count silently wrong
                // frames: only bools are taken.
                const py::array as_array = py::module_::import("numpy").attr("asarray")(frames);
                if (as_array.dtype().kind() != 'b') {
                    throw py::type_error("score_truth: frames must be a bool mask, one value per "
                                         "frame (e.g. results['adaptive_rule']), not " +
                                         std::string(py::str(as_array.dtype())) + " values");
                }
                mask = carray<bool>::ensure(as_array);
            }
            if (!status || !target || !index || !known || !present || !first || !last ||
                (masked && !mask)) {
                PyErr_Clear();
                throw py::type_error("score_truth: results, truth and frames must be arrays of "
                                     "numbers (process_recording's results, Recording.truth)");
            }
            const py::ssize_t n = status.size();
            for (const py::ssize_t size :
                 {target.size(), index.size(), known.size(), present.size(), first.size(),
                  last.size(), masked ? mask.size() : n}) {
                if (size != n) {
                    throw py::value_error(
                        "score_truth: results, truth and frames must hold one "
                        "value per frame (" +
                        host::counted(static_cast<std::size_t>(n), "status value") +
                        ", another array " + std::to_string(size) + ")");
                }
            }
            host::TruthScore score;
            for (py::ssize_t k = 0; k < n; ++k) {
                // a span that ends before it starts would count detections near it on the echo
                if (known.at(k) && first.at(k) >= 0 && last.at(k) >= 0 &&
                    first.at(k) > last.at(k)) {
                    throw py::value_error("score_truth: frame " + std::to_string(k) +
                                          ": first_index " + std::to_string(first.at(k)) +
                                          " after last_index " + std::to_string(last.at(k)));
                }
                if (status.at(k) != 0 || (masked && !mask.at(k))) { continue; }  // not processed
                std::optional<host::LogTruth> t;
                if (known.at(k)) {
                    t.emplace();
                    t->echo_present = present.at(k);
                    if (first.at(k) >= 0) {
                        t->first_index = static_cast<std::size_t>(first.at(k));
                    }
                    if (last.at(k) >= 0) { t->last_index = static_cast<std::size_t>(last.at(k)); }
                }
                batdeck::Detection d;
                d.target = target.at(k);
                d.index = index.at(k);
                score.add(t, d);
            }
            py::dict r;
            for (const auto& f : host::TruthScore::fields) { r[f.name] = score.*f.member; }
            r["detection_rate"] = score.detection_rate();
            r["false_alarm_rate"] = score.false_alarm_rate();
            return r;
        },
        py::arg("results"), py::arg("truth"), py::arg("frames") = py::none(),
        "First detections against the ground truth, as batdeck-replay scores them (TruthScore): "
        "results of process_recording, truth of Recording.truth, frames an optional bool mask "
        "(e.g. results['adaptive_rule']). Counts the processed frames with truth: on_echo (within "
        "8 samples of the echo's half-height span), ahead (false alarms), behind, missed, "
        "detected_without_echo; detection_rate = on_echo / with_echo, false_alarm_rate = ahead / "
        "frames.");
    m.def("write_amplitude_csv", &write_csv<std::uint16_t>, py::arg("path"), py::arg("frames"),
          "Writes (frames, N) uint16 amplitudes as an amplitude CSV (one row per frame).");
    m.def("write_iq_csv", &write_csv<std::int16_t>, py::arg("path"), py::arg("frames"),
          "Writes (frames, N, 2) int16 (q, i) pairs as an IQ CSV (q0,i0,q1,i1,... per row).");
}

}  // namespace batdeck_python
