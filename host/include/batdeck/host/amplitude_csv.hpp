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
#include <ostream>
#include <span>
#include <string>

#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/sample_csv.hpp"

namespace batdeck::host {

/// Streams the frames of an amplitude CSV (frames of kind amplitude, N values, no timestamp);
/// see SampleCsvReader.
using AmplitudeCsvReader = SampleCsvReader<SampleKind::amplitude>;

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
