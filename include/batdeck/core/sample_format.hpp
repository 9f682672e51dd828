// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What a frame holds: one type for the sensor configuration (`hal::MeasurementConfig`) and
/// for recordings (`host::SampleKind` is this type), so the two cannot disagree.

#include <cstdint>

namespace batdeck {

/// Baseband I/Q pairs (`ch_iq_sample_t`, Q first) or the sensor's own uint16 amplitudes
/// (SonicLib's CH_OUTPUT_AMP).
enum class SampleFormat : std::uint8_t { iq, amplitude };

/// The spelling of batdeck-log headers and command lines: "iq" or "amp".
[[nodiscard]] constexpr const char* to_string(SampleFormat f) noexcept {
    return f == SampleFormat::iq ? "iq" : "amp";
}

}  // namespace batdeck
