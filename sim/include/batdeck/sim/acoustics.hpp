// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the acoustics behind the echo model. Air absorption (ISO 9613-1), the horn's
/// beam pattern, Fresnel integrals for echoes from finite surfaces, the pulse envelope.

#include <cmath>
#include <complex>
#include <numbers>

#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

/// Atmospheric absorption in dB/m after ISO 9613-1:1993 (equations 3 to 5 and the molar
/// concentration of water vapour of annex B). At 50 kHz, 22 °C, 45 % RH: ~1.5 dB/m, so an
/// echo from 3 m (6 m of path) loses ~9 dB on top of the spherical spreading.
[[nodiscard]] inline double air_absorption_db_per_m(double f_hz, const Air& air) {
    const double t = 273.15 + air.temperature_c;
    const double t0 = 293.15;
    const double t01 = 273.16;
    const double pa_pr = air.pressure_kpa / 101.325;
    const double c = -6.8346 * std::pow(t01 / t, 1.261) + 4.6151;
    const double psat_pr = std::pow(10.0, c);
    const double h = 100.0 * air.relative_humidity * psat_pr / pa_pr;  // molar conc., percent
    const double fr_o = pa_pr * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h));
    const double fr_n = pa_pr * std::pow(t / t0, -0.5) *
                        (9.0 + 280.0 * h * std::exp(-4.170 * (std::pow(t / t0, -1.0 / 3.0) - 1.0)));
    const double f2 = f_hz * f_hz;
    return 8.686 * f2 *
           (1.84e-11 / pa_pr * std::sqrt(t / t0) +
            std::pow(t / t0, -2.5) * (0.01275 * std::exp(-2239.1 / t) / (fr_o + f2 / fr_o) +
                                      0.1068 * std::exp(-3352.0 / t) / (fr_n + f2 / fr_n)));
}

/// The horn's beam pattern (one way; the echo sees it twice).
///
/// Main lobe: the horn's mouth radiates like a baffled circular piston, 2 J1(x) / x with
/// x = ka sin(theta), whose size ka follows from the field of view. The paper's 55° FoV is read
/// as the full width at which the round-trip (pulse-echo) amplitude has fallen to half
/// (-6 dB), the way TDK states the FoV of its horns: -3 dB one way at 27.5°, ka = 3.5 (a mouth
/// about one wavelength, 7 mm, wide).
///
/// Outside the main lobe the pattern does not fall below `side_db` up to 90° off the axis: a
/// mouth one wavelength wide, not in an infinite baffle, radiates broadly to the side; the
/// horn adds about 10 dB of directivity to the bare PMUT (the ICU-30201 without a horn has a
/// 180° FoV), and off its main lobe it radiates about as the bare PMUT does, -10 dB. This
/// level decides whether a wall approached at a shallow angle is seen before the drone
/// touches it (its specular echo then comes from far off the axis, and the ringdown blinds
/// the last 0.22 m): the paper's drone never hit a wall in 44 minutes of exploration, which
/// needs at least -13 dB one way at 90° (walls within ~0.35 m stay above the threshold up to
/// 90° off the axis); -10 dB satisfies it. Behind the sensor the level falls to `back_db` at
/// 120°. Below the sensor (more than `shadow_deg` under its horizontal plane) the deck and the
/// drone's body shade it by `shadow_db` more, so the floor straight below stays well under
/// the threshold (its specular echo would otherwise be ~3000 LSB at 0.7 m).
struct BeamPattern {
    double fov_deg = 55.0;       ///< full width at `fov_level_db` round trip
    double fov_level_db = -6.0;  ///< round-trip level at the edge of the FoV
    double side_db = -10.0;      ///< one way, from the main lobe's edge to 90° off the axis
    double back_db = -25.0;      ///< one way, beyond 120°
    double shadow_deg = 60.0;    ///< directions further below the sensor's plane are shaded
    double shadow_db = -10.0;    ///< one way, extra, by the drone's body

    /// ka of the piston whose one-way response is fov_level_db / 2 at half the FoV.
    [[nodiscard]] double ka() const {
        const double target = std::pow(10.0, fov_level_db / 40.0);  // one way
        // solve 2 J1(x) / x = target on the main lobe (x < 3.83) by bisection
        double lo = 1e-6;
        double hi = 3.8317;
        for (int i = 0; i < 60; ++i) {
            const double mid = 0.5 * (lo + hi);
            const double v = 2.0 * std::cyl_bessel_j(1.0, mid) / mid;
            (v > target ? lo : hi) = mid;
        }
        return 0.5 * (lo + hi) / std::sin(0.5 * fov_deg * std::numbers::pi / 180.0);
    }

    /// One-way amplitude gain at `theta` radians off the axis.
    [[nodiscard]] double one_way(double theta) const { return one_way(theta, ka()); }
    /// The same with ka() computed once.
    [[nodiscard]] double one_way(double theta, double ka_value) const {
        const double side = std::pow(10.0, side_db / 20.0);
        const double half_pi = 0.5 * std::numbers::pi;
        if (theta <= half_pi) {
            const double x = ka_value * std::sin(theta);
            const double piston = x < 1e-6 ? 1.0 : std::abs(2.0 * std::cyl_bessel_j(1.0, x) / x);
            return piston > side ? piston : side;
        }
        const double back_start = 2.0 * std::numbers::pi / 3.0;  // 120°
        if (theta >= back_start) { return std::pow(10.0, back_db / 20.0); }
        const double f = (theta - half_pi) / (back_start - half_pi);
        return std::pow(10.0, (side_db + f * (back_db - side_db)) / 20.0);
    }
    /// One-way gain for the direction cosine c = cos(theta).
    [[nodiscard]] double one_way_cos(double c) const {
        return one_way(std::acos(c < -1.0 ? -1.0 : (c > 1.0 ? 1.0 : c)));
    }
};

/// The two Fresnel integrals at one point (see fresnel()).
struct FresnelCS {
    /// C(x).
    double c = 0.0;
    /// S(x).
    double s = 0.0;
};

/// Fresnel integrals C(x) = int_0^x cos(pi t^2 / 2) dt and S(x) (sin), with the rational
/// auxiliary functions of Abramowitz & Stegun 7.3.32-33 (absolute error < 2e-3).
[[nodiscard]] inline FresnelCS fresnel(double x) {
    const double ax = std::abs(x);
    const double f = (1.0 + 0.926 * ax) / (2.0 + 1.792 * ax + 3.104 * ax * ax);
    const double g = 1.0 / (2.0 + 4.142 * ax + 3.492 * ax * ax + 6.670 * ax * ax * ax);
    const double arg = 0.5 * std::numbers::pi * ax * ax;
    const double sn = std::sin(arg);
    const double cs = std::cos(arg);
    FresnelCS r{0.5 + f * sn - g * cs, 0.5 - f * cs - g * sn};
    if (x < 0.0) {
        r.c = -r.c;
        r.s = -r.s;
    }
    return r;
}

/// How much of a monostatic reflection a finite strip returns, relative to an infinite plane:
/// the Kirchhoff integral over [u0, u1] (offsets from the specular point along one axis of the
/// surface) at distance r and wavelength lambda, in the paraxial (Fresnel) approximation:
/// round-trip phase k u^2 / r, so t = 2 u / sqrt(lambda r) and
/// phi = ((C(t1) - C(t0)) - j (S(t1) - S(t0))) / (1 - j).
/// An infinite strip gives 1; a 2.5 cm desk edge at 1 m gives ~0.4; a strip far off the
/// specular point gives the small, phase-rotating edge-diffraction echo.
[[nodiscard]] inline std::complex<double> fresnel_strip(double u0, double u1, double r,
                                                        double lambda) {
    const double k = 2.0 / std::sqrt(lambda * r);
    const FresnelCS a = fresnel(k * u0);
    const FresnelCS b = fresnel(k * u1);
    const std::complex<double> num(b.c - a.c, -(b.s - a.s));
    return num / std::complex<double>(1.0, -1.0);
}

/// The received envelope of one echo (0..1): the transmit burst of `burst_s` seconds through
/// the transducer twice (transmit and receive), each a first-order band-pass whose envelope
/// time constant is tau_s = 1 / (pi * bandwidth). Step response of the two poles:
/// s2(t) = 1 - (1 + t / tau) exp(-t / tau); the burst is s2(t) - s2(t - burst).
[[nodiscard]] inline double pulse_envelope(double t_s, double burst_s, double tau_s) {
    const auto s2 = [tau_s](double t) {
        if (t <= 0.0) { return 0.0; }
        const double x = t / tau_s;
        return 1.0 - (1.0 + x) * std::exp(-x);
    };
    return s2(t_s) - s2(t_s - burst_s);
}

}  // namespace batdeck::sim
