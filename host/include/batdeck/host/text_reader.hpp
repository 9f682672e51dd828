// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What the recording readers share (host only): reading a stream in place or a file opened by
/// path, the display name of their messages and the first error, which stops them (the state is
/// detail::ReaderCore). BatdeckLogReader, TruthCsvReader and SampleCsvReader derive from it.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>

#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/parse_error.hpp"

namespace batdeck::host {

/// The base of the text readers: open(), error() and name() written once. `Reader` is the
/// derived reader (open() returns one); it befriends this class, whose open() calls its private
/// constructor from a detail::ReaderCore. A reader reports its input's first problem by error()
/// and never throws.
template <class Reader>
class TextReader {
public:
    /// Opens a file and reads what the reader reads first (a log's header, a truth CSV's column
    /// names); a file that cannot be opened is reported by error() (kind cannot_open, line 0),
    /// never thrown.
    [[nodiscard]] static Reader open(const std::filesystem::path& path,
                                     ReaderOptions options = {}) {
        return Reader(detail::ReaderCore::open(path, options));
    }

    /// The error that stopped the reader, if any.
    [[nodiscard]] const std::optional<ParseError>& error() const noexcept { return core_.error; }
    /// The display name used in messages (usually the path).
    [[nodiscard]] const std::string& name() const noexcept { return core_.name; }

protected:
    /// Takes over the stream or file (or the error) of `core`.
    explicit TextReader(detail::ReaderCore core) : core_(std::move(core)) {}

    /// The stream, its lines, the frames read and the sticky error.
    detail::ReaderCore core_;
};

}  // namespace batdeck::host
