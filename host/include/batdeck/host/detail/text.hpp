// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Internals of the recording readers (host only): a bounded line source over a streambuf, a
/// CSV field scanner, strict number parsing and the shared row parser. Not a public API.
///
/// Lexical rules shared by every format:
///   - a line ends at "\n"; spaces, tabs and carriage returns around values are ignored (so
///     CRLF files read like LF files);
///   - a line holding only whitespace is blank and skipped; a line whose first non-blank
///     character is '#' is a comment (or, in a batdeck-log header, a `# key: value` entry);
///   - values are separated by ','; one trailing ',' at the end of a row is accepted; an empty
///     field anywhere else is an error;
///   - integers are decimal (std::from_chars: an optional '-', digits; no '+', no '.', no
///     exponent, no hex); real numbers use std::from_chars(chars_format::general).

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <optional>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"

namespace batdeck::host::detail {

[[nodiscard]] constexpr bool is_space(char c) noexcept {
    return c == ' ' || c == '\t' || c == '\r';
}

[[nodiscard]] constexpr std::string_view trim(std::string_view s) noexcept {
    std::size_t b = 0;
    std::size_t e = s.size();
    while (b < e && is_space(s[b])) { ++b; }
    while (e > b && is_space(s[e - 1])) { --e; }
    return s.substr(b, e - b);
}

/// Index of the first non-blank character, or s.size() for a blank line.
[[nodiscard]] constexpr std::size_t first_non_space(std::string_view s) noexcept {
    std::size_t b = 0;
    while (b < s.size() && is_space(s[b])) { ++b; }
    return b;
}

[[nodiscard]] constexpr bool is_blank(std::string_view s) noexcept {
    return first_non_space(s) == s.size();
}

[[nodiscard]] constexpr bool is_comment(std::string_view s) noexcept {
    const std::size_t b = first_non_space(s);
    return b < s.size() && s[b] == '#';
}

/// A token as it may appear in a message: printable ASCII kept, other bytes as \xNN, cut to
/// 40 bytes with "..." so that a megabyte of garbage does not become a megabyte of message.
[[nodiscard]] inline std::string display(std::string_view tok) {
    constexpr std::size_t max_shown = 40;
    constexpr char hex[] = "0123456789abcdef";
    std::string out;
    const std::size_t n = tok.size() < max_shown ? tok.size() : max_shown;
    for (std::size_t k = 0; k < n; ++k) {
        const auto u = static_cast<unsigned char>(tok[k]);
        if (u >= 0x20U && u < 0x7FU && u != '\\') {
            out += static_cast<char>(u);
        } else if (u == '\\') {
            out += "\\\\";
        } else {
            out += "\\x";
            out += hex[u >> 4U];
            out += hex[u & 0xFU];
        }
    }
    if (tok.size() > max_shown) { out += "..."; }
    return out;
}

/// `'tok'`, or `empty` for an empty token.
[[nodiscard]] inline std::string quoted(std::string_view tok,
                                        const char* empty = "an empty field") {
    if (tok.empty()) { return empty; }
    // appended, not `"'" + display(tok) + "'"`: GCC 12 at -O3 reports a false -Wrestrict on
    // the prepend (GCC bug 105329) in user code that inlines it
    std::string out(1, '\'');
    out += display(tok);
    out += '\'';
    return out;
}

/// Shortest text that std::from_chars reads back as exactly `v` (std::to_chars).
inline void append_double(std::string& out, double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

[[nodiscard]] inline std::string format_double(double v) {
    std::string s;
    append_double(s, v);
    return s;
}

template <class Int>
inline void append_integer(std::string& out, Int v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, r.ptr);
}

enum class NumberParse : std::uint8_t { ok, not_a_number, out_of_range };

/// Whole token as a decimal integer within lo..hi.
[[nodiscard]] inline NumberParse parse_integer(std::string_view tok, long long lo, long long hi,
                                               long long& out) noexcept {
    long long v = 0;
    const char* const end = tok.data() + tok.size();
    const auto r = std::from_chars(tok.data(), end, v);
    if (r.ec == std::errc::result_out_of_range) {
        // digits all the way, just too many of them
        return r.ptr == end ? NumberParse::out_of_range : NumberParse::not_a_number;
    }
    if (r.ec != std::errc{} || r.ptr != end) { return NumberParse::not_a_number; }
    if (v < lo || v > hi) { return NumberParse::out_of_range; }
    out = v;
    return NumberParse::ok;
}

/// Whole token as a real number (finite or not; out_of_range when it overflows a double).
[[nodiscard]] inline NumberParse parse_real(std::string_view tok, double& out) noexcept {
    double v = 0.0;
    const char* const end = tok.data() + tok.size();
    const auto r = std::from_chars(tok.data(), end, v, std::chars_format::general);
    if (r.ec == std::errc::result_out_of_range) {
        return r.ptr == end ? NumberParse::out_of_range : NumberParse::not_a_number;
    }
    if (r.ec != std::errc{} || r.ptr != end) { return NumberParse::not_a_number; }
    out = v;
    return NumberParse::ok;
}

/// Lines of a streambuf, each at most `max_line_bytes` long (not counting the "\n"), read
/// one byte at a time through the streambuf's own buffer: memory stays bounded by the longest
/// accepted line, and a live stream (a pipe) yields each line as soon as it is complete.
class LineSource {
public:
    enum class Status : std::uint8_t { line, end, too_long, read_error };

    LineSource() = default;
    LineSource(std::streambuf* sb, std::size_t max_line_bytes) noexcept
        : sb_(sb), max_(max_line_bytes) {}

    /// The next line (valid until the next call) without its "\n"; `terminated` is false for
    /// a last line that ends at the end of the file. After end, too_long or read_error, every
    /// further call returns end.
    Status next(std::string_view& line, bool& terminated) noexcept {
        if (done_ || sb_ == nullptr) { return Status::end; }
        buf_.clear();
        ++line_no_;
        try {
            for (;;) {
                const int c = sb_->sbumpc();
                if (std::char_traits<char>::eq_int_type(c, std::char_traits<char>::eof())) {
                    done_ = true;
                    if (buf_.empty()) {
                        --line_no_;
                        return Status::end;
                    }
                    terminated = false;
                    break;
                }
                const char ch = std::char_traits<char>::to_char_type(c);
                if (ch == '\n') {
                    terminated = true;
                    break;
                }
                if (buf_.size() >= max_) {
                    done_ = true;
                    return Status::too_long;
                }
                buf_.push_back(ch);
            }
        } catch (...) {
            // a throwing streambuf or an exhausted heap: report, never propagate
            done_ = true;
            return Status::read_error;
        }
        // a UTF-8 byte-order mark (spreadsheet exports) is not part of the first line
        skip_ = line_no_ == 1 && std::string_view(buf_).substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
        line = current();
        return Status::line;
    }

    /// The line last returned by next() (still valid after the LineSource was moved).
    [[nodiscard]] std::string_view current() const noexcept {
        return std::string_view(buf_).substr(skip_);
    }

    /// 1-based number of the line last returned (or being read when too_long was returned).
    [[nodiscard]] std::size_t line_number() const noexcept { return line_no_; }
    [[nodiscard]] std::size_t max_line_bytes() const noexcept { return max_; }

private:
    std::streambuf* sb_ = nullptr;
    std::size_t max_ = 0;
    std::string buf_;
    std::size_t line_no_ = 0;
    std::size_t skip_ = 0;
    bool done_ = false;
};

/// Comma-separated fields of one line, trimmed, with their 1-based columns. A trailing comma
/// (followed only by blanks) ends the row without an extra empty field.
class FieldScanner {
public:
    explicit FieldScanner(std::string_view line) noexcept : line_(line) {}

    /// The next field (possibly empty: the caller rejects it); false after the last one.
    bool next(std::string_view& field, std::size_t& column) noexcept {
        if (done_) { return false; }
        std::size_t b = pos_;
        while (b < line_.size() && is_space(line_[b])) { ++b; }
        std::size_t comma = line_.find(',', b);
        const std::size_t stop = comma == std::string_view::npos ? line_.size() : comma;
        std::size_t e = stop;
        while (e > b && is_space(line_[e - 1])) { --e; }
        if (comma == std::string_view::npos) {
            done_ = true;
            if (b == e && after_comma_) { return false; }  // trailing comma
        } else {
            pos_ = comma + 1;
            after_comma_ = true;
        }
        field = line_.substr(b, e - b);
        column = b + 1;
        return true;
    }

    /// True once the field last returned was the line's last.
    [[nodiscard]] bool done() const noexcept { return done_; }

    /// Column just after the line's last non-blank character.
    [[nodiscard]] std::size_t end_column() const noexcept {
        std::size_t e = line_.size();
        while (e > 0 && is_space(line_[e - 1])) { --e; }
        return e + 1;
    }

private:
    std::string_view line_;
    std::size_t pos_ = 0;
    bool after_comma_ = false;
    bool done_ = false;
};

/// State shared by the readers: the (possibly owned) stream, its lines and the sticky error.
struct ReaderCore {
    std::unique_ptr<std::istream> owned;  // set by open(): the file the reader reads
    std::string name;
    LineSource lines;
    std::optional<ParseError> error;
    std::size_t frames = 0;

    ReaderCore() = default;
    ReaderCore(std::istream& in, std::string display_name, ReaderOptions options)
        : name(std::move(display_name)) {
        attach(in, options);
    }

    void attach(std::istream& in, ReaderOptions options) {
        if (in.fail() || in.rdbuf() == nullptr) {
            fail(0, 0, ParseErrorKind::read_error, "cannot read: the stream is in a failed state");
            return;
        }
        lines = LineSource(in.rdbuf(), options.max_line_bytes);
    }

    /// Opens `path` for reading; on failure the core holds a cannot_open error.
    static ReaderCore open(const std::filesystem::path& path, ReaderOptions options) {
        ReaderCore core;
        core.name = path.string();
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) {
            core.fail(0, 0, ParseErrorKind::cannot_open, "cannot open: is a directory");
            return core;
        }
        errno = 0;
        auto file = std::make_unique<std::ifstream>(path, std::ios::in | std::ios::binary);
        if (!file->is_open()) {
            const int e = errno;
            std::string why = "cannot open";
            if (e != 0) { why += ": " + std::generic_category().message(e); }
            core.fail(0, 0, ParseErrorKind::cannot_open, std::move(why));
            return core;
        }
        core.owned = std::move(file);
        core.attach(*core.owned, options);
        return core;
    }

    bool fail(std::size_t line, std::size_t column, ParseErrorKind kind, std::string reason) {
        if (!error) { error = ParseError{name, line, column, kind, std::move(reason)}; }
        return false;
    }

    /// The next line that is neither blank nor a comment; false at the end or on an error.
    bool next_row(std::string_view& line, bool& terminated) {
        for (;;) {
            if (!next_line(line, terminated)) { return false; }
            if (!is_blank(line) && !is_comment(line)) { return true; }
        }
    }

    /// The next line whatever it holds; false at the end or on an error.
    bool next_line(std::string_view& line, bool& terminated) {
        if (error) { return false; }
        switch (lines.next(line, terminated)) {
            case LineSource::Status::line: return true;
            case LineSource::Status::end: return false;
            case LineSource::Status::too_long:
                return fail(lines.line_number(), lines.max_line_bytes() + 1,
                            ParseErrorKind::line_too_long,
                            "line too long (more than " + std::to_string(lines.max_line_bytes()) +
                                " bytes)");
            case LineSource::Status::read_error:
                return fail(lines.line_number(), 1, ParseErrorKind::read_error,
                            "read error (the stream failed)");
        }
        return false;
    }
};

/// "expected 340 values" / "expected 680 values (340 I/Q pairs)".
[[nodiscard]] inline std::string expected_values(SampleKind kind, std::size_t samples) {
    if (kind == SampleKind::iq) {
        return "expected " + counted(2 * samples, "value") + " (" + counted(samples, "I/Q pair") +
               ")";
    }
    return "expected " + counted(samples, "value");
}

/// Parses the value fields left in `fields` into `frame` (resized to `samples`): N unsigned
/// 16-bit amplitudes or N Q/I pairs of int16. False with core.error set on any problem.
inline bool parse_values(ReaderCore& core, FieldScanner& fields, std::size_t line_no,
                         bool terminated, SampleKind kind, std::size_t samples, Frame& frame) {
    const bool iq = kind == SampleKind::iq;
    const std::size_t expected = iq ? 2 * samples : samples;
    const long long lo = iq ? -32768 : 0;
    const long long hi = iq ? 32767 : 65535;
    frame.kind = kind;
    if (iq) {
        frame.iq.resize(samples);
        frame.amplitudes.clear();
    } else {
        frame.amplitudes.resize(samples);
        frame.iq.clear();
    }
    std::size_t count = 0;
    std::string_view tok;
    std::size_t col = 0;
    while (fields.next(tok, col)) {
        if (count == expected) {
            const std::size_t extra_col = col;
            std::size_t found = count + 1;
            while (fields.next(tok, col)) { ++found; }
            return core.fail(line_no, extra_col, ParseErrorKind::wrong_count,
                             expected_values(kind, samples) + ", found " + std::to_string(found));
        }
        long long v = 0;
        switch (parse_integer(tok, lo, hi, v)) {
            case NumberParse::ok: break;
            case NumberParse::not_a_number:
                if (!terminated && fields.done() && tok == "-") {
                    // the file was cut right after a minus sign
                    return core.fail(line_no, col, ParseErrorKind::truncated_line,
                                     "truncated line: " + expected_values(kind, samples) +
                                         ", found " + std::to_string(count) +
                                         " before the end of the file");
                }
                return core.fail(line_no, col, ParseErrorKind::not_a_number,
                                 "expected an integer, found " + quoted(tok));
            case NumberParse::out_of_range:
                return core.fail(line_no, col, ParseErrorKind::out_of_range,
                                 "value " + display(tok) + " out of range " + std::to_string(lo) +
                                     ".." + std::to_string(hi));
        }
        if (iq) {
            IqSample& s = frame.iq[count / 2];
            if (count % 2 == 0) {
                s.q = static_cast<std::int16_t>(v);
            } else {
                s.i = static_cast<std::int16_t>(v);
            }
        } else {
            frame.amplitudes[count] = static_cast<std::uint16_t>(v);
        }
        ++count;
    }
    if (count < expected) {
        if (!terminated) {
            return core.fail(line_no, fields.end_column(), ParseErrorKind::truncated_line,
                             "truncated line: " + expected_values(kind, samples) + ", found " +
                                 std::to_string(count) + " before the end of the file");
        }
        return core.fail(line_no, fields.end_column(), ParseErrorKind::wrong_count,
                         expected_values(kind, samples) + ", found " + std::to_string(count));
    }
    return true;
}

/// Refuses a caller's sample count outside 1..max_recording_samples.
inline bool check_sample_count(ReaderCore& core, std::size_t samples) {
    if (samples == 0 || samples > max_recording_samples) {
        return core.fail(0, 0, ParseErrorKind::bad_argument,
                         "sample count " + std::to_string(samples) + " out of range 1.." +
                             std::to_string(max_recording_samples));
    }
    return true;
}

}  // namespace batdeck::host::detail
