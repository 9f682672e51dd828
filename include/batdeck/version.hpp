// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The release of batdeck these headers belong to (docs/compatibility.md says what a change
/// of each number means). The single source of the version: CMakeLists.txt reads the three
/// numbers below into `project(VERSION)`, so the CMake package (`batdeck_VERSION`), every
/// tool's `--version` and the Python module's `__version__` report the same release, and a
/// firmware build without CMake (the Crazyflie app's Makefile) sees it too.

#include <cstdint>

/// Incremented for a release that may break the API or a file format (after 1.0).
#define BATDECK_VERSION_MAJOR 0
/// Incremented for a release that adds features (before 1.0: also for breaking changes).
#define BATDECK_VERSION_MINOR 2
/// Incremented for a release that only fixes bugs.
#define BATDECK_VERSION_PATCH 0
/// "MAJOR.MINOR.PATCH".
#define BATDECK_VERSION_STRING "0.2.0"

namespace batdeck {

/// A release number, comparable (e.g. `batdeck::version >= Version{0, 2, 0}`).
struct Version {
    std::uint16_t major = 0;  ///< see BATDECK_VERSION_MAJOR
    std::uint16_t minor = 0;  ///< see BATDECK_VERSION_MINOR
    std::uint16_t patch = 0;  ///< see BATDECK_VERSION_PATCH

    friend constexpr auto operator<=>(const Version&, const Version&) = default;
};

/// The release of these headers.
inline constexpr Version version{BATDECK_VERSION_MAJOR, BATDECK_VERSION_MINOR,
                                 BATDECK_VERSION_PATCH};

/// The release as text, "MAJOR.MINOR.PATCH".
inline constexpr const char* version_string = BATDECK_VERSION_STRING;

}  // namespace batdeck
