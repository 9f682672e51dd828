// SPDX-License-Identifier: Apache-2.0
// Command-line helpers shared by the host tools (CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <string>
#include <type_traits>

namespace tools_cli {

/// A numeric option with its default shown in --help. CLI11 parses and prints 8-bit integers
/// as characters (a default of 16 shows as "^P"): those go through an unsigned or int.
template <class T>
CLI::Option* add_number(CLI::App& app, const std::string& name, T& value,
                        const std::string& description) {
    static_assert(std::is_arithmetic_v<T>, "add_number: a numeric option");
    if constexpr (std::is_integral_v<T> && sizeof(T) == 1) {
        using Wide = std::conditional_t<std::is_signed_v<T>, int, unsigned>;
        return app.add_option<T, Wide>(name, value, description)
            ->default_str(std::to_string(static_cast<Wide>(value)));
    } else {
        return app.add_option(name, value, description)->capture_default_str();
    }
}

/// For counts and seeds: CLI11 reads "-1" into an unsigned option as a large number (a seed
/// of 2^64 - 1); refuse a sign instead.
inline CLI::Validator non_negative() {
    return CLI::Validator(
        [](std::string& v) {
            return v.find('-') == std::string::npos ? std::string()
                                                    : "must not be negative, found " + v;
        },
        "NONNEGATIVE", "non-negative");
}

/// CLI::Range(lo, hi) that also refuses NaN and infinities: CLI::Range tests `v < lo || v > hi`,
/// which NaN passes, so "--wall nan" would reach the code as a distance. Same --help text.
template <class T>
CLI::Validator finite_range(T lo, T hi) {
    const CLI::Range range(lo, hi);
    return CLI::Validator(
        [range](std::string& v) {
            char* end = nullptr;
            const double d = std::strtod(v.c_str(), &end);
            if (end != v.c_str() && !std::isfinite(d)) {
                return "must be a finite number, found " + v;
            }
            return range(v);
        },
        range.get_description());
}

}  // namespace tools_cli
