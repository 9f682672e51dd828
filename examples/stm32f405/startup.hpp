// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// What startup.cpp gives an image: the entry point it calls and the stack bounds of the linker
/// script, with stack painting to measure the worst stack depth.

#include <cstdint>

extern "C" {
/// The image's entry point, called by the reset handler; its result is the emulator's exit code.
int batdeck_image_main();

extern std::uint32_t __stack_limit[];
extern std::uint32_t __stack_top[];
}

namespace batdeck::image {

inline constexpr std::uint32_t stack_paint = 0xA5C3A5C3U;

[[nodiscard]] inline std::uint32_t* current_sp() noexcept {
    std::uint32_t* sp = nullptr;
#if defined(__arm__)
    __asm__ volatile("mov %0, sp" : "=r"(sp));
#endif
    return sp;
}

/// Paints the unused stack below the caller's frame (keeping `margin_words` free below the
/// current stack pointer for this function itself).
__attribute__((noinline)) inline void paint_stack(std::uint32_t margin_words = 16) noexcept {
    std::uint32_t* const end = current_sp() - margin_words;
    for (volatile std::uint32_t* p = __stack_limit; p < end; ++p) { *p = stack_paint; }
}

/// Lowest address below which the stack is still painted: the deepest the stack has been since
/// `paint_stack()`.
[[nodiscard]] inline const std::uint32_t* stack_low_water() noexcept {
    const volatile std::uint32_t* p = __stack_limit;
    while (p < __stack_top && *p == stack_paint) { ++p; }
    return const_cast<const std::uint32_t*>(p);
}

}  // namespace batdeck::image
