// SPDX-License-Identifier: Apache-2.0
// Command-line helpers shared by the host tools (CLI11).
#pragma once

#include <CLI/CLI.hpp>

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

}  // namespace tools_cli
