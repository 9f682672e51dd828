// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// IQ CSV: raw baseband I/Q frames of the ICU-30201 as text (host only).
///
/// One measurement per line, 2N signed integers -32768..32767 in SonicLib's memory order
/// (`ch_iq_sample_t` is {q, i}): q0,i0,q1,i1,...,qN-1,iN-1. The lexical rules are those of
/// the amplitude CSV (trailing comma, blanks, CRLF, `#` comments and blank lines accepted).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <utility>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"

namespace batdeck::host {

/// Streams the frames of an IQ CSV; memory stays constant whatever the file's size. Same
/// interface as AmplitudeCsvReader; frames are of kind iq with `samples()` Q/I pairs.
class IqCsvReader {
public:
    /// Reads `in` (which must outlive the reader); `samples` is N, the number of I/Q pairs
    /// (each row holds 2N integers).
    IqCsvReader(std::istream& in, std::string name, std::size_t samples, ReaderOptions options = {})
        : impl_(in, std::move(name), SampleKind::iq, samples, options) {}

    /// Opens a file; failure is reported by error() (kind cannot_open, line 0).
    [[nodiscard]] static IqCsvReader open(const std::filesystem::path& path, std::size_t samples,
                                          ReaderOptions options = {}) {
        return IqCsvReader(detail::ReaderCore::open(path, options), samples);
    }

    /// Reads the next measurement into `frame`; false at the end or on the first error.
    [[nodiscard]] bool next(Frame& frame) { return impl_.next(frame); }

    /// Why reading stopped early, or empty.
    [[nodiscard]] const std::optional<ParseError>& error() const noexcept { return impl_.error(); }
    /// Always I/Q.
    [[nodiscard]] static constexpr SampleKind kind() noexcept { return SampleKind::iq; }
    /// Samples per measurement N (2N integers per line).
    [[nodiscard]] std::size_t samples() const noexcept { return impl_.samples(); }
    /// Measurements returned by next() so far.
    [[nodiscard]] std::size_t frames_read() const noexcept { return impl_.frames_read(); }
    /// The display name used in messages (usually the path).
    [[nodiscard]] const std::string& name() const noexcept { return impl_.name(); }

private:
    IqCsvReader(detail::ReaderCore core, std::size_t samples)
        : impl_(std::move(core), SampleKind::iq, samples) {}

    detail::CsvReader impl_;
};

/// Writes one IQ CSV row ("q0,i0,q1,i1,...\n"). False when the stream failed.
inline bool write_iq_csv_row(std::ostream& out, std::span<const IqSample> samples) {
    std::string row;
    row.reserve(samples.size() * 14 + 1);
    for (std::size_t k = 0; k < samples.size(); ++k) {
        if (k != 0) { row += ','; }
        detail::append_integer(row, samples[k].q);
        row += ',';
        detail::append_integer(row, samples[k].i);
    }
    row += '\n';
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
    return static_cast<bool>(out);
}

}  // namespace batdeck::host
