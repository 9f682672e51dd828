// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The portable packed-arithmetic layer (namespace `batdeck::packed`) that the algorithm headers
/// call: kernels on words of two Mag16 halfwords (dsp/kernels/packed_reference.hpp,
/// packed_adaptive.hpp, packed_bands.hpp) and what they share here: the division-free rounding of
/// the slow-time EMA on a packed state word, word loads and stores, and the alignment the word
/// loops need. Every kernel is C++ built from the helpers of profile/cortex_m4.hpp (Cortex-M4 DSP
/// instructions where the machine has them, their exact C++ models elsewhere), with hand-scheduled
/// assembly bodies only under BATDECK_M4_ASM; so each computes the same bits on every machine.

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "batdeck/core/fixed.hpp"
#include "batdeck/core/iq_sample.hpp"
#include "batdeck/profile/cortex_m4.hpp"

namespace batdeck::packed {

/// Per halfword max(a - b, 0) (the M4's UQSUB16, its exact C++ model elsewhere): the packed
/// comparison the algorithm headers use, named here so that none of them names the M4.
using m4::uqsub16;

template <std::size_t Ks>
inline constexpr bool supports_ks = Ks >= 1 && Ks <= 1024 &&
                                    ((Ks % 2) == 1 ||
                                     detail::is_power_of_two(static_cast<std::uint32_t>(Ks)));

/// True when the kernel may run on these buffers (both 4-byte aligned).
[[nodiscard]] inline bool aligned(const IqSample* frame, const Mag16* state) noexcept {
    return ((reinterpret_cast<std::uintptr_t>(frame) | reinterpret_cast<std::uintptr_t>(state)) &
            3U) == 0U;
}

/// True when both addresses are 4-byte aligned (any buffers).
[[nodiscard]] inline bool aligned4(const void* a, const void* b) noexcept {
    return ((reinterpret_cast<std::uintptr_t>(a) | reinterpret_cast<std::uintptr_t>(b)) & 3U) == 0U;
}

namespace kdetail {

template <class T>
[[nodiscard]] inline T* assume_aligned4(T* p) noexcept {
#if defined(__GNUC__) || defined(__clang__)
    return static_cast<T*>(__builtin_assume_aligned(p, 4));
#else
    return p;
#endif
}

inline constexpr std::size_t none = static_cast<std::size_t>(-1);

/// round(2^32 / K), as `RoundDivider` computes it; fits int32 for odd K >= 3.
template <std::size_t Ks>
inline constexpr std::int32_t multiplier = static_cast<std::int32_t>(
    ((std::int64_t{1} << 32) + static_cast<std::int64_t>(Ks / 2)) / static_cast<std::int64_t>(Ks));

/// round_div<Ks>(d) for |d| <= 65535 (the EMA's x - y).
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::int32_t round_div(std::int32_t d) noexcept {
    if constexpr (Ks == 1) {
        return d;
    } else if constexpr ((Ks % 2) == 1) {
        return m4::smmulr(d, multiplier<Ks>);
    } else {
        constexpr unsigned s = batdeck::detail::log2_exact(static_cast<std::uint32_t>(Ks));
        return (d + static_cast<std::int32_t>(Ks / 2)) >> s;
    }
}

/// y + round_div<Ks>(x - y) for both halves of the packed state word `yy` (sample j low, j + 1
/// high) with the inputs x0, x1 (0 .. 65535).
template <std::size_t Ks>
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
ema_pair(std::uint32_t yy, std::uint32_t x0, std::uint32_t x1) noexcept {
    if constexpr (Ks == 1) {
        return x0 | (x1 << 16U);
    } else {
        const auto y0 = static_cast<std::int32_t>(yy & 0xFFFFU);
        const auto y1 = static_cast<std::int32_t>(yy >> 16U);
        const std::int32_t d0 = static_cast<std::int32_t>(x0) - y0;
        const std::int32_t d1 = static_cast<std::int32_t>(x1) - y1;
        std::uint32_t low;  // yy with its low half updated
        if constexpr ((Ks % 2) == 1) {
            low = static_cast<std::uint32_t>(
                m4::smmlar(d0, multiplier<Ks>, static_cast<std::int32_t>(yy)));
        } else {
            low = yy + static_cast<std::uint32_t>(round_div<Ks>(d0));
        }
        return low + (static_cast<std::uint32_t>(round_div<Ks>(d1)) << 16U);
    }
}

[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t load_u32(const void* p) noexcept {
    std::uint32_t w;
    std::memcpy(&w, p, sizeof w);
    return w;
}

BATDECK_M4_ALWAYS_INLINE inline void store_u32(void* p, std::uint32_t w) noexcept {
    std::memcpy(p, &w, sizeof w);
}

}  // namespace kdetail

/// Two band thresholds from the pair of peak terms at `terms` (4-byte aligned, one per half):
/// per half, a term of 0 (not trusted yet) stays 0, any other is raised by `offset2`'s half
/// (saturated at 65535); then at least `floor2`'s half. UQADD16, USUB16 + SEL, USUB16 + SEL.
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t
raised_terms(const Mag16* terms, std::uint32_t offset2, std::uint32_t floor2) noexcept {
    const std::uint32_t t = kdetail::load_u32(terms);
    return m4::umax16(m4::select_ge16(t, 0x00010001U, m4::uqadd16(t, offset2), 0U), floor2);
}

/// The sum of both halves of each of `n` words (bands packed two per word).
[[nodiscard]] BATDECK_M4_ALWAYS_INLINE inline std::uint32_t halves_sum(const std::uint32_t* w,
                                                                       std::size_t n) noexcept {
    std::uint32_t lo = 0;  // two sums: independent adds (UXTAH, and ADD with LSR #16)
    std::uint32_t hi = 0;
    std::size_t k = 0;
    for (; k + 2 <= n; k += 2) {  // two words per step: half the loop's own instructions
        lo += (w[k] & 0xFFFFU) + (w[k + 1] & 0xFFFFU);
        hi += (w[k] >> 16U) + (w[k + 1] >> 16U);
    }
    if (k < n) {
        lo += w[k] & 0xFFFFU;
        hi += w[k] >> 16U;
    }
    return lo + hi;
}

/// For each half v of `n` words, c = min(v, clip) added to `clipped` and |c - m| to `distance`;
/// `cc` and `mm` hold clip and m in both halves. The distance comes from the sums of c and of
/// e = max(m - c, 0) (one UQSUB16): |c - m| = c - m + 2 e.
BATDECK_M4_ALWAYS_INLINE inline void clipped_distance(const std::uint32_t* w, std::size_t n,
                                                      std::uint32_t cc, std::uint32_t mm,
                                                      std::uint32_t& clipped,
                                                      std::uint32_t& distance) noexcept {
    std::uint32_t c_lo = 0;
    std::uint32_t c_hi = 0;
    std::uint32_t e_lo = 0;
    std::uint32_t e_hi = 0;
    std::size_t k = 0;
    if (((cc | mm) & 0x80008000U) == 0U) {
        // clip and m below 32768: every c (<= clip) and e (<= m) fits a signed half, so one
        // SMLAD by 0x00010001 adds both halves; two words per step
        for (; k + 2 <= n; k += 2) {
            const std::uint32_t w0 = w[k];
            const std::uint32_t w1 = w[k + 1];
            const std::uint32_t c0 = w0 - uqsub16(w0, cc);
            const std::uint32_t c1 = w1 - uqsub16(w1, cc);
            c_lo = m4::smlad(c0, 0x00010001U, c_lo);
            e_lo = m4::smlad(uqsub16(mm, c0), 0x00010001U, e_lo);
            c_hi = m4::smlad(c1, 0x00010001U, c_hi);
            e_hi = m4::smlad(uqsub16(mm, c1), 0x00010001U, e_hi);
        }
    }
    for (; k < n; ++k) {
        // min(v, clip) per half: v - max(v - clip, 0), no borrow between the halves.
        const std::uint32_t c = w[k] - uqsub16(w[k], cc);
        const std::uint32_t e = uqsub16(mm, c);
        c_lo += c & 0xFFFFU;
        c_hi += c >> 16U;
        e_lo += e & 0xFFFFU;
        e_hi += e >> 16U;
    }
    const std::uint32_t sum_c = c_lo + c_hi;
    clipped += sum_c;
    // modulo 2^32: the true value, a sum of |c - m|, is never negative
    distance += sum_c + 2U * (e_lo + e_hi) - static_cast<std::uint32_t>(2 * n) * (mm & 0xFFFFU);
}

}  // namespace batdeck::packed
