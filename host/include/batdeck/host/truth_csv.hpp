// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The ground truth beside a CSV recording (host only). `batdeck-sim record --profile real
/// --format amp --csv FILE.csv` writes FILE.truth.csv next to the amplitudes, one row per frame
/// after a header that names the columns:
///
///     frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb,saturated,obstacle,material
///     0,0.000000,1,2.0003,149,143,156,5512,0,concrete wall,concrete
///     1,0.208333,0,,,,,0,0,,
///
/// Columns are found by name: `frame` and `echo_present` are required, t_s, distance_m,
/// peak_index, first_index, last_index, obstacle and material are read when present (an empty
/// field: none), any other column is ignored. Rows come in increasing frame order (the reader
/// streams them beside the recording: memory stays constant); a frame without a row has no truth,
/// a row for a frame the recording lacks is an error. A span whose first_index lies after its
/// last_index is an error, and so is a t_s earlier than the previous row's: a CSV recording has
/// no time column, so the times of its truth rows are its frames' (RecordingReader). Blanks around a field are not part of it; a field may
/// be quoted (" a, b ", "" for a quote) but not span lines; CRLF line ends are read. The fields
/// mean what a version-2 log's truth lines mean (LogTruth). write_truth_csv_header() and
/// write_truth_csv_row() write the format.

#include <charconv>
#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "batdeck/host/batdeck_log.hpp"
#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/text_reader.hpp"

namespace batdeck::host {

/// Where the ground truth of CSV recording `csv` lies: FILE.truth.csv for FILE.csv.
[[nodiscard]] inline std::filesystem::path truth_csv_path(const std::filesystem::path& csv) {
    std::filesystem::path p = csv;
    p.replace_extension(".truth.csv");
    return p;
}

/// The header line batdeck-sim writes (write_truth_csv_header).
inline constexpr std::string_view truth_csv_columns =
    "frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb,saturated,"
    "obstacle,material";

/// One row as batdeck-sim writes it: the frame, its time, its truth, and two columns the reader
/// ignores (the echo's coherent peak in this frame and whether a sample clipped).
struct TruthCsvRow {
    std::size_t frame = 0;   ///< 0-based, in increasing order
    double t_s = 0.0;        ///< seconds from frame 0 (NaN: unknown, written as an empty field)
    LogTruth truth;          ///< what the reader gives back
    double peak_lsb = 0.0;   ///< the first echo's coherent peak (0: none)
    bool saturated = false;  ///< a sample clipped at 65535
};

/// Writes the header line; false when the stream failed.
inline bool write_truth_csv_header(std::ostream& out) {
    out << truth_csv_columns << '\n';
    return static_cast<bool>(out);
}

/// Why `r` cannot be written as a row that TruthCsvReader reads back (empty when it can): a t_s
/// neither NaN (no time) nor within 0 .. 1e9 s, a distance outside 0 .. 1e6 m, a peak that is not
/// finite within 0 .. 1e9 LSB, or a span the reader refuses (detail::span_problem).
[[nodiscard]] inline std::string truth_csv_row_problem(const TruthCsvRow& r) {
    if (r.t_s == r.t_s && !(r.t_s >= 0.0 && r.t_s < 1e9)) {
        return "t_s " + detail::format_double(r.t_s) + " is not within 0 .. 1e9 s";
    }
    if (r.truth.distance_m && !(*r.truth.distance_m >= 0.0 && *r.truth.distance_m < 1e6)) {
        return "distance_m " + detail::format_double(*r.truth.distance_m) +
               " is not within 0 .. 1e6 m";
    }
    if (!(r.peak_lsb >= 0.0 && r.peak_lsb < 1e9)) {
        return "peak_lsb " + detail::format_double(r.peak_lsb) + " is not within 0 .. 1e9 LSB";
    }
    return detail::span_problem(r.truth);
}

/// Writes one row (time with 6 decimals, 1 us; distance with 4 decimals, 0.1 mm; names quoted
/// when they hold a comma, a quote or a line break); false when the stream failed, or, writing
/// nothing, when the row has a truth_csv_row_problem (a t_s of 1e300 did not fit the number
/// buffer and wrote its uninitialised bytes).
inline bool write_truth_csv_row(std::ostream& out, const TruthCsvRow& r) {
    if (!truth_csv_row_problem(r).empty()) { return false; }
    const auto fixed = [](std::string& s, double v, int digits) {
        char buf[64];  // enough for the bounds above: at most 10 digits, a point and 6 decimals
        const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, digits);
        if (res.ec == std::errc{}) { s.append(buf, res.ptr); }
    };
    const auto index = [](std::string& s, const std::optional<std::size_t>& i) {
        if (i) { detail::append_integer(s, *i); }
    };
    const auto name = [](std::string& s, const std::string& n) {
        const bool edge_blank = !n.empty() && (n.front() == ' ' || n.front() == '\t' ||
                                               n.back() == ' ' || n.back() == '\t');
        if (!edge_blank && n.find_first_of(",\"\r\n") == std::string::npos) {
            s += n;
            return;
        }
        s += '"';
        for (const char ch : n) {
            s += ch == '"' ? std::string_view("\"\"") : std::string_view(&ch, 1);
        }
        s += '"';
    };
    std::string row;
    detail::append_integer(row, r.frame);
    row += ',';
    if (r.t_s == r.t_s) { fixed(row, r.t_s, 6); }  // NaN: no time
    row += r.truth.echo_present ? ",1," : ",0,";
    if (r.truth.distance_m) { fixed(row, *r.truth.distance_m, 4); }
    row += ',';
    index(row, r.truth.peak_index);
    row += ',';
    index(row, r.truth.first_index);
    row += ',';
    index(row, r.truth.last_index);
    row += ',';
    fixed(row, r.peak_lsb, 0);
    row += r.saturated ? ",1," : ",0,";
    name(row, r.truth.obstacle);
    row += ',';
    name(row, r.truth.material);
    row += '\n';
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
    return static_cast<bool>(out);
}

/// Streams a truth CSV beside the frames of its recording.
///
///     auto truth = TruthCsvReader::open(truth_csv_path("wall.csv"));
///     while (csv.next(frame)) { const std::optional<LogTruth> t = truth.at(frame.index); ... }
///     if (!truth.finish(csv.frames_read())) { std::cerr << truth.error()->message() << '\n'; }
class TruthCsvReader : public TextReader<TruthCsvReader> {
public:
    /// Reads `in` (which must outlive the reader) and its header line; `name` is used in
    /// messages.
    TruthCsvReader(std::istream& in, std::string name, ReaderOptions options = {})
        : TruthCsvReader(detail::ReaderCore(in, std::move(name), options)) {}

    /// The truth of frame `frame` (0-based); frames must be asked for in increasing order.
    /// Empty when the file has no row for it, or on an error (then error() is set).
    [[nodiscard]] std::optional<LogTruth> at(std::size_t frame) {
        while (!core_.error && (!pending_ || pending_frame_ < frame)) {
            if (pending_ && pending_frame_ < frame) { pending_.reset(); }  // no such frame asked
            if (!read_row()) { break; }
        }
        time_s_.reset();
        if (!core_.error && pending_ && pending_frame_ == frame) {
            std::optional<LogTruth> t = std::move(pending_);
            pending_.reset();
            time_s_ = pending_t_s_;
            return t;
        }
        return std::nullopt;
    }

    /// The t_s of the row the last at() returned, if it has one.
    [[nodiscard]] const std::optional<double>& time_s() const noexcept { return time_s_; }
    /// True when the header names a t_s column.
    [[nodiscard]] bool has_times() const noexcept { return index_[time_col] != absent; }

    /// At the end of a recording of `frames` frames: false (and error() set) when the file holds
    /// a row for a later frame, or held an error.
    [[nodiscard]] bool finish(std::size_t frames) {
        if (!core_.error && (pending_ || read_row())) {
            (void)core_.fail(pending_line_, 1, ParseErrorKind::out_of_range,
                             "frame " + std::to_string(pending_frame_) +
                                 " outside the recording's " + counted(frames, "frame"));
        }
        pending_.reset();
        return !core_.error;
    }

private:
    friend class TextReader<TruthCsvReader>;  // open()

    enum Column : unsigned char {
        frame_col,
        present_col,
        distance_col,
        peak_col,
        first_col,
        last_col,
        obstacle_col,
        material_col,
        time_col,
        columns
    };
    static constexpr std::string_view column_names[columns] = {
        "frame",      "echo_present", "distance_m", "peak_index", "first_index",
        "last_index", "obstacle",     "material",   "t_s"};
    static constexpr std::size_t absent = static_cast<std::size_t>(-1);

    explicit TruthCsvReader(detail::ReaderCore core) : TextReader(std::move(core)) {
        if (!core_.error) { read_header(); }
    }

    // One line's fields, quotes removed, with the 1-based column each starts at.
    bool split(std::string_view line, std::size_t line_no) {
        fields_.clear();
        starts_.clear();
        if (!line.empty() && line.back() == '\r') { line.remove_suffix(1); }  // CRLF
        const auto blank = [](char ch) { return ch == ' ' || ch == '\t'; };
        std::size_t i = 0;
        for (;;) {
            std::string f;
            while (i < line.size() && blank(line[i])) { ++i; }  // blanks around a field
            const std::size_t start = i + 1;
            if (i < line.size() && line[i] == '"') {
                ++i;
                for (;;) {
                    if (i >= line.size()) {
                        return core_.fail(line_no, start, ParseErrorKind::not_a_number,
                                          "a quoted field does not end on its line");
                    }
                    if (line[i] == '"') {
                        if (i + 1 < line.size() && line[i + 1] == '"') {
                            f += '"';
                            i += 2;
                            continue;
                        }
                        ++i;
                        break;
                    }
                    f += line[i++];
                }
                while (i < line.size() && blank(line[i])) { ++i; }
                if (i < line.size() && line[i] != ',') {
                    return core_.fail(line_no, i + 1, ParseErrorKind::not_a_number,
                                      "expected ',' after a quoted field");
                }
            } else {
                const std::size_t comma = line.find(',', i);
                const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
                f.assign(line.substr(i, end - i));
                while (!f.empty() && blank(f.back())) { f.pop_back(); }
                i = end;
            }
            fields_.push_back(std::move(f));
            starts_.push_back(start);
            if (i >= line.size()) { return true; }
            ++i;  // the comma
        }
    }

    void read_header() {
        std::string_view line;
        bool terminated = false;
        if (!core_.next_row(line, terminated)) {
            if (!core_.error) {
                (void)core_.fail(0, 0, ParseErrorKind::bad_header,
                                 "empty: expected a header line naming the columns (frame,"
                                 "echo_present,...)");
            }
            return;
        }
        const std::size_t line_no = core_.lines.line_number();
        if (!split(line, line_no)) { return; }
        width_ = fields_.size();
        for (std::size_t c = 0; c < columns; ++c) {
            index_[c] = absent;
            for (std::size_t k = 0; k < fields_.size(); ++k) {
                if (fields_[k] == column_names[c]) { index_[c] = k; }
            }
        }
        for (const Column c : {frame_col, present_col}) {
            if (index_[c] == absent) {
                (void)core_.fail(line_no, 1, ParseErrorKind::bad_header,
                                 "the header names no '" + std::string(column_names[c]) +
                                     "' column (expected frame,echo_present,distance_m,...)");
                return;
            }
        }
    }

    bool integer(std::size_t line_no, Column c, long long hi, std::optional<std::size_t>& out) {
        out.reset();
        if (index_[c] == absent || fields_[index_[c]].empty()) { return true; }
        long long v = 0;
        const std::string& f = fields_[index_[c]];
        const detail::NumberParse r = detail::parse_integer(f, 0, hi, v);
        if (r != detail::NumberParse::ok) {
            return core_.fail(line_no, starts_[index_[c]],
                              r == detail::NumberParse::out_of_range ? ParseErrorKind::out_of_range
                                                                     : ParseErrorKind::not_a_number,
                              std::string(column_names[c]) + ": expected an integer 0.." +
                                  std::to_string(hi) + ", found " + detail::quoted(f));
        }
        out = static_cast<std::size_t>(v);
        return true;
    }

    // The next row into pending_; false at the end or on an error.
    bool read_row() {
        std::string_view line;
        bool terminated = false;
        if (!core_.next_row(line, terminated)) { return false; }
        const std::size_t line_no = core_.lines.line_number();
        if (!terminated) {
            return core_.fail(line_no, line.size() + 1, ParseErrorKind::truncated_line,
                              "the file ends inside a row (no final newline)");
        }
        if (!split(line, line_no)) { return false; }
        if (fields_.size() != width_) {
            return core_.fail(line_no, 1, ParseErrorKind::wrong_count,
                              "expected " + std::to_string(width_) +
                                  " fields as the header, found " + std::to_string(fields_.size()));
        }
        std::optional<std::size_t> frame;
        if (!integer(line_no, frame_col, (1LL << 40), frame)) { return false; }
        if (!frame) {
            return core_.fail(line_no, starts_[index_[frame_col]], ParseErrorKind::not_a_number,
                              "frame: expected the frame's number, found an empty field");
        }
        if (any_row_ && *frame <= last_frame_) {
            return core_.fail(line_no, starts_[index_[frame_col]], ParseErrorKind::out_of_range,
                              "frame " + std::to_string(*frame) + " after frame " +
                                  std::to_string(last_frame_) + ": rows must come in frame order");
        }
        LogTruth t;
        const std::string& p = fields_[index_[present_col]];
        if (p != "0" && p != "1") {
            return core_.fail(line_no, starts_[index_[present_col]], ParseErrorKind::not_a_number,
                              "echo_present: expected 0 or 1, found " + detail::quoted(p));
        }
        t.echo_present = p == "1";
        if (index_[distance_col] != absent && !fields_[index_[distance_col]].empty()) {
            double d = 0.0;
            const std::string& f = fields_[index_[distance_col]];
            if (detail::parse_real(f, d) != detail::NumberParse::ok || !(d >= 0.0) || !(d < 1e6)) {
                return core_.fail(
                    line_no, starts_[index_[distance_col]], ParseErrorKind::not_a_number,
                    "distance_m: expected a distance in metres, found " + detail::quoted(f));
            }
            t.distance_m = d;
        }
        const auto hi = static_cast<long long>(max_recording_samples);
        if (!integer(line_no, peak_col, hi, t.peak_index) ||
            !integer(line_no, first_col, hi, t.first_index) ||
            !integer(line_no, last_col, hi, t.last_index)) {
            return false;
        }
        if (const std::string why = detail::span_problem(t); !why.empty()) {
            // located at the end it has (a header may name only one of the two columns)
            const Column at = t.first_index ? first_col : last_col;
            return core_.fail(line_no, starts_[index_[at]], ParseErrorKind::out_of_range, why);
        }
        std::optional<double> t_s;
        if (index_[time_col] != absent && !fields_[index_[time_col]].empty()) {
            double v = 0.0;
            const std::string& f = fields_[index_[time_col]];
            if (detail::parse_real(f, v) != detail::NumberParse::ok || !(v >= 0.0) || !(v < 1e9)) {
                return core_.fail(line_no, starts_[index_[time_col]], ParseErrorKind::not_a_number,
                                  "t_s: expected seconds from frame 0, found " + detail::quoted(f));
            }
            if (last_t_s_ && v < *last_t_s_) {
                std::string previous;
                detail::append_double(previous, *last_t_s_);
                return core_.fail(line_no, starts_[index_[time_col]], ParseErrorKind::out_of_range,
                                  "t_s " + f + " is earlier than the previous row's " + previous);
            }
            t_s = v;
            last_t_s_ = v;
        }
        if (index_[obstacle_col] != absent) { t.obstacle = fields_[index_[obstacle_col]]; }
        if (index_[material_col] != absent) { t.material = fields_[index_[material_col]]; }
        any_row_ = true;
        last_frame_ = *frame;
        pending_frame_ = *frame;
        pending_line_ = line_no;
        pending_ = std::move(t);
        pending_t_s_ = t_s;
        return true;
    }

    std::size_t index_[columns] = {};
    std::size_t width_ = 0;
    std::vector<std::string> fields_;
    std::vector<std::size_t> starts_;
    std::optional<LogTruth> pending_;
    std::optional<double> pending_t_s_;
    std::optional<double> time_s_;    // of the row at() returned last
    std::optional<double> last_t_s_;  // of the latest row with a time
    std::size_t pending_frame_ = 0;
    std::size_t pending_line_ = 0;
    std::size_t last_frame_ = 0;
    bool any_row_ = false;
};

}  // namespace batdeck::host
