// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What the generated-frame stress runs share (adaptive_stress.hpp, amplitude_stress.hpp): the
/// counts every run reports and the loop that steps a run frame by frame, with a PCG32 stream of
/// its own. Firmware-safe, like the runs: the host tests and the bare-metal golden image run them.

#include <cstdint>

#include "batdeck/batdeck.hpp"

namespace batdeck::golden {

/// Frames compared, those whose detection or state differed, the first of them, detections.
struct StressCounts {
    std::uint32_t frames = 0;
    std::uint32_t mismatches = 0;
    std::uint32_t first_mismatch = 0xFFFFFFFFU;
    std::uint32_t targets = 0;  ///< detections (to see that the rule was exercised)

    /// Counts the current frame (index `frames`) as a mismatch unless both sides agreed.
    constexpr void compare(bool same) noexcept {
        if (same) { return; }
        if (mismatches == 0) { first_mismatch = frames; }
        ++mismatches;
    }
};

/// The frame loop of a stress run: `Derived::step(Result&)` makes and compares one frame.
template <class Derived, class Result>
class StressRun {
public:
    StressRun(const StressRun&) = delete;
    StressRun& operator=(const StressRun&) = delete;

    Result run(std::uint32_t frames) noexcept {
        Result r;
        for (std::uint32_t n = 0; n < frames; ++n) {
            static_cast<Derived*>(this)->step(r);
            ++r.frames;
        }
        return r;
    }

protected:
    StressRun(std::uint64_t seed, std::uint64_t stream) noexcept : rng_(seed, stream) {}
    ~StressRun() = default;

    /// A draw in 0 .. n-1.
    std::uint32_t below(std::uint32_t n) noexcept { return rng_() % n; }
    std::uint32_t draw() noexcept { return rng_(); }

private:
    control::Pcg32 rng_;
};

}  // namespace batdeck::golden
