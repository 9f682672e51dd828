// SPDX-License-Identifier: Apache-2.0
// Shared pieces of the batdeck Python module: array checks, the ParseError exception.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <batdeck/core/iq_sample.hpp>
#include <batdeck/core/status.hpp>
#include <batdeck/core/units.hpp>
#include <batdeck/host/parse_error.hpp>

namespace batdeck_python {

namespace py = pybind11;

void bind_pipelines(py::module_& m);
void bind_controller(py::module_& m);
void bind_recordings(py::module_& m);
void bind_sim(py::module_& m);

/// Raises batdeck.ParseError (a ValueError) with the `file:line:column: reason` text and the
/// fields as attributes. Needs the GIL.
[[noreturn]] void raise_parse_error(const batdeck::host::ParseError& e);

/// Refuses `value` outside lo .. hi with "NAME must be within LO .. HI UNIT (got VALUE)" (a NaN
/// is outside too).
template <class T>
void require_within(const char* name, T value, T lo, T hi, const char* unit = "") {
    if (!(value >= lo && value <= hi)) {
        throw py::value_error(std::string(name) + " must be within " +
                              py::str(py::cast(lo)).cast<std::string>() + " .. " +
                              py::str(py::cast(hi)).cast<std::string>() + unit + " (got " +
                              py::str(py::cast(value)).cast<std::string>() + ")");
    }
}

/// A seed or count taken as a Python int: a negative one raises "NAME must not be negative
/// (got -1)" (as an unsigned argument pybind11 refused it with its generic "incompatible
/// function arguments"); one beyond `T` raises "NAME must be at most MAX".
template <class T>
T non_negative(const char* name, const py::int_& value) {
    static_assert(std::is_unsigned_v<T>, "non_negative: an unsigned type");
    if (py::int_(0) > value) {
        throw py::value_error(std::string(name) + " must not be negative (got " +
                              py::str(static_cast<py::handle>(value)).cast<std::string>() + ")");
    }
    if (value > py::int_(std::numeric_limits<T>::max())) {
        throw py::value_error(std::string(name) + " must be at most " +
                              std::to_string(std::numeric_limits<T>::max()) + " (got " +
                              py::str(static_cast<py::handle>(value)).cast<std::string>() + ")");
    }
    return value.cast<T>();
}

/// The position of `value` in `choices`; else raises "NAME must be A, B or C (got 'VALUE')".
inline std::size_t require_one_of(const char* name, const std::string& value,
                                  std::initializer_list<const char*> choices) {
    std::size_t k = 0;
    std::string list;
    for (const char* c : choices) {
        if (value == c) { return k; }
        list += (k == 0 ? "" : k + 1 == choices.size() ? " or " : ", ") + std::string(c);
        ++k;
    }
    throw py::value_error(std::string(name) + " must be " + list + " (got '" + value + "')");
}

/// The ODR divider of 2, 4 or 8; else raises ValueError.
inline batdeck::OdrDivider odr_divider(unsigned div) {
    batdeck::OdrDivider d{};
    if (!batdeck::odr_divider_from(div, d)) {
        throw py::value_error("odr_div must be 2, 4 or 8 (got " + std::to_string(div) + ")");
    }
    return d;
}

/// Refuses a refused setting with the C++ reason (ValueError).
inline void check(batdeck::ConfigStatus s) {
    if (s != batdeck::ConfigStatus::ok) { throw py::value_error(batdeck::to_string(s)); }
}

/// Refuses `a` unless it is 1-D with one value per frame: "WHAT needs one value per frame".
inline void require_per_frame(const char* what, const py::array& a, py::ssize_t frames) {
    if (a.ndim() != 1 || a.shape(0) != frames) {
        throw py::value_error(std::string(what) + " needs one value per frame (" +
                              std::to_string(frames) + "), a 1-D array");
    }
}

/// Frames of one kind, C-contiguous (a view of the caller's array when it already is).
template <class T>
using carray = py::array_t<T, py::array::c_style | py::array::forcecast>;

/// What a frame or a recording holds.
enum class Samples : std::uint8_t { iq, amplitudes, magnitudes };

/// The sample kind of `a` by dtype and shape: int16 (.., N, 2) pairs are I/Q, uint16 are
/// amplitudes, float32 magnitudes. `frame_dims` is 1 for a frame, 2 for a recording (plus the
/// pair axis for I/Q). Throws TypeError / ValueError with the reason otherwise.
inline Samples kind_of(const py::array& a, py::ssize_t frame_dims, const char* what) {
    const auto nd = a.ndim();
    if (a.dtype().is(py::dtype::of<std::int16_t>())) {
        if (nd != frame_dims + 1 || a.shape(nd - 1) != 2) {
            throw py::value_error(std::string(what) + ": int16 I/Q samples need the shape " +
                                  (frame_dims == 1 ? "(N, 2)" : "(frames, N, 2)") +
                                  " of (q, i) pairs");
        }
        return Samples::iq;
    }
    const bool amp = a.dtype().is(py::dtype::of<std::uint16_t>());
    const bool mag = a.dtype().is(py::dtype::of<float>());
    if (!amp && !mag) {
        throw py::type_error(std::string(what) +
                             ": expected int16 (q, i) pairs, uint16 "
                             "amplitudes or float32 magnitudes, got dtype " +
                             py::str(a.dtype()).cast<std::string>() +
                             " (convert with .astype() after checking the range)");
    }
    if (nd != frame_dims) {
        throw py::value_error(std::string(what) + ": " +
                              (amp ? "uint16 amplitudes" : "float32 magnitudes") +
                              " need the shape " + (frame_dims == 1 ? "(N,)" : "(frames, N)"));
    }
    return amp ? Samples::amplitudes : Samples::magnitudes;
}

/// A numpy array that owns a vector's storage (no copy).
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
    auto* owner = new std::vector<T>(std::move(v));
    py::capsule free(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(shape, owner->data(), free);
}

/// A numpy bool array over bytes of 0 and 1 (no copy).
inline py::array to_numpy_bool(std::vector<std::uint8_t>&& v, std::vector<py::ssize_t> shape) {
    auto* owner = new std::vector<std::uint8_t>(std::move(v));
    py::capsule free(owner, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
    return py::array(py::dtype("bool"), shape, owner->data(), free);
}

/// One numpy value per row: `get` (a member pointer or a function) of every row of `rows`, a
/// bool as numpy bool, an enum as its underlying integer.
template <class Rows, class Get>
py::array column(const Rows& rows, Get get) {
    using T = std::decay_t<std::invoke_result_t<Get&, const typename Rows::value_type&>>;
    using Stored =
        std::conditional_t<std::is_same_v<T, bool>, std::uint8_t,
                           typename std::conditional_t<std::is_enum_v<T>, std::underlying_type<T>,
                                                       std::type_identity<T>>::type>;
    std::vector<Stored> v;
    v.reserve(rows.size());
    for (const auto& r : rows) { v.push_back(static_cast<Stored>(std::invoke(get, r))); }
    const std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(v.size())};
    if constexpr (std::is_same_v<T, bool>) {
        return to_numpy_bool(std::move(v), shape);
    } else {
        return to_numpy(std::move(v), shape);
    }
}

}  // namespace batdeck_python
