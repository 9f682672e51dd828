// SPDX-License-Identifier: Apache-2.0
// The golden vectors on the host: recomputing every frame (reference, adaptive and amplitude
// sequences)
// gives the committed outputs bit for bit (the bare-metal image batdeck_m4_golden checks the same on an emulated STM32F405), and the
// committed file is exactly what the generator produces from the current code.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include "golden/golden_generator.hpp"
#include "golden/golden_run.hpp"
#include "golden/golden_vectors.hpp"

namespace {

using namespace batdeck::golden;

std::string describe(const DetectionBits& d) {
    std::ostringstream s;
    s << "{status " << unsigned{d.status} << ", target " << unsigned{d.target} << ", index "
      << d.index << std::hex << ", refined 0x" << d.refined_index << ", distance 0x" << d.distance_m
      << ", amplitude 0x" << d.amplitude << "}";
    return s.str();
}

std::string describe(const SetpointBits& p) {
    std::ostringstream s;
    s << std::hex << "{forward 0x" << p.forward_mps << ", lateral 0x" << p.lateral_mps << ", yaw 0x"
      << p.yaw_rate_dps << std::dec << ", hold " << unsigned{p.hold_height} << ", mode "
      << unsigned{p.mode} << "}";
    return s.str();
}

TEST(Golden, SequenceCoversTheEdgeCases) {
    bool rejected[6] = {};
    unsigned targets = 0;
    unsigned faults = 0;
    for (std::uint32_t k = 0; k < frame_count; ++k) {
        rejected[expected[k].detection.status] = true;
        targets += expected[k].detection.target;
        faults += inputs[k].port_fault != 0 ? 1U : 0U;
    }
    EXPECT_TRUE(rejected[0]);
    EXPECT_TRUE(rejected[1]) << "a wrong-length frame";
    EXPECT_TRUE(rejected[2]) << "an all-zero frame";
    EXPECT_TRUE(rejected[3]) << "a saturated frame";
    EXPECT_GE(targets, 30U);
    EXPECT_GE(faults, 5U);
}

TEST(Golden, HostRecomputesEveryOutputBitForBit) {
    GoldenRunner runner;
    ASSERT_TRUE(runner.started());
    for (std::uint32_t k = 0; k < frame_count; ++k) {
        const FrameResult r = runner.step(frames[k], inputs[k]);
        const Expected& e = expected[k];
        EXPECT_EQ(r.outputs.detection, e.detection)
            << "frame " << k << ": got " << describe(r.outputs.detection) << ", committed "
            << describe(e.detection);
        EXPECT_EQ(r.outputs.setpoint, e.setpoint)
            << "frame " << k << ": got " << describe(r.outputs.setpoint) << ", committed "
            << describe(e.setpoint);
        EXPECT_EQ(r.outputs.loop, e.loop)
            << "frame " << k << ": loop step differs (port " << unsigned{r.outputs.loop.port}
            << " vs " << unsigned{e.loop.port} << ", detection "
            << describe(r.outputs.loop.detection) << " vs " << describe(e.loop.detection)
            << ", setpoint " << describe(r.outputs.loop.setpoint) << " vs "
            << describe(e.loop.setpoint) << ")";
        EXPECT_TRUE(r.portable_agrees) << "frame " << k << ": process_portable() differs";
        EXPECT_TRUE(r.unaligned_agrees) << "frame " << k << ": a 2-byte aligned frame differs";
    }
}

TEST(Golden, AdaptiveSequenceCoversCalibrationAndTheEdgeCases) {
    bool rejected[6] = {};
    unsigned calibrated = 0;
    unsigned inside_old_mask = 0;  // detections before sample 20 once calibrated
    unsigned targets = 0;
    unsigned resets = 0;
    unsigned actions[5] = {};
    for (std::uint32_t k = 0; k < adaptive_frame_count; ++k) {
        const AdaptiveExpected& e = adaptive_expected[k];
        rejected[e.detection.status] = true;
        calibrated += e.calibrated;
        targets += e.detection.target;
        inside_old_mask += e.calibrated != 0 && e.detection.target != 0 && e.detection.index < 20;
        resets += adaptive_inputs[k].reset;
        ++actions[adaptive_inputs[k].action];
    }
    EXPECT_TRUE(rejected[0] && rejected[1] && rejected[2] && rejected[3]);
    EXPECT_GE(calibrated, 60U);
    EXPECT_GE(adaptive_frame_count - calibrated, 6U + 3U)  // template frames + after the reset
        << "the start-up and the frames after the reset must be in the sequence";
    EXPECT_GE(inside_old_mask, 3U);
    EXPECT_GE(targets, 30U);
    EXPECT_GE(resets, 1U);
    for (const unsigned a : actions) { EXPECT_GE(a, 1U); }
}

TEST(Golden, AdaptiveHostRecomputesEveryOutputBitForBit) {
    AdaptiveGoldenRunner runner;
    for (std::uint32_t k = 0; k < adaptive_frame_count; ++k) {
        const AdaptiveFrameResult r = runner.step(adaptive_frames[k], adaptive_inputs[k]);
        const AdaptiveExpected& e = adaptive_expected[k];
        EXPECT_EQ(r.outputs.detection, e.detection)
            << "adaptive frame " << k << ": got " << describe(r.outputs.detection) << ", committed "
            << describe(e.detection);
        EXPECT_EQ(r.outputs.setpoint, e.setpoint)
            << "adaptive frame " << k << ": got " << describe(r.outputs.setpoint) << ", committed "
            << describe(e.setpoint);
        EXPECT_EQ(r.outputs.state_hash, e.state_hash) << "adaptive frame " << k << ": state";
        EXPECT_EQ(r.outputs.calibrated, e.calibrated) << "adaptive frame " << k;
        EXPECT_EQ(r.outputs.mask, e.mask) << "adaptive frame " << k;
        EXPECT_EQ(r.outputs.ringdown_end, e.ringdown_end) << "adaptive frame " << k;
        EXPECT_TRUE(r.portable_agrees) << "adaptive frame " << k << ": process_portable() differs";
        EXPECT_TRUE(r.unaligned_agrees)
            << "adaptive frame " << k << ": a 2-byte aligned frame differs";
    }
}

TEST(Golden, AmplitudeSequenceCoversTheRealSensorCases) {
    bool rejected[6] = {};
    unsigned targets = 0;
    unsigned resets = 0;
    unsigned walls = 0;
    unsigned on_the_wall = 0;  // first detection within 12 samples of the generated echo
    unsigned floors[7] = {};   // frames per floor in thousands of LSB
    unsigned saturated = 0;
    for (std::uint32_t k = 0; k < amplitude_frame_count; ++k) {
        const AmplitudeExpected& e = amplitude_expected[k];
        const AmplitudeInput& in = amplitude_inputs[k];
        rejected[e.reference.status] = true;
        targets += e.reference.target;
        resets += in.reset;
        if (in.echo_index >= 0 && in.kind == 0) {
            ++walls;
            const int d = int{e.reference.index} - in.echo_index;
            on_the_wall += e.reference.target != 0 && d >= -2 && d <= 12 ? 1U : 0U;
        }
        ++floors[in.floor_lsb / 1000 < 7 ? in.floor_lsb / 1000 : 6];
        bool full = true;
        for (const std::uint16_t a : amplitude_frames[k]) { full = full && a >= 46340; }
        saturated += full ? 1U : 0U;
    }
    EXPECT_TRUE(rejected[0] && rejected[1] && rejected[2]);
    EXPECT_GE(targets, 40U);
    EXPECT_GE(resets, 2U);
    EXPECT_GE(walls, 60U) << "obstacles in view";
    EXPECT_GE(on_the_wall, 10U) << "some first detections on the wall itself";
    EXPECT_LT(on_the_wall, walls) << "and some ahead of it (ringdown tail, noise): the real case";
    for (const unsigned f : {2U, 3U, 4U, 5U}) { EXPECT_GE(floors[f], 4U) << "floor " << f << "k"; }
    EXPECT_GE(saturated, 2U);
}

TEST(Golden, AmplitudeHostRecomputesEveryOutputBitForBit) {
    AmplitudeGoldenRunner runner;
    for (std::uint32_t k = 0; k < amplitude_frame_count; ++k) {
        const AmplitudeFrameResult r = runner.step(amplitude_frames[k], amplitude_inputs[k]);
        const AmplitudeExpected& e = amplitude_expected[k];
        EXPECT_EQ(r.outputs.reference, e.reference)
            << "amplitude frame " << k << ": got " << describe(r.outputs.reference)
            << ", committed " << describe(e.reference);
        EXPECT_EQ(r.outputs.setpoint, e.setpoint)
            << "amplitude frame " << k << ": got " << describe(r.outputs.setpoint) << ", committed "
            << describe(e.setpoint);
        EXPECT_EQ(r.outputs.reference_state, e.reference_state) << "amplitude frame " << k;
        EXPECT_EQ(r.outputs.adaptive, e.adaptive)
            << "amplitude frame " << k << ": adaptive got " << describe(r.outputs.adaptive)
            << ", committed " << describe(e.adaptive);
        EXPECT_EQ(r.outputs.adaptive_state, e.adaptive_state) << "amplitude frame " << k;
        EXPECT_TRUE(r.portable_agrees) << "amplitude frame " << k << ": process_portable() differs";
        EXPECT_TRUE(r.unaligned_agrees)
            << "amplitude frame " << k << ": a 2-byte aligned frame differs";
    }
}

TEST(Golden, CommittedFileIsCurrent) {
    const std::string path = std::string(BATDECK_TEST_SOURCE_DIR) + "/golden/golden_vectors.hpp";
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in.good()) << "cannot read " << path;
    const std::string committed((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
    const GoldenSequence seq = make_sequence();
    EXPECT_TRUE(seq.kernels_agree);
    const std::string now = render_header(seq);
    // Not EXPECT_EQ on the strings: a 230 kB diff helps nobody.
    EXPECT_TRUE(committed == now)
        << path << " is stale (" << committed.size() << " bytes committed, " << now.size()
        << " generated): regenerate it with\n  cmake --build --preset dev --target "
           "batdeck_golden_regenerate\nand review the diff (a changed output is a behaviour "
           "change on the drone too).";
}

}  // namespace
