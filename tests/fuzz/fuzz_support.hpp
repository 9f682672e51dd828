// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared checks of the libFuzzer targets (tests/fuzz/*_fuzz.cpp). A broken invariant aborts,
// which libFuzzer reports as a crash with the input that caused it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "batdeck/host/parse_error.hpp"

namespace batdeck_fuzz {

[[noreturn]] inline void fail(const char* what, const std::string& detail = {}) {
    std::fprintf(stderr, "fuzz invariant broken: %s %s\n", what, detail.c_str());
    std::abort();
}

#define BATDECK_FUZZ_CHECK(cond, ...)                                                              \
    do {                                                                                           \
        if (!(cond)) { ::batdeck_fuzz::fail(#cond, ##__VA_ARGS__); }                               \
    } while (false)

/// The control byte in front of every input picks the reader's settings, so that one corpus
/// reaches every code path (small sample counts, the 340 of the ICU-30201, tiny line limits).
struct Control {
    std::size_t samples = 1;
    batdeck::host::ReaderOptions options{};
};

inline Control control(std::uint8_t c) {
    Control k;
    k.samples = (c & 0x80U) != 0 ? 340U : (c & 0x07U) + 1U;
    if ((c & 0x40U) != 0) { k.options.max_line_bytes = 16U + (c & 0x30U); }
    return k;
}

/// An error must be located within the input and say something.
inline void check_error(const batdeck::host::ParseError& e, std::string_view input,
                        const char* name) {
    BATDECK_FUZZ_CHECK(e.file == name);
    BATDECK_FUZZ_CHECK(!e.reason.empty());
    BATDECK_FUZZ_CHECK(e.message().size() > e.reason.size());
    std::size_t lines = 1;
    for (const char ch : input) { lines += ch == '\n' ? 1U : 0U; }
    BATDECK_FUZZ_CHECK(e.line >= 1 && e.line <= lines, e.message());
    BATDECK_FUZZ_CHECK(e.column >= 1 && e.column <= input.size() + 2, e.message());
    BATDECK_FUZZ_CHECK(e.reason.size() < 512, e.message());  // tokens are shortened
}

}  // namespace batdeck_fuzz
