// SPDX-License-Identifier: Apache-2.0
// Sample index <-> distance and time, against the paper's numbers (section "Sensor
// Characterization"): 13.72 mm per sample, 4.66 m and 27.2 ms for 340 samples at 50 kHz, N = 4.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "batdeck/core/detection.hpp"
#include "batdeck/core/status.hpp"
#include "batdeck/core/units.hpp"

namespace {

using batdeck::ConfigStatus;
using batdeck::OdrDivider;
using batdeck::SampleGeometry;

constexpr float nan_f = std::numeric_limits<float>::quiet_NaN();
constexpr float inf_f = std::numeric_limits<float>::infinity();

TEST(Units, DefaultsAreThePapers) {
    const SampleGeometry g{};
    EXPECT_EQ(g.f_op_hz, 50000.0F);
    EXPECT_EQ(g.odr, OdrDivider::div4);
    EXPECT_EQ(g.speed_of_sound_mps, 343.0F);
    EXPECT_TRUE(g.cic_correction);
    EXPECT_EQ(batdeck::default_speed_of_sound_mps, 343.0F);
    EXPECT_EQ(g.validate(), ConfigStatus::ok);
}

TEST(Units, PaperResolutionAndRange) {
    const SampleGeometry g{};
    // c * N / (2 f_op) = 343 * 4 / 100000 m = 13.72 mm
    EXPECT_NEAR(static_cast<double>(g.metres_per_sample()), 0.01372, 1e-6);
    // 340 samples: 4.6648 m ("4.6 m" in the paper's table, 4.66 m in the issue)
    EXPECT_NEAR(static_cast<double>(g.range_m(340)), 340.0 * 343.0 * 4.0 / 100000.0, 1e-5);
    EXPECT_NEAR(static_cast<double>(g.range_m(340)), 4.66, 0.005);
    EXPECT_NEAR(static_cast<double>(g.range_m(0)), 0.0, 0.0);
}

TEST(Units, PaperTiming) {
    const SampleGeometry g{};
    EXPECT_NEAR(static_cast<double>(g.sample_rate_hz()), 12500.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(g.sample_period_s()), 80e-6, 1e-10);
    EXPECT_NEAR(static_cast<double>(g.listen_time_s(340)), 0.0272, 1e-7);
}

TEST(Units, OtherDividersAndFrequencies) {
    SampleGeometry g{};
    g.odr = OdrDivider::div2;
    EXPECT_NEAR(static_cast<double>(g.sample_rate_hz()), 25000.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(g.metres_per_sample()), 0.00686, 1e-7);
    g.odr = OdrDivider::div8;
    EXPECT_NEAR(static_cast<double>(g.sample_rate_hz()), 6250.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(g.metres_per_sample()), 0.02744, 1e-7);
    g.odr = OdrDivider::div4;
    g.f_op_hz = 48200.0F;  // a sensor calibrated off nominal
    EXPECT_NEAR(static_cast<double>(g.metres_per_sample()), 343.0 * 4.0 / (2.0 * 48200.0), 1e-7);
    EXPECT_NEAR(static_cast<double>(g.sample_period_s()), 4.0 / 48200.0, 1e-10);
}

TEST(Units, DividerCodesAndCicDelays) {
    EXPECT_EQ(batdeck::divisor(OdrDivider::div2), 2U);
    EXPECT_EQ(batdeck::divisor(OdrDivider::div4), 4U);
    EXPECT_EQ(batdeck::divisor(OdrDivider::div8), 8U);
    // TDK's driver: CIC delay 5/4/3 samples, ODR codes CH_ODR_FREQ_DIV_2/4/8 = 6/5/4.
    EXPECT_EQ(batdeck::cic_delay_samples(OdrDivider::div2), 5U);
    EXPECT_EQ(batdeck::cic_delay_samples(OdrDivider::div4), 4U);
    EXPECT_EQ(batdeck::cic_delay_samples(OdrDivider::div8), 3U);
    EXPECT_EQ(batdeck::soniclib_odr_code(OdrDivider::div2), 6U);
    EXPECT_EQ(batdeck::soniclib_odr_code(OdrDivider::div4), 5U);
    EXPECT_EQ(batdeck::soniclib_odr_code(OdrDivider::div8), 4U);
}

TEST(Units, DividerFromNumber) {
    OdrDivider d = OdrDivider::div4;
    EXPECT_TRUE(batdeck::odr_divider_from(2, d));
    EXPECT_EQ(d, OdrDivider::div2);
    EXPECT_TRUE(batdeck::odr_divider_from(8, d));
    EXPECT_EQ(d, OdrDivider::div8);
    EXPECT_TRUE(batdeck::odr_divider_from(4, d));
    EXPECT_EQ(d, OdrDivider::div4);
    for (const unsigned bad : {0U, 1U, 3U, 5U, 6U, 7U, 16U, 4000000000U}) {
        OdrDivider keep = OdrDivider::div2;
        EXPECT_FALSE(batdeck::odr_divider_from(bad, keep)) << bad;
        EXPECT_EQ(keep, OdrDivider::div2) << "output must be untouched on failure";
    }
}

TEST(Units, DistanceWithCicCorrection) {
    const SampleGeometry g{};
    EXPECT_EQ(g.delay_samples(), 4.0F);
    const double mps = 343.0 * 4.0 / 100000.0;
    for (int k = 5; k < 340; ++k) {
        EXPECT_NEAR(static_cast<double>(g.distance_m(static_cast<float>(k))), (k - 4) * mps, 2e-6)
            << k;
    }
    // The design notes' real recording: a wall at 2.00 m peaks near sample 150 at N = 4.
    EXPECT_NEAR(static_cast<double>(g.distance_m(150.0F)), 2.0, 0.01);
    // fractional index
    EXPECT_NEAR(static_cast<double>(g.distance_m(24.5F)), 20.5 * mps, 1e-6);
}

TEST(Units, DistanceWithoutCicCorrection) {
    SampleGeometry g{};
    g.cic_correction = false;
    EXPECT_EQ(g.delay_samples(), 0.0F);
    EXPECT_NEAR(static_cast<double>(g.distance_m(100.0F)), 100 * 0.01372, 1e-6);
    EXPECT_NEAR(static_cast<double>(g.distance_m(340.0F)), static_cast<double>(g.range_m(340)),
                1e-6);
    g.odr = OdrDivider::div2;
    EXPECT_NEAR(static_cast<double>(g.distance_m(100.0F)), 100 * 0.00686, 1e-6);
    g.cic_correction = true;  // N = 2: 5 samples of delay
    EXPECT_EQ(g.delay_samples(), 5.0F);
    EXPECT_NEAR(static_cast<double>(g.distance_m(100.0F)), 95 * 0.00686, 1e-6);
    g.odr = OdrDivider::div8;  // N = 8: 3 samples
    EXPECT_EQ(g.delay_samples(), 3.0F);
    EXPECT_NEAR(static_cast<double>(g.distance_m(100.0F)), 97 * 0.02744, 2e-6);
}

TEST(Units, DistanceNeverNegative) {
    for (const bool cic : {true, false}) {
        for (const OdrDivider n : {OdrDivider::div2, OdrDivider::div4, OdrDivider::div8}) {
            SampleGeometry g{};
            g.odr = n;
            g.cic_correction = cic;
            for (float k = -10.0F; k <= 10.0F; k += 0.25F) {
                const float d = g.distance_m(k);
                EXPECT_GE(d, 0.0F) << k;
                EXPECT_FALSE(std::signbit(d)) << "no -0.0 either, k = " << k;
            }
            EXPECT_EQ(g.distance_m(g.delay_samples()), 0.0F);
            EXPECT_EQ(g.distance_m(g.delay_samples() - 1.0F), 0.0F);
            EXPECT_GT(g.distance_m(g.delay_samples() + 1.0F), 0.0F);
        }
    }
}

TEST(Units, IndexAtInvertsDistance) {
    for (const bool cic : {true, false}) {
        for (const OdrDivider n : {OdrDivider::div2, OdrDivider::div4, OdrDivider::div8}) {
            SampleGeometry g{};
            g.odr = n;
            g.cic_correction = cic;
            g.f_op_hz = 51234.0F;
            for (float k = 6.0F; k < 340.0F; k += 0.5F) {
                EXPECT_NEAR(static_cast<double>(g.index_at(g.distance_m(k))),
                            static_cast<double>(k), 1e-3)
                    << k;
            }
            for (float d = 0.05F; d < 4.5F; d += 0.05F) {
                EXPECT_NEAR(static_cast<double>(g.distance_m(g.index_at(d))),
                            static_cast<double>(d), 1e-5)
                    << d;
            }
        }
    }
    const SampleGeometry g{};
    // 2.00 m at N = 4: 2 / 0.01372 + 4 = 149.77 samples
    EXPECT_NEAR(static_cast<double>(g.index_at(2.0F)), 2.0 / 0.01372 + 4.0, 1e-3);
    EXPECT_NEAR(static_cast<double>(g.index_at(0.0F)), 4.0, 0.0);
}

TEST(Units, SpeedOfSoundFromTemperature) {
    EXPECT_NEAR(static_cast<double>(batdeck::speed_of_sound_mps(20.0F)), 343.2, 0.05);
    EXPECT_NEAR(static_cast<double>(batdeck::speed_of_sound_mps(0.0F)), 331.3, 1e-4);
    EXPECT_NEAR(static_cast<double>(batdeck::speed_of_sound_mps(-20.0F)),
                331.3 * std::sqrt(1.0 - 20.0 / 273.15), 1e-3);
    EXPECT_NEAR(static_cast<double>(batdeck::speed_of_sound_mps(35.0F)),
                331.3 * std::sqrt(1.0 + 35.0 / 273.15), 1e-3);
    // monotonic
    float last = 0.0F;
    for (float t = -40.0F; t <= 60.0F; t += 1.0F) {
        const float c = batdeck::speed_of_sound_mps(t);
        EXPECT_GT(c, last) << t;
        last = c;
    }
    // usable as a geometry
    SampleGeometry g{};
    g.speed_of_sound_mps = batdeck::speed_of_sound_mps(20.0F);
    EXPECT_EQ(g.validate(), ConfigStatus::ok);
}

TEST(Units, ValidateOperatingFrequency) {
    for (const float f :
         {nan_f, -nan_f, inf_f, -inf_f, 0.0F, -50000.0F, 19999.0F, 250001.0F, 1.0e9F}) {
        SampleGeometry g{};
        g.f_op_hz = f;
        EXPECT_EQ(g.validate(), ConfigStatus::bad_operating_frequency) << f;
    }
    for (const float f : {20000.0F, 40000.0F, 50000.0F, 250000.0F}) {
        SampleGeometry g{};
        g.f_op_hz = f;
        EXPECT_EQ(g.validate(), ConfigStatus::ok) << f;
    }
}

TEST(Units, ValidateOdrDivider) {
    for (const unsigned raw : {0U, 1U, 3U, 5U, 6U, 7U, 9U, 16U, 255U}) {
        SampleGeometry g{};
        g.odr = static_cast<OdrDivider>(raw);
        EXPECT_EQ(g.validate(), ConfigStatus::bad_odr_divider) << raw;
    }
    for (const OdrDivider n : {OdrDivider::div2, OdrDivider::div4, OdrDivider::div8}) {
        SampleGeometry g{};
        g.odr = n;
        EXPECT_EQ(g.validate(), ConfigStatus::ok);
    }
}

TEST(Units, ValidateSpeedOfSound) {
    for (const float c : {nan_f, inf_f, -inf_f, 0.0F, -343.0F, 249.0F, 451.0F, 3.0e8F}) {
        SampleGeometry g{};
        g.speed_of_sound_mps = c;
        EXPECT_EQ(g.validate(), ConfigStatus::bad_speed_of_sound) << c;
    }
    for (const float c : {250.0F, 331.3F, 343.0F, 450.0F}) {
        SampleGeometry g{};
        g.speed_of_sound_mps = c;
        EXPECT_EQ(g.validate(), ConfigStatus::ok) << c;
    }
}

TEST(Units, ValidateChecksFrequencyFirst) {
    SampleGeometry g{};
    g.f_op_hz = nan_f;
    g.odr = static_cast<OdrDivider>(3);
    g.speed_of_sound_mps = nan_f;
    EXPECT_EQ(g.validate(), ConfigStatus::bad_operating_frequency);
    g.f_op_hz = 50000.0F;
    EXPECT_EQ(g.validate(), ConfigStatus::bad_odr_divider);
    g.odr = OdrDivider::div4;
    EXPECT_EQ(g.validate(), ConfigStatus::bad_speed_of_sound);
}

TEST(Units, ConstexprUse) {
    constexpr SampleGeometry g{};
    static_assert(g.validate() == ConfigStatus::ok);
    static_assert(g.delay_samples() == 4.0F);
    static_assert(g.distance_m(4.0F) == 0.0F);
    static_assert(g.metres_per_sample() > 0.0137F && g.metres_per_sample() < 0.0138F);
    EXPECT_TRUE(true);
}

TEST(Status, EveryCodeHasText) {
    using batdeck::FrameStatus;
    for (const FrameStatus s :
         {FrameStatus::ok, FrameStatus::wrong_length, FrameStatus::all_zero, FrameStatus::saturated,
          FrameStatus::non_finite, FrameStatus::missing}) {
        EXPECT_STRNE(batdeck::to_string(s), "unknown");
    }
    for (const ConfigStatus s :
         {ConfigStatus::ok, ConfigStatus::bad_operating_frequency, ConfigStatus::bad_odr_divider,
          ConfigStatus::bad_speed_of_sound, ConfigStatus::bad_threshold,
          ConfigStatus::bad_distance_band, ConfigStatus::bad_speed_limit, ConfigStatus::bad_timing,
          ConfigStatus::bad_mask}) {
        EXPECT_STRNE(batdeck::to_string(s), "unknown");
    }
    EXPECT_STREQ(batdeck::to_string(FrameStatus::ok), "ok");
    EXPECT_STREQ(batdeck::to_string(static_cast<FrameStatus>(200)), "unknown");
    EXPECT_STREQ(batdeck::to_string(static_cast<ConfigStatus>(200)), "unknown");
}

TEST(Detection, DefaultAndRejected) {
    constexpr batdeck::Detection d{};
    static_assert(d.valid() && !d.has_target());
    const auto r = batdeck::Detection::rejected(batdeck::FrameStatus::all_zero);
    EXPECT_FALSE(r.valid());
    EXPECT_FALSE(r.has_target());
    EXPECT_FALSE(r.target);
    EXPECT_EQ(r.status, batdeck::FrameStatus::all_zero);
    batdeck::Detection t{};
    t.target = true;
    EXPECT_TRUE(t.has_target());
    t.status = batdeck::FrameStatus::saturated;
    EXPECT_FALSE(t.has_target()) << "a rejected frame never reports a target";
}

}  // namespace
