// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// A detector's first detections held against a recording's ground truth (host only): what
/// batdeck-replay prints for a recording with truth (a version-2 log, or a CSV with its
/// FILE.truth.csv), in the terms of docs/results.md's detector tables.

#include <cstddef>
#include <optional>

#include "batdeck/core/detection.hpp"
#include "batdeck/host/batdeck_log.hpp"

namespace batdeck::host {

/// Counts over the frames a detector processed that carry ground truth.
struct TruthScore {
    /// A first detection is "on the echo" within this many samples of the echo's half-height
    /// span (11 cm at N = 4: the rising edge crosses a threshold below half height early).
    static constexpr std::size_t tolerance_samples = 8;

    std::size_t frames = 0;     ///< processed frames with truth
    std::size_t with_echo = 0;  ///< of them, the sensor returned an echo (echo_present)
    std::size_t on_echo = 0;    ///< first detection on the echo, of with_echo
    std::size_t behind = 0;     ///< first detection behind the echo, of with_echo
    std::size_t missed = 0;     ///< nothing detected although the echo was there
    /// First detection ahead of the first echo's span (a false alarm), of the frames whose
    /// truth places the echo (faded or not).
    std::size_t ahead = 0;
    std::size_t without_echo = 0;           ///< frames whose echo faded or lies out of range
    std::size_t detected_without_echo = 0;  ///< of them, with a detection

    /// Counts one processed frame: its detection `d` against its truth `t` (nothing without).
    void add(const std::optional<LogTruth>& t, const Detection& d) noexcept {
        if (!t) { return; }
        ++frames;
        const bool placed = t->first_index.has_value() && t->last_index.has_value();
        const std::size_t first =
            placed && *t->first_index > tolerance_samples ? *t->first_index - tolerance_samples : 0;
        const std::size_t last = placed ? *t->last_index + tolerance_samples : 0;
        const bool hit = d.has_target();
        if (placed && hit && d.index < first) { ++ahead; }
        if (!t->echo_present || !placed) {
            ++without_echo;
            if (hit) { ++detected_without_echo; }
            return;
        }
        ++with_echo;
        if (!hit) {
            ++missed;
        } else if (d.index >= first && d.index <= last) {
            ++on_echo;
        } else if (d.index > last) {
            ++behind;
        }
    }

    /// Every count with its name (the keys of batdeck-replay's JSON summary and of Python's
    /// score_truth), in the order above.
    struct Field {
        const char* name;                 ///< e.g. "on_echo"
        std::size_t TruthScore::*member;  ///< &TruthScore::on_echo
    };
    /// The counts, for writers that list them all.
    static constexpr Field fields[] = {
        {"frames", &TruthScore::frames},
        {"with_echo", &TruthScore::with_echo},
        {"on_echo", &TruthScore::on_echo},
        {"behind", &TruthScore::behind},
        {"missed", &TruthScore::missed},
        {"ahead", &TruthScore::ahead},
        {"without_echo", &TruthScore::without_echo},
        {"detected_without_echo", &TruthScore::detected_without_echo}};

    /// on_echo / with_echo (0 without such frames).
    [[nodiscard]] double detection_rate() const noexcept {
        return with_echo > 0 ? static_cast<double>(on_echo) / static_cast<double>(with_echo) : 0.0;
    }
    /// ahead / frames (0 without frames).
    [[nodiscard]] double false_alarm_rate() const noexcept {
        return frames > 0 ? static_cast<double>(ahead) / static_cast<double>(frames) : 0.0;
    }
};

}  // namespace batdeck::host
