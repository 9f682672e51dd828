// SPDX-License-Identifier: Apache-2.0
// process() (SSE2/AVX2 kernel on x86) against process_portable() (the per-sample loop the M4
// runs): identical Detections and identical filter state on thousands of random frames.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <span>
#include <vector>

#include "batdeck/batdeck.hpp"
#include "support/iq.hpp"

namespace {

using batdeck::Detection;
using batdeck::EchoPipeline;
using batdeck::FrameStatus;
using batdeck::IqSample;
using batdeck::Mag16;
using batdeck::PipelineSettings;
using batdeck::SqrtfMagnitude;

constexpr double pi = 3.14159265358979323846;

using batdeck_test::polar;

/// Random frames of every kind: noise floors of random level, echoes of random amplitude and
/// width, corner values (-32768, 32767, 0), sprinkled zero samples, and now and then a frame
/// that is all zero or saturated (rejected by both paths alike).
template <std::size_t N>
std::array<IqSample, N> random_frame(std::mt19937& rng) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::uniform_real_distribution<double> phase(0.0, 2.0 * pi);
    std::array<IqSample, N> f{};
    const double kind = unit(rng);
    if (kind < 0.02) { return f; }  // all zero
    if (kind < 0.04) {
        for (auto& s : f) { s = unit(rng) < 0.5 ? IqSample{-32768, -32768} : IqSample{32767, -5}; }
        return f;
    }
    const double floor_lsb = 100.0 + 8000.0 * unit(rng) * unit(rng);
    const double spread = floor_lsb * unit(rng);
    const double c = unit(rng);
    const double r = c < 0.5 ? 0.0 : c < 0.8 ? 0.1 : 1.0;  // how many odd values this frame has
    for (std::size_t k = 0; k < N; ++k) {
        const double u = unit(rng);
        if (u < 0.01 * r) {
            f[k] = IqSample{-32768, -32768};
        } else if (u < 0.02 * r) {
            f[k] = IqSample{32767, 32767};
        } else if (u < 0.03 * r) {
            f[k] = IqSample{-32768, 32767};
        } else if (u < 0.05 * r) {
            f[k] = IqSample{0, 0};
        } else if (u < 0.06 * r) {
            f[k] = IqSample{static_cast<std::int16_t>(unit(rng) < 0.5 ? 1 : -1), 0};
        } else {
            f[k] = polar(std::max(0.0, floor_lsb + spread * (2.0 * unit(rng) - 1.0)), phase(rng));
        }
    }
    const int echoes = unit(rng) < 0.4 ? 0 : static_cast<int>(unit(rng) * 4.0);
    for (int e = 0; e < echoes; ++e) {
        const auto at = static_cast<std::size_t>(unit(rng) * static_cast<double>(N));
        const auto width = 1 + static_cast<std::size_t>(unit(rng) * 12.0);
        const double m = 2000.0 + 44000.0 * unit(rng);
        for (std::size_t k = at; k < std::min(N, at + width); ++k) { f[k] = polar(m, phase(rng)); }
    }
    return f;
}

::testing::AssertionResult same(const Detection& a, const Detection& b) {
    if (a.status == b.status && a.target == b.target && a.index == b.index &&
        std::memcmp(&a.refined_index, &b.refined_index, sizeof(float)) == 0 &&
        std::memcmp(&a.distance_m, &b.distance_m, sizeof(float)) == 0 &&
        std::memcmp(&a.amplitude, &b.amplitude, sizeof(float)) == 0) {
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure()
           << "status " << static_cast<int>(a.status) << "/" << static_cast<int>(b.status)
           << " target " << a.target << "/" << b.target << " index " << a.index << "/" << b.index
           << " refined " << a.refined_index << "/" << b.refined_index << " distance "
           << a.distance_m << "/" << b.distance_m << " amplitude " << a.amplitude << "/"
           << b.amplitude;
}

template <class Pipeline>
void compare_paths(std::uint32_t seed, int frames) {
    constexpr std::size_t n = Pipeline::samples;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    Pipeline fast;
    Pipeline portable;
    int targets = 0;
    int rejected = 0;
    for (int frame = 0; frame < frames; ++frame) {
        if (frame % 97 == 0) {  // new random settings (threshold, refinement) on both
            PipelineSettings s{};
            s.threshold = static_cast<float>(frame % 2 == 0 ? 6000.0 : 1.0 + 32000.0 * unit(rng));
            s.refine = unit(rng) < 0.5;
            ASSERT_EQ(fast.configure(s), batdeck::ConfigStatus::ok);
            ASSERT_EQ(portable.configure(s), batdeck::ConfigStatus::ok);
        }
        if (frame % 251 == 250) {
            fast.reset();
            portable.reset();
        }
        const auto f = random_frame<n>(rng);
        const Detection a = fast.process(f);
        const Detection b = portable.process_portable(f);
        ASSERT_TRUE(same(a, b)) << "frame " << frame;
        targets += a.has_target() ? 1 : 0;
        rejected += a.valid() ? 0 : 1;
        const auto va = fast.tracked_values();
        const auto vb = portable.tracked_values();
        ASSERT_TRUE(std::equal(va.begin(), va.end(), vb.begin()))
            << "state differs after frame " << frame;
    }
    // the random frames must exercise both outcomes and the rejections
    EXPECT_GT(targets, frames / 10);
    EXPECT_GT(frames - targets - rejected, frames / 10);
    EXPECT_GT(rejected, 0);
}

TEST(PipelineSimd, ReferencePipeline) { compare_paths<batdeck::reference_pipeline>(1, 4000); }

TEST(PipelineSimd, SlowTimeLengths) {
    compare_paths<EchoPipeline<340, 1>>(2, 1000);
    compare_paths<EchoPipeline<340, 2>>(3, 1000);
    compare_paths<EchoPipeline<340>>(4, 1000);
    compare_paths<EchoPipeline<340, 4>>(5, 1000);
    compare_paths<EchoPipeline<340, 5>>(6, 1000);
    compare_paths<EchoPipeline<340, 7>>(7, 1000);
}

TEST(PipelineSimd, TrackedCountsThatAreNotVectorMultiples) {
    // tracked = N - R: 67 (8 * 8 + 3), 13, 1, 333 (with R = 7)
    compare_paths<EchoPipeline<87>>(8, 1500);
    compare_paths<EchoPipeline<33, 5>>(9, 1500);
    compare_paths<EchoPipeline<21, 2>>(10, 1500);
    compare_paths<EchoPipeline<340, 3, 7>>(11, 1000);
    compare_paths<EchoPipeline<1360>>(12, 300);
}

TEST(PipelineSimd, OtherStagesHaveNoKernelAndStillAgree) {
    compare_paths<EchoPipeline<340, 3, 20, 1, batdeck::ExactMagnitude>>(13, 500);
    compare_paths<EchoPipeline<340, 3, 20, 3>>(14, 500);
    compare_paths<EchoPipeline<340, 3, 20, 1, SqrtfMagnitude, float>>(15, 500);
}

TEST(PipelineSimd, CornerFrames) {
    // Every after-mask sample at one corner value (the mask at another), seeded and unseeded.
    const std::array<IqSample, 8> corners{{{-32768, -32768},
                                           {32767, 32767},
                                           {0, 0},
                                           {1, 0},
                                           {-32768, 0},
                                           {0, 32767},
                                           {23170, -23170},
                                           {-32767, 1}}};
    for (const IqSample a : corners) {
        for (const IqSample b : corners) {
            batdeck::reference_pipeline fast;
            batdeck::reference_pipeline portable;
            for (int frame = 0; frame < 3; ++frame) {
                std::array<IqSample, 340> f{};
                for (std::size_t k = 0; k < 340; ++k) {
                    f[k] = k < 20 ? b : ((k + static_cast<std::size_t>(frame)) % 3 == 0 ? b : a);
                }
                ASSERT_TRUE(same(fast.process(f), portable.process_portable(f)));
                const auto va = fast.tracked_values();
                const auto vb = portable.tracked_values();
                ASSERT_TRUE(std::equal(va.begin(), va.end(), vb.begin()));
            }
        }
    }
}

}  // namespace
