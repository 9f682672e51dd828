// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Amplitude CSV: what common Crazyflie ICU-30201 loggers write from the sensor's on-chip
/// amplitudes (SonicLib `CH_OUTPUT_AMP`) (host only).
///
/// One measurement per line, N unsigned integers 0..65535 separated by commas, no header
/// (340 values per line for a full ICU-30201 frame), e.g.
///
///     1712,1650,1803,...,1590
///
/// Accepted as well: one trailing comma, spaces or tabs around values, CRLF line ends, blank
/// lines and `#` comment lines (skipped), a UTF-8 byte-order mark, a last line without "\n"
/// when it is complete. The file carries no timestamps (Frame::t_s stays empty) and no
/// sensor settings: N comes from the caller.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <utility>

#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"

namespace batdeck::host {

/// Streams the frames of an amplitude CSV; memory stays constant whatever the file's size.
///
///     auto reader = AmplitudeCsvReader::open("flight.csv", 340);
///     Frame frame;
///     while (reader.next(frame)) { use(frame.amplitudes); }
///     if (reader.error()) { std::cerr << reader.error()->message() << '\n'; }
class AmplitudeCsvReader {
public:
    /// Reads `in` (which must outlive the reader); `name` is used in messages. A sample count
    /// outside 1..max_recording_samples is reported by error() and yields no frame.
    AmplitudeCsvReader(std::istream& in, std::string name, std::size_t samples,
                       ReaderOptions options = {})
        : impl_(in, std::move(name), SampleKind::amplitude, samples, options) {}

    /// Opens a file; a file that cannot be opened is reported by error() (kind cannot_open,
    /// line 0), never thrown.
    [[nodiscard]] static AmplitudeCsvReader open(const std::filesystem::path& path,
                                                 std::size_t samples, ReaderOptions options = {}) {
        return AmplitudeCsvReader(detail::ReaderCore::open(path, options), samples);
    }

    /// Reads the next measurement into `frame` (kind amplitude, `samples()` values, no
    /// timestamp). False at the end of the file or on the first error (then error() is set);
    /// every later call returns false too.
    [[nodiscard]] bool next(Frame& frame) { return impl_.next(frame); }

    /// The error that stopped the reader, if any (an empty file is not an error).
    [[nodiscard]] const std::optional<ParseError>& error() const noexcept { return impl_.error(); }
    /// Always amplitudes.
    [[nodiscard]] static constexpr SampleKind kind() noexcept { return SampleKind::amplitude; }
    /// Samples per measurement N, as given to the constructor.
    [[nodiscard]] std::size_t samples() const noexcept { return impl_.samples(); }
    /// Measurements returned by next() so far.
    [[nodiscard]] std::size_t frames_read() const noexcept { return impl_.frames_read(); }
    /// The display name used in messages (usually the path).
    [[nodiscard]] const std::string& name() const noexcept { return impl_.name(); }

private:
    AmplitudeCsvReader(detail::ReaderCore core, std::size_t samples)
        : impl_(std::move(core), SampleKind::amplitude, samples) {}

    detail::CsvReader impl_;
};

/// Writes one amplitude CSV row ("v0,v1,...,vN-1\n"), as the loggers do. False when the
/// stream failed.
inline bool write_amplitude_csv_row(std::ostream& out, std::span<const std::uint16_t> values) {
    std::string row;
    row.reserve(values.size() * 6 + 1);
    for (std::size_t k = 0; k < values.size(); ++k) {
        if (k != 0) { row += ','; }
        detail::append_integer(row, values[k]);
    }
    row += '\n';
    out.write(row.data(), static_cast<std::streamsize>(row.size()));
    return static_cast<bool>(out);
}

}  // namespace batdeck::host
