// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Assertion policy: `BATDECK_ASSERT(condition)` for programming errors (never for bad input,
/// which gets a status code). Chosen with `BATDECK_ASSERT_POLICY` before the first batdeck
/// include (or in a `batdeck_user_profile.hpp`, see profile/user.hpp):
///
/// | policy                         | on failure                                                |
/// |--------------------------------|-----------------------------------------------------------|
/// | `BATDECK_ASSERT_POLICY_ASSERT`  | `assert()` from `<cassert>` (host default; gone with NDEBUG) |
/// | `BATDECK_ASSERT_POLICY_HANDLER` | calls the handler hook, then continues; no handler: trap  |
/// |                                | (firmware default: bare-metal ARM, `BATDECK_FIRMWARE`)     |
/// | `BATDECK_ASSERT_POLICY_NONE`    | nothing (the condition is not evaluated)                  |
///
/// The handler policy prints nothing and allocates nothing: firmware installs a function with
/// `batdeck::set_assert_handler` (the Crazyflie app can forward to its own ASSERT machinery, a
/// test can count calls). Without one, a failed assertion executes a trap instruction
/// (`__builtin_trap`, UDF on the M4: a HardFault the debugger stops at). With
/// `BATDECK_ASSERT_NO_TEXT` the handler receives null strings, so the expression and file names
/// cost no flash.

#include "batdeck/profile/user.hpp"

/// \def BATDECK_ASSERT_POLICY
/// The assertion policy in force: one of the three values below (see the file's table).
/// \def BATDECK_ASSERT(condition)
/// Checks a programming error (never bad input) under BATDECK_ASSERT_POLICY; an expression
/// of type void.
/// \def BATDECK_ASSERT_TEXT_(text)
/// Internal: `text`, or nullptr under BATDECK_ASSERT_NO_TEXT.

/// Policy: assertions compiled out, the condition not evaluated.
#define BATDECK_ASSERT_POLICY_NONE 0
/// Policy: `assert()` (host default).
#define BATDECK_ASSERT_POLICY_ASSERT 1
/// Policy: the installed handler, else a trap (firmware default).
#define BATDECK_ASSERT_POLICY_HANDLER 2

#if !defined(BATDECK_ASSERT_POLICY)
#if defined(BATDECK_FIRMWARE) || (defined(__arm__) && !defined(__linux__) && !defined(__APPLE__))
#define BATDECK_ASSERT_POLICY BATDECK_ASSERT_POLICY_HANDLER
#else
#define BATDECK_ASSERT_POLICY BATDECK_ASSERT_POLICY_ASSERT
#endif
#endif

#if BATDECK_ASSERT_POLICY == BATDECK_ASSERT_POLICY_ASSERT
#include <cassert>
#endif

namespace batdeck {

/// Called with the failed expression, the file and the line (null strings under
/// BATDECK_ASSERT_NO_TEXT). May return: execution then continues after the assertion.
using assert_handler = void (*)(const char* expression, const char* file, unsigned line) noexcept;

namespace detail {
// Constant-initialised (no global constructor).
inline constinit assert_handler installed_assert_handler = nullptr;
}  // namespace detail

/// Installs `handler` (nullptr: trap on failure); returns the previous one.
inline assert_handler set_assert_handler(assert_handler handler) noexcept {
    const assert_handler previous = detail::installed_assert_handler;
    detail::installed_assert_handler = handler;
    return previous;
}

/// The installed handler (nullptr when none: a failure traps).
[[nodiscard]] inline assert_handler current_assert_handler() noexcept {
    return detail::installed_assert_handler;
}

/// What BATDECK_ASSERT calls under the handler policy (out of line: the check costs a compare
/// and a branch at the call site).
#if defined(__GNUC__) || defined(__clang__)
__attribute__((cold, noinline))
#endif
inline void
assert_failed(const char* expression, const char* file, unsigned line) noexcept {
    if (const assert_handler h = detail::installed_assert_handler; h != nullptr) {
        h(expression, file, line);
        return;
    }
#if defined(__GNUC__) || defined(__clang__)
    __builtin_trap();
#else
    for (;;) {}
#endif
}

}  // namespace batdeck

#if defined(BATDECK_ASSERT_NO_TEXT)
#define BATDECK_ASSERT_TEXT_(text) nullptr
#else
#define BATDECK_ASSERT_TEXT_(text) text
#endif

#if BATDECK_ASSERT_POLICY == BATDECK_ASSERT_POLICY_NONE
#define BATDECK_ASSERT(condition) static_cast<void>(sizeof(!(condition)))
#elif BATDECK_ASSERT_POLICY == BATDECK_ASSERT_POLICY_HANDLER
#define BATDECK_ASSERT(condition)                                                                  \
    ((condition) ? static_cast<void>(0)                                                            \
                 : ::batdeck::assert_failed(BATDECK_ASSERT_TEXT_(#condition),                      \
                                            BATDECK_ASSERT_TEXT_(__FILE__),                        \
                                            static_cast<unsigned>(__LINE__)))
#elif BATDECK_ASSERT_POLICY == BATDECK_ASSERT_POLICY_ASSERT
#define BATDECK_ASSERT(condition) assert(condition)
#else
#error "BATDECK_ASSERT_POLICY must be BATDECK_ASSERT_POLICY_NONE, _ASSERT or _HANDLER"
#endif
