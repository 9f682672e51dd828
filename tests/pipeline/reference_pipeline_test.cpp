// SPDX-License-Identifier: Apache-2.0
// batdeck::reference_pipeline, the paper's chain (sqrtf magnitude, K_f = 1, K_s = 3, ringdown
// 20, threshold 6000, 340 samples at N = 4, 16-bit state), on synthetic frames.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "batdeck/batdeck.hpp"
#include "support/iq.hpp"

namespace {

using batdeck::ConfigStatus;
using batdeck::Detection;
using batdeck::FrameStatus;
using batdeck::IqSample;
using batdeck::PipelineSettings;
using batdeck::reference_pipeline;

constexpr std::size_t n_samples = 340;
using Frame = std::array<IqSample, n_samples>;

constexpr double pi = 3.14159265358979323846;

using batdeck_test::polar;

/// Motor-noise floor around 1700 LSB (1400 .. 2000, random phase) after a ringdown of
/// ~30000 LSB in the first 20 samples.
Frame noise_frame(std::mt19937& rng, double floor_lsb = 1700.0, double spread = 300.0) {
    std::uniform_real_distribution<double> mag(floor_lsb - spread, floor_lsb + spread);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * pi);
    Frame f{};
    for (std::size_t k = 0; k < n_samples; ++k) {
        f[k] = k < 20 ? polar(30000.0 - 1000.0 * static_cast<double>(k), phase(rng))
                      : polar(mag(rng), phase(rng));
    }
    return f;
}

/// A flat frame: every sample (q, i) = (m, 0), exact magnitude m.
Frame flat_frame(std::int16_t m) {
    Frame f{};
    for (auto& s : f) { s = IqSample{m, 0}; }
    return f;
}

/// Echo: samples k .. k+width-1 at magnitude `m`, the rising edge at k.
void add_echo(Frame& f, std::size_t k, double m, std::size_t width, std::mt19937& rng) {
    std::uniform_real_distribution<double> phase(0.0, 2.0 * pi);
    for (std::size_t j = k; j < k + width && j < n_samples; ++j) { f[j] = polar(m, phase(rng)); }
}

std::vector<float> filtered_snapshot(const reference_pipeline& p) {
    std::vector<float> v(n_samples);
    for (std::size_t k = 0; k < n_samples; ++k) { v[k] = p.filtered(k); }
    return v;
}

void expect_same_detection(const Detection& a, const Detection& b) {
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.target, b.target);
    EXPECT_EQ(a.index, b.index);
    EXPECT_EQ(a.refined_index, b.refined_index);
    EXPECT_EQ(a.distance_m, b.distance_m);
    EXPECT_EQ(a.amplitude, b.amplitude);
}

/// The IQ path of process() runs the SIMD kernel on x86; process_portable() is the loop the
/// M4 runs. Every behaviour below must hold on both.
enum class Path { kernel, portable };

void PrintTo(Path p, std::ostream* os) {
    *os << (p == Path::kernel ? "process" : "process_portable");
}

class ReferencePipelineOnBothPaths : public ::testing::TestWithParam<Path> {
protected:
    Detection run(reference_pipeline& p, std::span<const IqSample> f) const {
        return GetParam() == Path::portable ? p.process_portable(f) : p.process(f);
    }
};

INSTANTIATE_TEST_SUITE_P(Paths, ReferencePipelineOnBothPaths,
                         ::testing::Values(Path::kernel, Path::portable),
                         [](const ::testing::TestParamInfo<Path>& param) {
                             return param.param == Path::kernel ? std::string("process")
                                                                : std::string("process_portable");
                         });

TEST(ReferencePipeline, StateFitsIn700Bytes) {
    static_assert(sizeof(reference_pipeline) <= 700,
                  "issue 2: the reference pipeline's state is <= 700 bytes");
    std::printf("sizeof(reference_pipeline) = %zu bytes\n", sizeof(reference_pipeline));
    EXPECT_LE(sizeof(reference_pipeline), 700U);
    // at least the 320 tracked samples of 16-bit state
    EXPECT_GE(sizeof(reference_pipeline), 320U * 2U);
}

TEST(ReferencePipeline, IsThePapersChain) {
    static_assert(reference_pipeline::samples == 340);
    static_assert(reference_pipeline::ringdown == 20);
    static_assert(reference_pipeline::slow_time_length == 3);
    static_assert(reference_pipeline::fast_time_length == 1);
    static_assert(reference_pipeline::tracked == 320);
    static_assert(std::is_same_v<reference_pipeline::value_type, batdeck::Mag16>);
    static_assert(std::is_same_v<reference_pipeline::magnitude_type, batdeck::SqrtfMagnitude>);
    const reference_pipeline p;
    EXPECT_EQ(p.settings().threshold, 6000.0F);
    EXPECT_EQ(p.settings().geometry.f_op_hz, 50000.0F);
    EXPECT_EQ(p.settings().geometry.odr, batdeck::OdrDivider::div4);
    EXPECT_EQ(p.settings().geometry.speed_of_sound_mps, 343.0F);
    EXPECT_TRUE(p.settings().geometry.cic_correction);
    EXPECT_FALSE(p.settings().refine);
    EXPECT_EQ(reference_pipeline::full_scale, 32767.5F);
}

TEST_P(ReferencePipelineOnBothPaths, EchoAtKnownIndex) {
    std::mt19937 rng(1);
    for (const std::size_t k : {20U, 21U, 27U, 50U, 146U, 150U, 200U, 300U, 339U}) {
        reference_pipeline p;
        Frame f = noise_frame(rng);
        add_echo(f, k, 9000.0, 6, rng);
        const Detection d = run(p, f);
        ASSERT_EQ(d.status, FrameStatus::ok) << k;
        ASSERT_TRUE(d.has_target()) << k;
        EXPECT_EQ(d.index, k);
        const batdeck::SampleGeometry g{};
        EXPECT_EQ(d.distance_m, g.distance_m(static_cast<float>(k)));
        EXPECT_NEAR(static_cast<double>(d.distance_m), (static_cast<double>(k) - 4.0) * 0.01372,
                    1e-5);
        // first frame seeds the EMA: the filtered value is the magnitude, in half-LSB steps
        EXPECT_NEAR(static_cast<double>(d.amplitude), 9000.0, 1.0);
        EXPECT_EQ(d.amplitude, p.filtered(k));
        EXPECT_EQ(d.amplitude,
                  batdeck::from_mag16(batdeck::to_mag16(batdeck::SqrtfMagnitude{}(f[k]))));
    }
}

TEST_P(ReferencePipelineOnBothPaths, WallAtTwoMetres) {
    // The design notes: a wall at 2.00 m peaks near sample 150 at N = 4 (146 after the CIC delay).
    std::mt19937 rng(2);
    reference_pipeline p;
    const batdeck::SampleGeometry g{};
    const auto k = static_cast<std::size_t>(std::lround(g.index_at(2.0F)));
    EXPECT_EQ(k, 150U);
    Frame f = noise_frame(rng);
    add_echo(f, k, 12000.0, 8, rng);
    const Detection d = run(p, f);
    ASSERT_TRUE(d.has_target());
    EXPECT_EQ(d.index, 150);
    EXPECT_NEAR(static_cast<double>(d.distance_m), 2.0, 0.014);  // within one sample
}

TEST_P(ReferencePipelineOnBothPaths, NothingInsideTheRingdownMaskIsDetected) {
    std::mt19937 rng(3);
    for (std::size_t k = 0; k < 20; ++k) {
        reference_pipeline p;
        for (int frame = 0; frame < 10; ++frame) {
            Frame f = noise_frame(rng);
            add_echo(f, k, 32767.0, 20 - k, rng);  // echo ends at sample 19
            const Detection d = run(p, f);
            ASSERT_EQ(d.status, FrameStatus::ok);
            EXPECT_FALSE(d.target) << "echo at " << k << ", frame " << frame;
            EXPECT_EQ(p.filtered(k), 0.0F) << "no state inside the mask";
        }
    }
    // An echo at 19 and one at 25: the one after the mask is reported.
    reference_pipeline p;
    Frame f = noise_frame(rng);
    add_echo(f, 15, 20000.0, 5, rng);
    add_echo(f, 25, 20000.0, 5, rng);
    const Detection d = run(p, f);
    ASSERT_TRUE(d.has_target());
    EXPECT_EQ(d.index, 25);
}

TEST_P(ReferencePipelineOnBothPaths, NoTargetWhenNothingCrosses) {
    std::mt19937 rng(4);
    reference_pipeline p;
    for (int frame = 0; frame < 50; ++frame) {
        const Detection d = run(p, noise_frame(rng, 1700.0, 1500.0));  // up to 3200 LSB
        ASSERT_EQ(d.status, FrameStatus::ok);
        EXPECT_TRUE(d.valid());
        EXPECT_FALSE(d.target);
        EXPECT_FALSE(d.has_target());
    }
    for (std::size_t k = 20; k < n_samples; ++k) { EXPECT_LE(p.filtered(k), 6000.0F); }
    // exactly at the threshold is not above it
    reference_pipeline q;
    const Detection d = run(q, flat_frame(6000));
    EXPECT_EQ(d.status, FrameStatus::ok);
    EXPECT_FALSE(d.target);
    // seeded at 12000 half steps; 6001 LSB = 12002 steps: 12000 + round(2/3) = 12001 = 6000.5 LSB
    const Detection e = run(q, flat_frame(6001));
    EXPECT_EQ(q.filtered(100), 6000.5F);
    EXPECT_TRUE(e.has_target());
    EXPECT_EQ(e.index, 20);
}

TEST(ReferencePipeline, ThresholdSemanticsInHalfSteps) {
    // filtered > threshold, with the filtered value in half-LSB steps: 6000.5 > 6000, and
    // with a threshold of 6000.3, 6000.5 is above and 6000.0 is not.
    reference_pipeline p;
    PipelineSettings s{};
    s.threshold = 6000.3F;
    ASSERT_EQ(p.configure(s), ConfigStatus::ok);
    Frame f = flat_frame(1700);
    f[100] = IqSample{6000, 0};
    EXPECT_FALSE(p.process(f).target);
    p.reset();
    std::array<float, n_samples> mags{};
    mags.fill(1700.0F);
    mags[100] = 6000.5F;
    const Detection d = p.process(mags);
    ASSERT_TRUE(d.has_target());
    EXPECT_EQ(d.index, 100);
    EXPECT_EQ(d.amplitude, 6000.5F);
}

TEST_P(ReferencePipelineOnBothPaths, AllZeroFrameIsRejectedAndLeavesTheState) {
    std::mt19937 rng(5);
    reference_pipeline p;
    reference_pipeline twin;
    Frame f = noise_frame(rng);
    add_echo(f, 100, 9000.0, 5, rng);
    (void)run(p, f);
    (void)run(twin, f);
    const auto before = filtered_snapshot(p);
    const Frame zero{};
    const Detection d = run(p, zero);
    EXPECT_EQ(d.status, FrameStatus::all_zero);
    EXPECT_FALSE(d.valid());
    EXPECT_FALSE(d.has_target());
    EXPECT_EQ(filtered_snapshot(p), before);
    // the next frame is filtered exactly as if the zero frame never came
    const Frame next = noise_frame(rng);
    expect_same_detection(run(p, next), run(twin, next));
    EXPECT_EQ(filtered_snapshot(p), filtered_snapshot(twin));

    // also as the very first frame: it must not seed the filter with zeros
    reference_pipeline fresh;
    EXPECT_EQ(run(fresh, zero).status, FrameStatus::all_zero);
    Frame echo = flat_frame(1700);
    echo[60] = IqSample{9000, 0};
    const Detection e = run(fresh, echo);
    ASSERT_TRUE(e.has_target()) << "seeded by the first real frame, not by the zero frame";
    EXPECT_EQ(e.index, 60);
}

TEST_P(ReferencePipelineOnBothPaths, SaturatedFrameIsRejectedAndLeavesTheState) {
    std::mt19937 rng(6);
    reference_pipeline p;
    reference_pipeline twin;
    const Frame first = noise_frame(rng);
    (void)run(p, first);
    (void)run(twin, first);
    const auto before = filtered_snapshot(p);
    const std::array<IqSample, 6> clipped{
        {{32767, 0}, {-32768, 5}, {0, -32768}, {-32767, -32767}, {-32768, -32768}, {123, 32767}}};
    Frame sat = noise_frame(rng);  // the mask (ringdown) is not clipped
    std::uniform_int_distribution<std::size_t> pick(0, clipped.size() - 1);
    for (std::size_t k = 20; k < n_samples; ++k) { sat[k] = clipped[pick(rng)]; }
    const Detection d = run(p, sat);
    EXPECT_EQ(d.status, FrameStatus::saturated);
    EXPECT_FALSE(d.has_target());
    EXPECT_EQ(filtered_snapshot(p), before);
    EXPECT_EQ(p.process_portable(sat).status, FrameStatus::saturated);
    EXPECT_EQ(filtered_snapshot(p), before);
    const Frame next = noise_frame(rng);
    expect_same_detection(run(p, next), run(twin, next));
    EXPECT_EQ(filtered_snapshot(p), filtered_snapshot(twin));

    // all (-32768, -32768), mask included
    Frame worst{};
    for (auto& s : worst) { s = IqSample{-32768, -32768}; }
    EXPECT_EQ(run(p, worst).status, FrameStatus::saturated);
}

TEST_P(ReferencePipelineOnBothPaths, PartlyClippedFrameIsProcessed) {
    reference_pipeline p;
    Frame f = flat_frame(1700);
    for (std::size_t k = 120; k < n_samples; ++k) { f[k] = IqSample{32767, -32768}; }
    const Detection d = run(p, f);
    ASSERT_EQ(d.status, FrameStatus::ok);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 120);
    EXPECT_EQ(d.amplitude, 32767.5F) << "saturates at the Mag16 full scale";
    // one unclipped sample after the mask is enough
    Frame g{};
    for (auto& s : g) { s = IqSample{-32768, 0}; }
    g[339] = IqSample{100, 100};
    reference_pipeline q;
    const Detection e = run(q, g);
    ASSERT_EQ(e.status, FrameStatus::ok);
    EXPECT_EQ(e.index, 20);
}

TEST_P(ReferencePipelineOnBothPaths, MostNegativeSamplesDoNotBreakAnything) {
    std::mt19937 rng(7);
    reference_pipeline p;
    Frame f = noise_frame(rng);
    for (const std::size_t k : {20U, 77U, 203U, 339U}) { f[k] = IqSample{-32768, -32768}; }
    Detection d = run(p, f);
    ASSERT_EQ(d.status, FrameStatus::ok);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 20);
    EXPECT_EQ(p.filtered(20), 32767.5F);
    EXPECT_EQ(p.filtered(77), 32767.5F);
    EXPECT_EQ(p.filtered(339), 32767.5F);
    EXPECT_LT(p.filtered(21), 6000.0F);
    // a second frame of noise: 65535 + round((x - 65535) / 3) stays in range
    d = run(p, noise_frame(rng));
    ASSERT_EQ(d.status, FrameStatus::ok);
    EXPECT_GT(p.filtered(20), 20000.0F);
    EXPECT_LT(p.filtered(20), 25000.0F);
}

TEST(ReferencePipeline, WrongLengthIsRejectedOnEveryInput) {
    std::mt19937 rng(8);
    reference_pipeline p;
    (void)p.process(noise_frame(rng));
    const auto before = filtered_snapshot(p);
    for (const std::size_t n : {0U, 1U, 339U, 341U, 680U}) {
        std::vector<IqSample> iq(n, IqSample{9000, 9000});
        std::vector<std::uint16_t> amp(n, 9000);
        std::vector<float> mag(n, 9000.0F);
        EXPECT_EQ(p.process(std::span<const IqSample>(iq)).status, FrameStatus::wrong_length) << n;
        EXPECT_EQ(p.process_portable(std::span<const IqSample>(iq)).status,
                  FrameStatus::wrong_length)
            << n;
        EXPECT_EQ(p.process(std::span<const std::uint16_t>(amp)).status, FrameStatus::wrong_length)
            << n;
        EXPECT_EQ(p.process(std::span<const float>(mag)).status, FrameStatus::wrong_length) << n;
    }
    EXPECT_EQ(filtered_snapshot(p), before);
}

TEST(ReferencePipeline, NonFiniteFloatInputIsRejectedAndLeavesTheState) {
    std::mt19937 rng(9);
    reference_pipeline p;
    reference_pipeline twin;
    const Frame first = noise_frame(rng);
    (void)p.process(first);
    (void)twin.process(first);
    const auto before = filtered_snapshot(p);
    for (const float bad :
         {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
          -std::numeric_limits<float>::infinity(), -1.0F, -1.0e-30F,
          std::numeric_limits<float>::signaling_NaN()}) {
        for (const std::size_t at : {0U, 19U, 20U, 339U}) {
            std::vector<float> m(n_samples, 1700.0F);
            m[100] = 9000.0F;
            m[at] = bad;
            const Detection d = p.process(std::span<const float>(m));
            EXPECT_EQ(d.status, FrameStatus::non_finite) << bad << " at " << at;
            EXPECT_FALSE(d.has_target());
        }
    }
    EXPECT_EQ(filtered_snapshot(p), before);
    const std::vector<float> zeros(n_samples, 0.0F);
    EXPECT_EQ(p.process(std::span<const float>(zeros)).status, FrameStatus::all_zero);
    EXPECT_EQ(filtered_snapshot(p), before);
    const Frame next = noise_frame(rng);
    expect_same_detection(p.process(next), twin.process(next));
}

TEST(ReferencePipeline, FloatMagnitudeInputMatchesIqInput) {
    // The same frame as I/Q and as the float magnitudes SqrtfMagnitude makes of it.
    std::mt19937 rng(10);
    reference_pipeline from_iq;
    reference_pipeline from_mag;
    for (int frame = 0; frame < 30; ++frame) {
        Frame f = noise_frame(rng);
        if (frame % 3 != 0) {
            add_echo(f, 40 + static_cast<std::size_t>(frame) * 7, 9000.0, 10, rng);
        }
        std::vector<float> m(n_samples);
        for (std::size_t k = 0; k < n_samples; ++k) { m[k] = batdeck::SqrtfMagnitude{}(f[k]); }
        expect_same_detection(from_iq.process(f), from_mag.process(std::span<const float>(m)));
        ASSERT_EQ(filtered_snapshot(from_iq), filtered_snapshot(from_mag)) << frame;
    }
}

TEST(ReferencePipeline, AmplitudeInput) {
    // On-sensor amplitudes (uint16 LSB per sample, CH_OUTPUT_AMP).
    reference_pipeline p;
    std::array<std::uint16_t, n_samples> a{};
    a.fill(1700);
    for (std::size_t k = 0; k < 20; ++k) { a[k] = 30000; }
    for (std::size_t k = 180; k < 190; ++k) { a[k] = 9000; }
    Detection d = p.process(a);
    ASSERT_EQ(d.status, FrameStatus::ok);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 180);
    EXPECT_EQ(d.amplitude, 9000.0F);
    EXPECT_EQ(d.distance_m, batdeck::SampleGeometry{}.distance_m(180.0F));
    EXPECT_EQ(p.filtered(181), 9000.0F);
    EXPECT_EQ(p.filtered(100), 1700.0F);
    // second frame, echo gone: 9000 + round((1700 - 9000) / 3) = 9000 - 2433.33 = 6566.67 -> 6566.5
    a.fill(1700);
    d = p.process(a);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 180);
    EXPECT_EQ(p.filtered(180), 6566.5F);
    // amplitudes above the Mag16 full scale saturate
    reference_pipeline q;
    a[50] = 65535;
    a[60] = 32768;
    (void)q.process(a);
    EXPECT_EQ(q.filtered(50), 32767.5F);
    EXPECT_EQ(q.filtered(60), 32767.5F);
    // all zero
    const std::array<std::uint16_t, n_samples> zero{};
    EXPECT_EQ(q.process(zero).status, FrameStatus::all_zero);
}

// A bus read stuck high delivers 0xFFFF words: every pipeline rejects the frame as saturated
// (an obstacle at the mask's edge otherwise, and a filter pulled up for frames after it).
template <class Pipeline>
void expect_stuck_high_frame_rejected(bool portable) {
    Pipeline clean;
    Pipeline hit;
    alignas(4) std::array<std::uint16_t, n_samples> a{};
    alignas(4) std::array<std::uint16_t, n_samples> stuck{};
    stuck.fill(65535);
    // clipped after the sensor's blanking (samples 0-13 stay low): saturated as an I/Q frame
    // clipped after the mask is
    alignas(4) std::array<std::uint16_t, n_samples> clipped = stuck;
    for (std::size_t k = 0; k < 14; ++k) { clipped[k] = 800; }
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> noise(1500, 4500);
    for (int frame = 0; frame < 30; ++frame) {
        for (std::size_t k = 0; k < n_samples; ++k) {
            a[k] = static_cast<std::uint16_t>(k < 14 ? 700 : noise(rng));
            if (k >= 150 && k < 162) { a[k] = 12000; }
        }
        const auto run = [portable](Pipeline& p, std::span<const std::uint16_t> f) {
            if constexpr (requires { p.process_portable(f); }) {
                if (portable) { return p.process_portable(f); }
            }
            return p.process(f);
        };
        if (frame == 15 || frame == 22) {
            const Detection d = run(hit, frame == 15 ? stuck : clipped);
            EXPECT_EQ(d.status, FrameStatus::saturated) << "frame " << frame;
            EXPECT_FALSE(d.has_target());
        }
        const Detection want = run(clean, a);
        const Detection got = run(hit, a);
        ASSERT_EQ(got.status, want.status) << "frame " << frame;
        EXPECT_EQ(got.target, want.target) << "frame " << frame;
        EXPECT_EQ(got.index, want.index) << "frame " << frame;
        EXPECT_EQ(got.amplitude, want.amplitude) << "frame " << frame;
    }
}

TEST(ReferencePipeline, AmplitudeFrameStuckAtFullScaleIsRejectedAndLeavesTheState) {
    expect_stuck_high_frame_rejected<reference_pipeline>(false);
    expect_stuck_high_frame_rejected<reference_pipeline>(true);
    expect_stuck_high_frame_rejected<batdeck::adaptive_pipeline>(false);
    expect_stuck_high_frame_rejected<batdeck::adaptive_pipeline>(true);
}

TEST_P(ReferencePipelineOnBothPaths, SlowTimeEmaAcrossFrames) {
    // K_s = 3 on a flat 1700 LSB floor (3400 half steps) with a 7000 LSB echo (14000 steps).
    // Real-valued: after n echo frames y = 7000 - 5300 (2/3)^n: 3466.7, 4644.4, 5429.6, 5953.1,
    // 6302.1 -> the 5th echo frame is the first above 6000. In Mag16 steps with round-to-nearest:
    // 3400 + 3533 = 6933, + 2356 = 9289, + 1570 = 10859, + 1047 = 11906, + 698 = 12604.
    const Frame floor_frame = flat_frame(1700);
    Frame echo = flat_frame(1700);
    echo[200] = IqSample{7000, 0};

    reference_pipeline spike;
    ASSERT_FALSE(run(spike, floor_frame).target);  // seeds at the floor
    ASSERT_FALSE(run(spike, floor_frame).target);
    const Detection d = run(spike, echo);
    EXPECT_EQ(d.status, FrameStatus::ok);
    EXPECT_FALSE(d.target) << "a single-frame spike of 7000 does not cross 6000 once seeded";
    EXPECT_EQ(spike.filtered(200), 3466.5F);
    EXPECT_FALSE(run(spike, floor_frame).target);

    reference_pipeline persistent;
    ASSERT_FALSE(run(persistent, floor_frame).target);
    const std::array<float, 5> expected{3466.5F, 4644.5F, 5429.5F, 5953.0F, 6302.0F};
    for (std::size_t n = 0; n < expected.size(); ++n) {
        const Detection e = run(persistent, echo);
        EXPECT_EQ(persistent.filtered(200), expected[n]) << "echo frame " << n + 1;
        EXPECT_EQ(e.target, n == 4) << "echo frame " << n + 1;
        if (e.target) {
            EXPECT_EQ(e.index, 200);
            EXPECT_EQ(e.amplitude, 6302.0F);
        }
    }
    // the real-valued recursion agrees on the frame count
    double y = 1700.0;
    int frames = 0;
    while (y <= 6000.0) {
        y = (2.0 * y + 7000.0) / 3.0;
        ++frames;
    }
    EXPECT_EQ(frames, 5);

    // unseeded (or reset): the first frame is taken as is, so the echo shows at once
    persistent.reset();
    EXPECT_TRUE(run(persistent, echo).target);
}

TEST_P(ReferencePipelineOnBothPaths, ConfigureRejectsBadThresholdsAndKeepsTheOldSettings) {
    reference_pipeline p;
    PipelineSettings good{};
    good.threshold = 5000.0F;
    ASSERT_EQ(p.configure(good), ConfigStatus::ok);
    for (const float t : {0.0F, -0.0F, -1.0F, -6000.0F, std::numeric_limits<float>::quiet_NaN(),
                          std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity(), 32767.5F, 32768.0F, 40000.0F}) {
        PipelineSettings s{};
        s.threshold = t;
        s.refine = true;
        s.geometry.f_op_hz = 40000.0F;
        EXPECT_EQ(p.configure(s), ConfigStatus::bad_threshold) << t;
        EXPECT_EQ(p.settings().threshold, 5000.0F);
        EXPECT_FALSE(p.settings().refine);
        EXPECT_EQ(p.settings().geometry.f_op_hz, 50000.0F);
    }
    // the old threshold is still the one in use
    Frame f = flat_frame(1700);
    f[100] = IqSample{5500, 0};
    const Detection d = run(p, f);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 100);
    // the largest valid Mag16 threshold and a tiny one
    PipelineSettings s{};
    s.threshold = std::nextafter(32767.5F, 0.0F);
    EXPECT_EQ(p.configure(s), ConfigStatus::ok);
    s.threshold = 0.25F;
    EXPECT_EQ(p.configure(s), ConfigStatus::ok);
    EXPECT_EQ(p.settings().threshold, 0.25F);
}

TEST_P(ReferencePipelineOnBothPaths, ConfigureRejectsBadGeometryAndKeepsTheOldSettings) {
    reference_pipeline p;
    struct Case {
        batdeck::SampleGeometry g;
        ConfigStatus why;
    };
    std::vector<Case> cases;
    batdeck::SampleGeometry g{};
    g.f_op_hz = std::numeric_limits<float>::quiet_NaN();
    cases.push_back({g, ConfigStatus::bad_operating_frequency});
    g = {};
    g.f_op_hz = 10000.0F;
    cases.push_back({g, ConfigStatus::bad_operating_frequency});
    g = {};
    g.odr = static_cast<batdeck::OdrDivider>(3);
    cases.push_back({g, ConfigStatus::bad_odr_divider});
    g = {};
    g.speed_of_sound_mps = 1000.0F;
    cases.push_back({g, ConfigStatus::bad_speed_of_sound});
    g = {};
    g.speed_of_sound_mps = std::numeric_limits<float>::quiet_NaN();
    cases.push_back({g, ConfigStatus::bad_speed_of_sound});
    for (const Case& c : cases) {
        PipelineSettings s{};
        s.geometry = c.g;
        s.threshold = 3000.0F;  // valid, but the whole set is refused
        EXPECT_EQ(p.configure(s), c.why);
        EXPECT_EQ(p.settings().threshold, 6000.0F);
        EXPECT_EQ(p.settings().geometry.f_op_hz, 50000.0F);
        EXPECT_EQ(p.settings().geometry.odr, batdeck::OdrDivider::div4);
        EXPECT_EQ(p.settings().geometry.speed_of_sound_mps, 343.0F);
    }
    Frame f = flat_frame(1700);
    f[100] = IqSample{4000, 0};
    EXPECT_FALSE(run(p, f).target) << "threshold 3000 was not applied";
}

TEST_P(ReferencePipelineOnBothPaths, GeometrySettingsChangeTheDistance) {
    reference_pipeline p;
    PipelineSettings s{};
    s.geometry.odr = batdeck::OdrDivider::div8;
    s.geometry.f_op_hz = 48000.0F;
    s.geometry.cic_correction = false;
    ASSERT_EQ(p.configure(s), ConfigStatus::ok);
    Frame f = flat_frame(1700);
    f[100] = IqSample{9000, 0};
    const Detection d = run(p, f);
    ASSERT_TRUE(d.target);
    EXPECT_NEAR(static_cast<double>(d.distance_m), 100.0 * 343.0 * 8.0 / (2.0 * 48000.0), 1e-5);
}

TEST_P(ReferencePipelineOnBothPaths, RefineUsesTheInterpolatedCrossing) {
    Frame f = flat_frame(1700);
    f[99] = IqSample{5000, 0};
    f[100] = IqSample{8000, 0};
    f[101] = IqSample{9000, 0};
    const batdeck::SampleGeometry g{};

    reference_pipeline plain;
    const Detection a = run(plain, f);
    ASSERT_TRUE(a.target);
    EXPECT_EQ(a.index, 100);
    EXPECT_FLOAT_EQ(a.refined_index, 99.0F + 1.0F / 3.0F);  // (6000 - 5000) / (8000 - 5000)
    EXPECT_EQ(a.distance_m, g.distance_m(100.0F)) << "refine off: distance of the index";

    reference_pipeline refined;
    PipelineSettings s{};
    s.refine = true;
    ASSERT_EQ(refined.configure(s), ConfigStatus::ok);
    const Detection b = run(refined, f);
    ASSERT_TRUE(b.target);
    EXPECT_EQ(b.index, 100);
    EXPECT_FLOAT_EQ(b.refined_index, 99.0F + 1.0F / 3.0F);
    EXPECT_EQ(b.distance_m, g.distance_m(b.refined_index));
    EXPECT_NEAR(static_cast<double>(b.distance_m), (99.0 + 1.0 / 3.0 - 4.0) * 0.01372, 1e-5);
    EXPECT_LT(b.distance_m, a.distance_m);

    // a crossing at the first sample after the mask has no sample before it: the index itself
    Frame g20 = flat_frame(1700);
    g20[20] = IqSample{9000, 0};
    refined.reset();
    const Detection c = run(refined, g20);
    ASSERT_TRUE(c.target);
    EXPECT_EQ(c.index, 20);
    EXPECT_EQ(c.refined_index, 20.0F);
    EXPECT_EQ(c.distance_m, g.distance_m(20.0F));
}

TEST_P(ReferencePipelineOnBothPaths, ResetForgetsTheHistory) {
    reference_pipeline p;
    (void)run(p, flat_frame(1700));
    Frame echo = flat_frame(1700);
    echo[150] = IqSample{7000, 0};
    EXPECT_FALSE(run(p, echo).target);
    p.reset();
    const Detection d = run(p, echo);
    ASSERT_TRUE(d.target);
    EXPECT_EQ(d.index, 150);
    EXPECT_EQ(p.filtered(150), 7000.0F);
}

TEST_P(ReferencePipelineOnBothPaths, FilteredAccessors) {
    reference_pipeline p;
    Frame f = flat_frame(1700);
    f[0] = IqSample{30000, 0};
    (void)run(p, f);
    EXPECT_EQ(p.filtered(0), 0.0F) << "0 inside the mask";
    EXPECT_EQ(p.filtered(19), 0.0F);
    EXPECT_EQ(p.filtered(20), 1700.0F);
    EXPECT_EQ(p.filtered(339), 1700.0F);
    EXPECT_EQ(p.filtered(340), 0.0F) << "0 past the end";
    EXPECT_EQ(p.filtered(100000), 0.0F);
    const auto v = p.tracked_values();
    static_assert(decltype(v)::extent == 320);
    EXPECT_EQ(v[0], 3400);
    EXPECT_EQ(v[319], 3400);
    // filtered_values() covers the whole frame, as in every pipeline: 0 inside the mask.
    const auto all = p.filtered_values();
    ASSERT_EQ(all.size(), 340U);
    EXPECT_EQ(all[0], 0);
    EXPECT_EQ(all[19], 0);
    EXPECT_EQ(all[20], 3400);
    EXPECT_EQ(all[339], 3400);
    EXPECT_EQ(std::distance(all.begin(), all.end()), 340);
}

}  // namespace
