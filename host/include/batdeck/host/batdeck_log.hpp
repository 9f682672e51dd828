// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The batdeck log: a self-describing, versioned text recording (host only).
///
///     # batdeck-log 1
///     # f_op_hz: 50000
///     # odr_div: 4
///     # samples: 340
///     # period_s: 0.03
///     # kind: amp
///     # sensor: front            <- any other key is kept (LogHeader::extra)
///     0,1712,1650,...,1590       <- t_s, then N amplitudes (kind amp) or 2N ints q0,i0,... (iq)
///     0.03,1698,1677,...,1602
///
/// Header: the first line is `# batdeck-log <version>` (version 1). Then, up to the first
/// data row, `# key: value` lines; required keys are f_op_hz (20000..250000 Hz, the sensor's
/// calibrated operating frequency), odr_div (2, 4 or 8), samples (1..4096; the ICU-30201
/// delivers up to 340), period_s (> 0, the measurement period) and kind (amp or iq). A key
/// may appear once; unknown keys are kept in file order; `#` lines without "key:" and blank
/// lines are comments.
///
/// Rows: `t_s,v0,v1,...`: a timestamp in seconds (std::from_chars general format: finite,
/// non-decreasing; a repeated timestamp is allowed and marks a stale frame for the sensing
/// loop), then the values with the CSV rules of amplitude_csv.hpp / iq_csv.hpp. `#` lines
/// between rows are comments. BatdeckLogWriter writes exactly what BatdeckLogReader reads.
///
/// Version 2 (issue 14) adds ground truth, for recordings of simulated sensors: a line
///
///     # truth: 1,2,149,143,156,concrete wall,concrete
///
/// before a row gives that row's truth: echo present (0/1), the true distance of the first
/// echo in metres, its peak, first and last sample at half height, the obstacle and its
/// material (empty fields: unknown; `%`, `,` and control bytes of the names are written as
/// %XX). A version-2 log without truth lines is a version-1 log; this reader reads both, and
/// the writer writes version 1 unless LogHeader::truth is set.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/text_reader.hpp"

namespace batdeck::host {

/// The newest format version this library reads and writes (1 is read as well, and written
/// when a log carries no ground truth).
inline constexpr int batdeck_log_version = 2;
/// The oldest format version this library reads.
inline constexpr int batdeck_log_min_version = 1;

/// The ground truth of one frame (version 2; see the file comment).
struct LogTruth {
    /// The sensor really returned an echo in this frame (in range, not faded).
    bool echo_present = false;
    std::optional<double> distance_m;  ///< of the first echo (also when it faded out)
    /// Sample of the echo's peak.
    std::optional<std::size_t> peak_index;
    /// First sample of the echo at half its peak height.
    std::optional<std::size_t> first_index;
    /// Last sample of the echo at half its peak height.
    std::optional<std::size_t> last_index;
    /// Name of the obstacle that returned the first echo (empty: unknown).
    std::string obstacle;
    /// Its material (empty: unknown).
    std::string material;

    friend bool operator==(const LogTruth&, const LogTruth&) = default;
};
/// Limits on the unknown header keys a reader keeps (memory stays bounded).
inline constexpr std::size_t max_log_extra_entries = 256;
inline constexpr std::size_t max_log_extra_bytes = 64 * 1024;  ///< keys + values

/// The settings a batdeck log carries.
struct LogHeader {
    double f_op_hz = 50000.0;           ///< calibrated operating frequency of the sensor
    OdrDivider odr = OdrDivider::div4;  ///< ODR = f_op / N
    std::size_t samples = 340;          ///< samples (amplitudes or I/Q pairs) per measurement
    double period_s = 0.030;            ///< measurement period
    /// Amplitudes (`kind: amp`) or I/Q (`kind: iq`).
    SampleKind kind = SampleKind::amplitude;
    /// Version 2: rows may carry ground truth (`# truth:` lines). Set by the reader from the
    /// version line; the writer writes version 2 when it is set.
    bool truth = false;
    /// Keys other than the five above, in file order (e.g. {"sensor", "front"}).
    std::vector<std::pair<std::string, std::string>> extra;

    /// Integers per data row after the timestamp: N (amp) or 2N (iq).
    [[nodiscard]] std::size_t values_per_row() const noexcept {
        return kind == SampleKind::iq ? 2 * samples : samples;
    }

    /// The sample geometry of the recording (speed of sound and CIC correction at their
    /// defaults: a log does not carry them).
    [[nodiscard]] SampleGeometry geometry() const noexcept {
        SampleGeometry g{};
        g.f_op_hz = static_cast<float>(f_op_hz);
        g.odr = odr;
        return g;
    }

    friend bool operator==(const LogHeader&, const LogHeader&) = default;
};

namespace detail {

[[nodiscard]] constexpr bool is_key_char(char c) noexcept {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
}

inline constexpr std::string_view log_required_keys[] = {"f_op_hz", "odr_div", "samples",
                                                         "period_s", "kind"};

[[nodiscard]] constexpr bool f_op_in_range(double f) noexcept {
    return f >= 20000.0 && f <= 250000.0;  // false for NaN
}

[[nodiscard]] inline bool period_ok(double p) noexcept { return std::isfinite(p) && p > 0.0; }

// names in truth lines: '%', ',' and control bytes as %XX
inline void append_truth_name(std::string& out, std::string_view name) {
    constexpr char hex[] = "0123456789ABCDEF";
    for (const char c : name) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '%' || c == ',' || u < 0x20 || u == 0x7F) {
            out += '%';
            out += hex[u >> 4U];
            out += hex[u & 15U];
        } else {
            out += c;
        }
    }
}

[[nodiscard]] inline bool decode_truth_name(std::string_view in, std::string& out) {
    out.clear();
    const auto nibble = [](char c) -> int {
        if (c >= '0' && c <= '9') { return c - '0'; }
        if (c >= 'A' && c <= 'F') { return c - 'A' + 10; }
        if (c >= 'a' && c <= 'f') { return c - 'a' + 10; }
        return -1;
    };
    for (std::size_t k = 0; k < in.size(); ++k) {
        if (in[k] != '%') {
            out += in[k];
            continue;
        }
        if (k + 2 >= in.size()) { return false; }
        const int hi = nibble(in[k + 1]);
        const int lo = nibble(in[k + 2]);
        if (hi < 0 || lo < 0) { return false; }
        out += static_cast<char>(hi * 16 + lo);
        k += 2;
    }
    return true;
}

/// Why a truth's half-height span cannot be an echo (one end without the other: it would place
/// no echo, so the frame would score as without one; first_index after last_index: scored, it
/// would count any detection near it as "on the echo"); empty when it is fine.
[[nodiscard]] inline std::string span_problem(const LogTruth& t) {
    // half a span would place no echo: every such frame would score as "without an echo"
    if (t.first_index.has_value() != t.last_index.has_value()) {
        return t.first_index ? "first_index " + std::to_string(*t.first_index) +
                                   " without a last_index: an echo's span needs both ends"
                             : "last_index " + std::to_string(*t.last_index) +
                                   " without a first_index: an echo's span needs both ends";
    }
    if (t.first_index && t.last_index && *t.first_index > *t.last_index) {
        return "first_index " + std::to_string(*t.first_index) + " after last_index " +
               std::to_string(*t.last_index) + ": an echo's span must not end before it starts";
    }
    return {};
}

/// "1,2,149,143,156,concrete wall,concrete"
inline std::string format_truth(const LogTruth& t) {
    std::string s = t.echo_present ? "1," : "0,";
    if (t.distance_m) { append_double(s, *t.distance_m); }
    for (const auto& v : {t.peak_index, t.first_index, t.last_index}) {
        s += ',';
        if (v) { append_integer(s, *v); }
    }
    s += ',';
    append_truth_name(s, t.obstacle);
    s += ',';
    append_truth_name(s, t.material);
    return s;
}

/// Parses the value of a truth line; an empty string on success, else the reason.
[[nodiscard]] inline std::string parse_truth(std::string_view v, LogTruth& t) {
    t = LogTruth{};
    std::string_view f[7];
    std::size_t n = 0;
    std::size_t b = 0;
    for (std::size_t k = 0; k <= v.size(); ++k) {
        if (k == v.size() || v[k] == ',') {
            if (n == 7) { return "a truth line holds 7 fields, found more"; }
            f[n++] = trim(v.substr(b, k - b));
            b = k + 1;
        }
    }
    if (n != 7) { return "a truth line holds 7 fields, found " + std::to_string(n); }
    if (f[0] == "1") {
        t.echo_present = true;
    } else if (f[0] != "0") {
        return "echo present must be 0 or 1, found " + quoted(f[0], "nothing");
    }
    if (!f[1].empty()) {
        double d = 0.0;
        if (parse_real(f[1], d) != NumberParse::ok || !std::isfinite(d) || d < 0.0) {
            return "bad true distance " + quoted(f[1]);
        }
        t.distance_m = d;
    }
    std::optional<std::size_t>* idx[3] = {&t.peak_index, &t.first_index, &t.last_index};
    for (std::size_t k = 0; k < 3; ++k) {
        if (f[2 + k].empty()) { continue; }
        long long x = 0;
        if (parse_integer(f[2 + k], 0, static_cast<long long>(max_recording_samples), x) !=
            NumberParse::ok) {
            return "bad sample index " + quoted(f[2 + k]);
        }
        *idx[k] = static_cast<std::size_t>(x);
    }
    if (std::string why = span_problem(t); !why.empty()) { return why; }
    if (!decode_truth_name(f[5], t.obstacle) || !decode_truth_name(f[6], t.material)) {
        return "bad %XX escape in a name";
    }
    return {};
}

/// The value of a `# truth:` line, or nullopt for any other line.
[[nodiscard]] inline std::optional<std::string_view> truth_value(std::string_view line) {
    std::size_t p = first_non_space(line);
    if (p >= line.size() || line[p] != '#') { return std::nullopt; }
    ++p;
    while (p < line.size() && is_space(line[p])) { ++p; }
    constexpr std::string_view key = "truth";
    if (line.substr(p, key.size()) != key) { return std::nullopt; }
    p += key.size();
    while (p < line.size() && is_space(line[p])) { ++p; }
    if (p >= line.size() || line[p] != ':') { return std::nullopt; }
    return trim(line.substr(p + 1));
}

}  // namespace detail

/// Why a header cannot be written (the reader would refuse it); empty when it is fine.
[[nodiscard]] inline std::string log_header_problem(const LogHeader& h) {
    if (!detail::f_op_in_range(h.f_op_hz)) { return "f_op_hz must be within 20000..250000 Hz"; }
    OdrDivider odr{};
    if (!odr_divider_from(divisor(h.odr), odr)) { return "ODR divider must be 2, 4 or 8"; }
    if (h.samples == 0 || h.samples > max_recording_samples) {
        return "samples must be within 1.." + std::to_string(max_recording_samples);
    }
    if (!detail::period_ok(h.period_s)) { return "period_s must be positive and finite"; }
    if (h.kind != SampleKind::amplitude && h.kind != SampleKind::iq) { return "bad sample kind"; }
    if (h.extra.size() > max_log_extra_entries) {
        return "more than " + std::to_string(max_log_extra_entries) + " extra header keys";
    }
    std::size_t bytes = 0;
    for (const auto& [key, value] : h.extra) {
        if (key.empty()) { return "an extra header key is empty"; }
        for (const char c : key) {
            if (!detail::is_key_char(c)) {
                return "extra header key '" + detail::display(key) +
                       "' may only hold letters, digits, '_', '-' and '.'";
            }
        }
        for (const std::string_view req : detail::log_required_keys) {
            if (key == req) { return "extra header key '" + key + "' is a required key"; }
        }
        // the reader trims values and splits lines at "\n": anything else reads back as is
        if (value.find('\n') != std::string::npos || detail::trim(value).size() != value.size()) {
            return "the value of extra header key '" + key +
                   "' holds a newline or starts or ends with a blank";
        }
        bytes += key.size() + value.size();
    }
    if (bytes > max_log_extra_bytes) {
        return "extra header keys hold more than " + std::to_string(max_log_extra_bytes) + " bytes";
    }
    return {};
}

/// Streams a batdeck log: the header is read by the constructor and by open() (so that a
/// caller can set up its pipeline before the first frame), then next() yields one frame per
/// data row. error() says why reading stopped early: a header or a row error.
class BatdeckLogReader : public TextReader<BatdeckLogReader> {
public:
    /// Reads `in` (which must outlive the reader) and its header; problems are reported by
    /// error() (an empty stream is a bad_header error: the settings are unknown).
    BatdeckLogReader(std::istream& in, std::string name, ReaderOptions options = {})
        : BatdeckLogReader(detail::ReaderCore(in, std::move(name), options)) {}

    /// True when the header was read completely and is valid (then header() is the file's).
    [[nodiscard]] bool header_ok() const noexcept { return header_ok_; }
    /// The settings of the file; meaningful only when header_ok().
    [[nodiscard]] const LogHeader& header() const noexcept { return header_; }

    /// Reads the next row into `frame` (kind and sample count of the header, t_s set).
    /// False at the end of the file or on the first error (then error() is set).
    [[nodiscard]] bool next(Frame& frame) {
        if (core_.error || !header_ok_) { return false; }
        std::string_view line;
        bool terminated = true;
        truth_.reset();
        if (pending_) {
            line = core_.lines.current();
            terminated = pending_terminated_;
            pending_ = false;
            truth_ = std::move(pending_truth_);
            pending_truth_.reset();
        } else if (!next_row_with_truth(line, terminated)) {
            return false;
        }
        const std::size_t line_no = core_.lines.line_number();
        detail::FieldScanner fields(line);
        std::string_view tok;
        std::size_t col = 0;
        fields.next(tok, col);  // a row is not blank: it has a first field
        double t = 0.0;
        switch (detail::parse_real(tok, t)) {
            case detail::NumberParse::ok: break;
            case detail::NumberParse::not_a_number:
                return core_.fail(line_no, col, ParseErrorKind::not_a_number,
                                  "expected a timestamp in seconds, found " + detail::quoted(tok));
            case detail::NumberParse::out_of_range:
                return core_.fail(line_no, col, ParseErrorKind::bad_timestamp,
                                  "timestamp " + detail::display(tok) + " out of range");
        }
        if (!std::isfinite(t)) {
            return core_.fail(line_no, col, ParseErrorKind::bad_timestamp,
                              "timestamp must be finite, found " + detail::quoted(tok));
        }
        if (std::fabs(t) > max_timestamp_s) {  // the replay clock's microseconds would wrap
            return core_.fail(line_no, col, ParseErrorKind::bad_timestamp,
                              "timestamp " + detail::display(tok) +
                                  " out of range (at most 9e9 s: the replay clock counts "
                                  "microseconds)");
        }
        if (last_t_ && t < *last_t_) {
            return core_.fail(line_no, col, ParseErrorKind::bad_timestamp,
                              "timestamp " + detail::display(tok) +
                                  " is earlier than the previous row's " +
                                  detail::format_double(*last_t_));
        }
        if (!detail::parse_values(core_, fields, line_no, terminated, header_.kind, header_.samples,
                                  frame)) {
            return false;
        }
        last_t_ = t;
        frame.t_s = t;
        frame.index = core_.frames++;
        frame.line = line_no;
        return true;
    }

    /// The ground truth of the frame the last next() returned (version 2 logs), if its row
    /// had a `# truth:` line.
    [[nodiscard]] const std::optional<LogTruth>& truth() const noexcept { return truth_; }
    /// The version of the file (1 or 2); meaningful only when header_ok().
    [[nodiscard]] int version() const noexcept { return header_.truth ? 2 : 1; }

    /// Amplitudes or I/Q, from the header's `kind`.
    [[nodiscard]] SampleKind kind() const noexcept { return header_.kind; }
    /// Samples per measurement, from the header.
    [[nodiscard]] std::size_t samples() const noexcept { return header_.samples; }
    /// Measurements returned by next() so far.
    [[nodiscard]] std::size_t frames_read() const noexcept { return core_.frames; }

private:
    friend class TextReader<BatdeckLogReader>;  // open()

    explicit BatdeckLogReader(detail::ReaderCore core) : TextReader(std::move(core)) {
        if (!core_.error) { read_header(); }
    }

    // A truth line (version 2) into pending_truth_; false (and the error set) when malformed.
    bool take_truth(std::string_view value) {
        LogTruth t;
        if (std::string why = detail::parse_truth(value, t); !why.empty()) {
            return core_.fail(core_.lines.line_number(), 1, ParseErrorKind::not_a_number,
                              "truth line: " + why);
        }
        pending_truth_ = std::move(t);
        return true;
    }

    // The next data row; in version 2, the truth line before it is kept for truth().
    bool next_row_with_truth(std::string_view& line, bool& terminated) {
        for (;;) {
            if (!core_.next_line(line, terminated)) { return false; }
            if (detail::is_blank(line)) { continue; }
            if (detail::is_comment(line)) {
                if (header_.truth) {
                    if (const auto v = detail::truth_value(line); v && !take_truth(*v)) {
                        return false;
                    }
                }
                continue;
            }
            truth_ = std::move(pending_truth_);
            pending_truth_.reset();
            return true;
        }
    }

    bool header_fail(std::size_t line, std::size_t col, std::string reason) {
        return core_.fail(line, col, ParseErrorKind::bad_header, std::move(reason));
    }

    void read_header() {
        std::string_view line;
        bool terminated = true;
        if (!core_.next_line(line, terminated)) {
            if (!core_.error) {
                header_fail(1, 1, "empty file: expected '# batdeck-log 1' on the first line");
            }
            return;
        }
        if (!read_magic(line)) { return; }
        bool seen[5] = {false, false, false, false, false};
        std::size_t extra_bytes = 0;
        for (;;) {
            if (!core_.next_line(line, terminated)) {
                if (core_.error) { return; }
                break;  // a header without rows: zero frames
            }
            if (detail::is_blank(line)) { continue; }
            if (!detail::is_comment(line)) {
                // the first data row: left in the line buffer for the first next()
                pending_ = true;
                pending_terminated_ = terminated;
                break;
            }
            if (header_.truth) {  // version 2: the first row's truth, not a header key
                if (const auto v = detail::truth_value(line)) {
                    if (!take_truth(*v)) { return; }
                    continue;
                }
            }
            if (!read_entry(line, seen, extra_bytes)) { return; }
        }
        for (std::size_t k = 0; k < 5; ++k) {
            if (!seen[k]) {
                header_fail(1, 1,
                            "missing required header key '" +
                                std::string(detail::log_required_keys[k]) + "'");
                return;
            }
        }
        header_ok_ = true;
    }

    // `# batdeck-log 1`
    bool read_magic(std::string_view line) {
        constexpr std::string_view magic = "batdeck-log";
        const std::string_view expected = "not a batdeck log: the first line must be "
                                          "'# batdeck-log 1'";
        std::size_t p = detail::first_non_space(line);
        if (p >= line.size() || line[p] != '#') {
            return header_fail(1, p + 1, std::string(expected));
        }
        ++p;
        while (p < line.size() && detail::is_space(line[p])) { ++p; }
        if (line.substr(p, magic.size()) != magic) {
            return header_fail(1, p + 1, std::string(expected));
        }
        p += magic.size();
        const std::string_view rest = line.substr(p);
        const std::string_view version = detail::trim(rest);
        const std::size_t vcol = p + detail::first_non_space(rest) + 1;
        if (version.empty() || !detail::is_space(line[p])) {
            return header_fail(1, vcol, "expected a version number after 'batdeck-log'");
        }
        long long v = 0;
        const auto r = detail::parse_integer(version, -(1LL << 62), 1LL << 62, v);
        if (r == detail::NumberParse::not_a_number) {
            return header_fail(1, vcol,
                               "expected a version number after 'batdeck-log', found " +
                                   detail::quoted(version, "nothing"));
        }
        if (r != detail::NumberParse::ok || v < batdeck_log_min_version ||
            v > batdeck_log_version) {
            return header_fail(1, vcol,
                               "unsupported batdeck-log version " + detail::display(version) +
                                   " (this reader reads versions 1 and 2)");
        }
        header_.truth = v == 2;
        return true;
    }

    // `# key: value` (or a plain comment)
    bool read_entry(std::string_view line, bool (&seen)[5], std::size_t& extra_bytes) {
        const std::size_t line_no = core_.lines.line_number();
        std::size_t p = detail::first_non_space(line) + 1;  // after '#'
        while (p < line.size() && detail::is_space(line[p])) { ++p; }
        const std::size_t kb = p;
        while (p < line.size() && detail::is_key_char(line[p])) { ++p; }
        const std::string_view key = line.substr(kb, p - kb);
        while (p < line.size() && detail::is_space(line[p])) { ++p; }
        if (key.empty() || p >= line.size() || line[p] != ':') { return true; }  // a comment
        ++p;
        const std::string_view rest = line.substr(p);
        const std::string_view value = detail::trim(rest);
        const std::size_t vcol = p + detail::first_non_space(rest) + 1;
        const std::size_t kcol = kb + 1;

        std::size_t which = 5;
        for (std::size_t k = 0; k < 5; ++k) {
            if (key == detail::log_required_keys[k]) { which = k; }
        }
        if (which == 5) {
            extra_bytes += key.size() + value.size();
            if (header_.extra.size() >= max_log_extra_entries ||
                extra_bytes > max_log_extra_bytes) {
                return header_fail(line_no, kcol,
                                   "too many unknown header keys (at most " +
                                       std::to_string(max_log_extra_entries) + " keys and " +
                                       std::to_string(max_log_extra_bytes) + " bytes)");
            }
            header_.extra.emplace_back(std::string(key), std::string(value));
            return true;
        }
        if (seen[which]) {
            return header_fail(line_no, kcol, "duplicate header key '" + std::string(key) + "'");
        }
        seen[which] = true;
        // f_op_hz and period_s are real numbers, odr_div and samples integers (parsed wide, their
        // ranges checked below), kind a word; a number that does not parse is refused alike
        const bool real = which == 0 || which == 3;
        double x = 0.0;
        long long n = 0;
        auto parsed = detail::NumberParse::ok;
        if (real) {
            parsed = detail::parse_real(value, x);
        } else if (which != 4) {
            parsed = detail::parse_integer(value, -(1LL << 62), 1LL << 62, n);
        }
        if (parsed == detail::NumberParse::not_a_number) {
            return header_fail(
                line_no, vcol,
                std::string(real ? "expected a number for " : "expected an integer for ") +
                    std::string(key) + ", found " + detail::quoted(value, "an empty value"));
        }
        const bool ok = parsed == detail::NumberParse::ok;
        switch (which) {
            case 0:  // f_op_hz
                if (!ok || !detail::f_op_in_range(x)) {
                    return header_fail(line_no, vcol,
                                       "f_op_hz " + detail::display(value) +
                                           " out of range 20000..250000 Hz");
                }
                header_.f_op_hz = x;
                return true;
            case 1: {  // odr_div
                OdrDivider odr{};
                if (!ok || n < 0 || !odr_divider_from(static_cast<unsigned>(n <= 8 ? n : 0), odr)) {
                    return header_fail(line_no, vcol,
                                       "bad ODR divider " + detail::display(value) +
                                           " (must be 2, 4 or 8)");
                }
                header_.odr = odr;
                return true;
            }
            case 2:  // samples
                if (!ok || n < 1 || n > static_cast<long long>(max_recording_samples)) {
                    return header_fail(line_no, vcol,
                                       "samples " + detail::display(value) + " out of range 1.." +
                                           std::to_string(max_recording_samples));
                }
                header_.samples = static_cast<std::size_t>(n);
                return true;
            case 3:  // period_s
                if (!ok || !detail::period_ok(x)) {
                    return header_fail(line_no, vcol,
                                       "period_s must be positive and finite, found " +
                                           detail::quoted(value, "an empty value"));
                }
                header_.period_s = x;
                return true;
            default: {  // kind
                SampleKind kind{};
                if (!sample_kind_from(value, kind)) {
                    return header_fail(line_no, vcol,
                                       "bad kind '" + detail::display(value) +
                                           "' (must be amp or iq)");
                }
                header_.kind = kind;
                return true;
            }
        }
    }

    LogHeader header_{};
    bool header_ok_ = false;
    bool pending_ = false;
    bool pending_terminated_ = true;
    std::optional<double> last_t_;
    std::optional<LogTruth> truth_;
    std::optional<LogTruth> pending_truth_;
};

/// Why a write was refused.
enum class WriteStatus : std::uint8_t {
    ok,
    bad_header,     ///< the header is invalid (see log_header_problem); nothing was written
    wrong_kind,     ///< amplitudes given to an iq log or the reverse
    wrong_count,    ///< the frame does not hold header().samples samples
    bad_timestamp,  ///< not finite, beyond max_timestamp_s, decreasing, or missing (Frame)
    stream_error,   ///< the output stream failed (sticky)
    no_truth,       ///< ground truth given to a log whose header does not declare it
};

/// Text of a writer status, for messages.
[[nodiscard]] constexpr const char* to_string(WriteStatus s) noexcept {
    switch (s) {
        case WriteStatus::ok: return "ok";
        case WriteStatus::bad_header: return "invalid batdeck-log header";
        case WriteStatus::wrong_kind: return "sample kind differs from the header's";
        case WriteStatus::wrong_count: return "sample count differs from the header's";
        case WriteStatus::bad_timestamp:
            return "timestamp missing, not finite, beyond 9e9 s or decreasing";
        case WriteStatus::stream_error: return "output stream failed";
        case WriteStatus::no_truth: return "ground truth needs LogHeader::truth (version 2)";
    }
    return "unknown";
}

/// Writes a batdeck log that BatdeckLogReader reads back exactly: the header on
/// construction, then one row per write(). Timestamps and real header values are written
/// with std::to_chars' shortest round-trip form. A refused row writes nothing; bad_header and
/// stream_error are sticky.
class BatdeckLogWriter {
public:
    /// Writes to `out` (which must outlive the writer); the header goes out with the first row.
    BatdeckLogWriter(std::ostream& out, LogHeader header) : out_(&out), header_(std::move(header)) {
        if (!log_header_problem(header_).empty()) {
            status_ = WriteStatus::bad_header;
            return;
        }
        std::string h = "# batdeck-log " + std::to_string(header_.truth ? 2 : 1) + "\n# f_op_hz: ";
        detail::append_double(h, header_.f_op_hz);
        h += "\n# odr_div: " + std::to_string(divisor(header_.odr));
        h += "\n# samples: " + std::to_string(header_.samples);
        h += "\n# period_s: ";
        detail::append_double(h, header_.period_s);
        h += "\n# kind: ";
        h += to_string(header_.kind);
        h += '\n';
        for (const auto& [key, value] : header_.extra) { h += "# " + key + ": " + value + "\n"; }
        if (header_.truth) {
            h += "# truth records: present,distance_m,peak_index,first_index,last_index,"
                 "obstacle,material\n";
        }
        emit(h);
    }

    /// An amplitude row with its ground truth (the header must declare truth).
    WriteStatus write(double t_s, std::span<const std::uint16_t> amplitudes,
                      const LogTruth& truth) {
        if (const WriteStatus s = check_truth(t_s, SampleKind::amplitude, amplitudes.size());
            s != WriteStatus::ok) {
            return s;
        }
        if (!write_truth_line(truth)) { return status_; }
        return write(t_s, amplitudes);
    }

    /// An I/Q row with its ground truth (the header must declare truth).
    WriteStatus write(double t_s, std::span<const IqSample> iq, const LogTruth& truth) {
        if (const WriteStatus s = check_truth(t_s, SampleKind::iq, iq.size());
            s != WriteStatus::ok) {
            return s;
        }
        if (!write_truth_line(truth)) { return status_; }
        return write(t_s, iq);
    }

    /// One amplitude row (the header's kind must be amp).
    WriteStatus write(double t_s, std::span<const std::uint16_t> amplitudes) {
        if (const WriteStatus s = check(t_s, SampleKind::amplitude, amplitudes.size());
            s != WriteStatus::ok) {
            return s;
        }
        for (const std::uint16_t v : amplitudes) {
            row_ += ',';
            detail::append_integer(row_, v);
        }
        return finish(t_s);
    }

    /// One I/Q row, written q0,i0,q1,i1,... (the header's kind must be iq).
    WriteStatus write(double t_s, std::span<const IqSample> iq) {
        if (const WriteStatus s = check(t_s, SampleKind::iq, iq.size()); s != WriteStatus::ok) {
            return s;
        }
        for (const IqSample v : iq) {
            row_ += ',';
            detail::append_integer(row_, v.q);
            row_ += ',';
            detail::append_integer(row_, v.i);
        }
        return finish(t_s);
    }

    /// A frame as a reader returns it (its t_s is required).
    WriteStatus write(const Frame& frame) {
        if (status_ != WriteStatus::ok) { return status_; }
        if (!frame.t_s) { return WriteStatus::bad_timestamp; }
        if (frame.kind == SampleKind::iq) { return write(*frame.t_s, std::span{frame.iq}); }
        return write(*frame.t_s, std::span{frame.amplitudes});
    }

    /// Flushes the stream; false when it failed.
    bool flush() {
        if (status_ == WriteStatus::bad_header) { return false; }
        out_->flush();
        if (!*out_) { status_ = WriteStatus::stream_error; }
        return status_ == WriteStatus::ok;
    }

    /// ok, or the sticky failure (bad_header, stream_error).
    [[nodiscard]] WriteStatus status() const noexcept { return status_; }
    /// The header this writer writes.
    [[nodiscard]] const LogHeader& header() const noexcept { return header_; }
    /// Rows written so far.
    [[nodiscard]] std::size_t rows_written() const noexcept { return rows_; }

private:
    WriteStatus check_truth(double t_s, SampleKind kind, std::size_t count) {
        if (status_ != WriteStatus::ok) { return status_; }
        if (!header_.truth) { return WriteStatus::no_truth; }
        const WriteStatus s = check(t_s, kind, count);
        row_.clear();
        return s;
    }

    bool write_truth_line(const LogTruth& truth) {
        return emit("# truth: " + detail::format_truth(truth) + "\n");
    }

    WriteStatus check(double t_s, SampleKind kind, std::size_t count) {
        if (status_ != WriteStatus::ok) { return status_; }
        if (kind != header_.kind) { return WriteStatus::wrong_kind; }
        if (count != header_.samples) { return WriteStatus::wrong_count; }
        if (!std::isfinite(t_s) || std::fabs(t_s) > max_timestamp_s ||
            (last_t_ && t_s < *last_t_)) {
            return WriteStatus::bad_timestamp;
        }
        row_.clear();
        detail::append_double(row_, t_s);
        return WriteStatus::ok;
    }

    WriteStatus finish(double t_s) {
        row_ += '\n';
        if (!emit(row_)) { return status_; }
        last_t_ = t_s;
        ++rows_;
        return WriteStatus::ok;
    }

    bool emit(const std::string& text) {
        out_->write(text.data(), static_cast<std::streamsize>(text.size()));
        if (!*out_) {
            status_ = WriteStatus::stream_error;
            return false;
        }
        return true;
    }

    std::ostream* out_;
    LogHeader header_;
    WriteStatus status_ = WriteStatus::ok;
    std::string row_;
    std::optional<double> last_t_;
    std::size_t rows_ = 0;
};

}  // namespace batdeck::host
