// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// IQ CSV: raw baseband I/Q frames of the ICU-30201 as text (host only).
///
/// One measurement per line, 2N signed integers -32768..32767 in SonicLib's memory order
/// (`ch_iq_sample_t` is {q, i}): q0,i0,q1,i1,...,qN-1,iN-1. The lexical rules are those of
/// the amplitude CSV (trailing comma, blanks, CRLF, `#` comments and blank lines accepted).

#include <cstddef>
#include <ostream>
#include <span>
#include <string>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/sample_csv.hpp"

namespace batdeck::host {

/// Streams the frames of an IQ CSV (frames of kind iq, N Q/I pairs from 2N integers a row);
/// see SampleCsvReader.
using IqCsvReader = SampleCsvReader<SampleKind::iq>;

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
