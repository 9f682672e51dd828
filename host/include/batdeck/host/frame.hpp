// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One measurement as read from a recording (host only).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/sample_format.hpp"

namespace batdeck::host {

/// What a recording holds per sample: the same type as `hal::MeasurementConfig::format`
/// (on-sensor amplitudes, SonicLib `CH_OUTPUT_AMP`, or raw I/Q pairs, Q first). Its spelling
/// is `batdeck::to_string(SampleKind)`: "amp" or "iq".
using SampleKind = SampleFormat;

/// Parses "amp" or "iq"; false (and `out` untouched) for anything else.
[[nodiscard]] constexpr bool sample_kind_from(std::string_view s, SampleKind& out) noexcept {
    if (s == "amp") {
        out = SampleKind::amplitude;
        return true;
    }
    if (s == "iq") {
        out = SampleKind::iq;
        return true;
    }
    return false;
}

/// Largest sample count any reader accepts. The ICU-30201 delivers at most 340 samples; other
/// sensors of the family and long listening windows may deliver more.
inline constexpr std::size_t max_recording_samples = 4096;

/// Largest |timestamp| in seconds a recording may carry: the replay clock counts whole
/// microseconds (uint64), and a double holds every microsecond only up to 2^53 us (9.007e9 s;
/// Unix time in seconds fits). Beyond it the conversion would wrap or round frames together.
inline constexpr double max_timestamp_s = 9.0e9;

/// One measurement. Readers overwrite a caller-owned Frame on every call to next(), so its
/// vectors keep their capacity: after the first frame, reading allocates nothing.
///
/// Exactly one of `amplitudes` and `iq` is filled (the one of `kind`, with the reader's sample
/// count); the other is emptied (capacity kept). After next() returned false the contents
/// are unspecified.
struct Frame {
    SampleKind kind = SampleKind::amplitude;  ///< which of `amplitudes` and `iq` is filled
    std::size_t index = 0;  ///< 0-based position among the frames of the recording
    std::size_t line = 0;   ///< 1-based line of the row in the file
    /// timestamp in seconds (batdeck log; a CSV's from its truth file's t_s, else empty)
    std::optional<double> t_s;
    std::vector<std::uint16_t> amplitudes;  ///< kind == amplitude: one value per sample
    std::vector<IqSample> iq;               ///< kind == iq: one Q/I pair per sample

    /// Sample count of the frame (amplitudes or I/Q pairs).
    [[nodiscard]] std::size_t samples() const noexcept {
        return kind == SampleKind::iq ? iq.size() : amplitudes.size();
    }

    friend bool operator==(const Frame&, const Frame&) = default;
};

}  // namespace batdeck::host
