// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// ARM semihosting for the bare-metal images (QEMU: -semihosting-config enable=on,target=native):
/// text output and the exit code, nothing else. Plus a few formatting helpers, since the images
/// link no printf.

#include <cstdint>

namespace batdeck::image {

namespace semihosting {

inline constexpr std::uint32_t sys_write0 = 0x04;
inline constexpr std::uint32_t sys_exit = 0x18;
inline constexpr std::uint32_t sys_exit_extended = 0x20;
inline constexpr std::uint32_t adp_stopped_application_exit = 0x20026;  // angel_SWIreason_...

inline std::uint32_t call(std::uint32_t op, const void* arg) noexcept {
#if defined(__arm__)
    register std::uint32_t r0 __asm__("r0") = op;
    register const void* r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
#else
    (void)op;
    (void)arg;
    return 0;
#endif
}

inline void write(const char* text) noexcept { (void)call(sys_write0, text); }

/// Ends the emulation with `code` as QEMU's exit status (SYS_EXIT_EXTENDED: reason
/// ApplicationExit, subcode = the exit code).
[[noreturn]] inline void exit(int code) noexcept {
    const std::uint32_t block[2] = {adp_stopped_application_exit, static_cast<std::uint32_t>(code)};
    (void)call(sys_exit_extended, block);
    for (;;) {}
}

}  // namespace semihosting

/// Small fixed-buffer text builder (no heap, no printf).
class Line {
public:
    Line& str(const char* s) noexcept {
        while (*s != '\0' && n_ + 1 < sizeof(buf_)) { buf_[n_++] = *s++; }
        buf_[n_] = '\0';
        return *this;
    }
    Line& u32(std::uint32_t v) noexcept {
        char tmp[11];
        int k = 0;
        do {
            tmp[k++] = static_cast<char>('0' + v % 10U);
            v /= 10U;
        } while (v != 0U);
        while (k > 0 && n_ + 1 < sizeof(buf_)) { buf_[n_++] = tmp[--k]; }
        buf_[n_] = '\0';
        return *this;
    }
    Line& i32(std::int32_t v) noexcept {
        if (v < 0) {
            str("-");
            return u32(0U - static_cast<std::uint32_t>(v));
        }
        return u32(static_cast<std::uint32_t>(v));
    }
    Line& hex(std::uint32_t v) noexcept {
        str("0x");
        for (int s = 28; s >= 0; s -= 4) {
            const std::uint32_t d = (v >> static_cast<unsigned>(s)) & 0xFU;
            const char c[2] = {static_cast<char>(d < 10U ? '0' + d : 'a' + (d - 10U)), '\0'};
            str(c);
        }
        return *this;
    }
    void print() noexcept {
        str("\n");
        semihosting::write(buf_);
        n_ = 0;
        buf_[0] = '\0';
    }

private:
    char buf_[160] = {};
    std::uint32_t n_ = 0;
};

}  // namespace batdeck::image
