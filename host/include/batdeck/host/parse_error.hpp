// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Where and why a recording was refused: `file:line:column: reason` (host only).
///
/// Every reader in batdeck/host/ reports the first problem of its input as one ParseError and
/// stops there (the error is sticky). Lines and columns count from 1; a column counts bytes
/// from the start of the line (a tab is one column, a UTF-8 byte-order mark at the start of a
/// file is not counted). Line 0 means "not about a line" (the file could not be opened, the
/// reader was given a bad sample count).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace batdeck::host {

/// What went wrong, for callers that branch on it (the message says it for humans).
enum class ParseErrorKind : std::uint8_t {
    cannot_open,     ///< the file could not be opened (or is a directory)
    read_error,      ///< the stream was unreadable or failed while reading
    bad_argument,    ///< the caller's settings were refused (e.g. a sample count of 0)
    line_too_long,   ///< a line exceeds ReaderOptions::max_line_bytes
    not_a_number,    ///< a field is not an integer (or not a number where one is expected)
    out_of_range,    ///< a value does not fit its type (0..65535, -32768..32767)
    wrong_count,     ///< a row holds more or fewer values than the sample count asks
    truncated_line,  ///< the file ends inside an incomplete row (no final newline)
    bad_timestamp,   ///< a timestamp is not finite or decreases
    bad_header,      ///< a batdeck-log header is missing, malformed or lacks a required key
    empty,           ///< the recording holds no measurement (RecordingReader: nothing to analyse)
};

/// Text of an error kind, for messages.
[[nodiscard]] constexpr const char* to_string(ParseErrorKind k) noexcept {
    switch (k) {
        case ParseErrorKind::cannot_open: return "cannot open";
        case ParseErrorKind::read_error: return "read error";
        case ParseErrorKind::bad_argument: return "bad argument";
        case ParseErrorKind::line_too_long: return "line too long";
        case ParseErrorKind::not_a_number: return "not a number";
        case ParseErrorKind::out_of_range: return "out of range";
        case ParseErrorKind::wrong_count: return "wrong count";
        case ParseErrorKind::truncated_line: return "truncated line";
        case ParseErrorKind::bad_timestamp: return "bad timestamp";
        case ParseErrorKind::bad_header: return "bad header";
        case ParseErrorKind::empty: return "empty";
    }
    return "unknown";
}

/// A count and its noun for messages, singular or plural: "1 value", "3 values".
[[nodiscard]] inline std::string counted(std::size_t n, std::string_view noun) {
    std::string s = std::to_string(n);
    s += ' ';
    s += noun;
    if (n != 1) { s += 's'; }
    return s;
}

/// The first problem found in a recording.
struct ParseError {
    std::string file;        ///< display name given to the reader (usually the path)
    std::size_t line = 0;    ///< 1-based line; 0 when the error is not about a line
    std::size_t column = 0;  ///< 1-based byte column; 0 when the error is not about a line
    /// What went wrong.
    ParseErrorKind kind = ParseErrorKind::read_error;
    std::string reason;  ///< e.g. "expected an integer, found 'x'"

    /// `file:line:column: reason`, or `file: reason` when line is 0.
    [[nodiscard]] std::string message() const {
        std::string m = file;
        if (line != 0) {
            m += ':';
            m += std::to_string(line);
            m += ':';
            m += std::to_string(column);
        }
        m += ": ";
        m += reason;
        return m;
    }

    friend bool operator==(const ParseError&, const ParseError&) = default;
};

/// Limits that keep a reader's memory constant whatever its input.
struct ReaderOptions {
    /// Longest accepted line in bytes, not counting its "\n" (a CR before it counts). The
    /// widest legal row, 4096 I/Q pairs of "-32768," plus a timestamp, is under 64 KiB, and so
    /// is every row BatdeckLogWriter writes; 1 MiB leaves room for padding.
    std::size_t max_line_bytes = std::size_t{1} << 20;
};

}  // namespace batdeck::host
