// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the simulator's random numbers. PCG32 (the generator the controller's exploration
/// uses) with our own uniform and normal transforms, so a seed gives the same flight with every
/// standard library (std::normal_distribution is implementation-defined).

#include <cmath>
#include <cstdint>

#include "batdeck/control/random.hpp"

namespace batdeck::sim {

/// SplitMix64: derives independent seeds (one per flight, per sensor, per noise process) from
/// one user seed.
[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1U);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
}

/// The simulator's random stream: PCG32 seeded through a splitmix mixer, with uniform, normal and
/// sign draws. The same seed gives the same stream on every platform.
class Rng {
public:
    /// A stream for `seed` (mixed, so that neighbouring seeds give unrelated streams).
    explicit Rng(std::uint64_t seed = 1) : pcg_(mix_seed(seed, 0), mix_seed(seed, 1)) {}

    /// Uniform in [0, 1), 53 random bits.
    double uniform() {
        const std::uint64_t hi = pcg_();
        const std::uint64_t lo = pcg_();
        return static_cast<double>(((hi << 32U) | lo) >> 11U) * 0x1.0p-53;
    }
    /// Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

    /// Standard normal (Marsaglia's polar method; the second value is cached).
    double normal() {
        if (have_spare_) {
            have_spare_ = false;
            return spare_;
        }
        double u = 0.0;
        double v = 0.0;
        double s = 0.0;
        do {
            u = 2.0 * uniform() - 1.0;
            v = 2.0 * uniform() - 1.0;
            s = u * u + v * v;
        } while (s >= 1.0 || s == 0.0);
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        spare_ = v * f;
        have_spare_ = true;
        return u * f;
    }
    /// Normal with the given mean and standard deviation.
    double normal(double mean, double sigma) { return mean + sigma * normal(); }

    /// +1 or -1.
    int sign() { return (pcg_() & 1U) != 0 ? 1 : -1; }

private:
    control::Pcg32 pcg_;
    double spare_ = 0.0;
    bool have_spare_ = false;
};

/// A disturbance of a real hover: its standard deviation (in the unit of the quantity it
/// disturbs) and its correlation time.
struct Disturbance {
    double sigma = 0.0;  ///< standard deviation (0: off)
    double tau_s = 1.0;  ///< correlation time, seconds (0: off)
};

/// Ornstein-Uhlenbeck process: a random value with standard deviation `sigma` and correlation
/// time `tau_s`, advanced exactly for any step (used for hover jitter, height hold, drift).
class OrnsteinUhlenbeck {
public:
    /// A process with standard deviation `sigma` and correlation time `tau_s` (seconds); 0 until
    /// start().
    OrnsteinUhlenbeck(double sigma, double tau_s) : sigma_(sigma), tau_s_(tau_s) {}
    /// The process of a disturbance.
    explicit OrnsteinUhlenbeck(const Disturbance& d) : OrnsteinUhlenbeck(d.sigma, d.tau_s) {}

    /// Draws the initial value from the stationary distribution.
    void start(Rng& rng) { x_ = sigma_ * rng.normal(); }
    /// Advances by `dt_s` seconds and returns the new value.
    double step(double dt_s, Rng& rng) {
        if (!(tau_s_ > 0.0) || !(sigma_ > 0.0)) { return x_ = 0.0; }
        const double a = std::exp(-dt_s / tau_s_);
        x_ = a * x_ + sigma_ * std::sqrt(1.0 - a * a) * rng.normal();
        return x_;
    }
    /// The current value.
    [[nodiscard]] double value() const { return x_; }

private:
    double sigma_;
    double tau_s_;
    double x_ = 0.0;
};

}  // namespace batdeck::sim
