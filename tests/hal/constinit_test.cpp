// SPDX-License-Identifier: Apache-2.0
// Pipelines, controller and loops at namespace scope need no global constructor: each is
// `constinit` here (a compile error otherwise), as the Crazyflie app declares them.

#include <batdeck/batdeck.hpp>
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>

namespace {

using batdeck::IqSample;
using batdeck::hal::MeasurementConfig;
using batdeck::hal::PortStatus;
using batdeck::hal::ReadResult;

// The smallest port with a constexpr constructor: a flat echo at sample 100.
class ConstPort {
public:
    constexpr ConstPort() noexcept = default;
    PortStatus configure(const MeasurementConfig& c) noexcept {
        samples_ = c.samples;
        return PortStatus::ok;
    }
    PortStatus trigger() noexcept {
        now_us_ += 30'000;
        return PortStatus::ok;
    }
    PortStatus wait_ready(std::uint32_t) noexcept { return PortStatus::ok; }
    ReadResult read(std::span<IqSample> frame) noexcept {
        for (std::size_t i = 0; i < frame.size(); ++i) {
            frame[i] = i >= 100 && i < 110 ? IqSample{12000, 9000} : IqSample{300, 400};
        }
        return {PortStatus::ok, samples_, now_us_};
    }
    [[nodiscard]] float operating_frequency_hz() const noexcept { return 50000.0F; }
    [[nodiscard]] std::uint64_t now_us() const noexcept { return now_us_; }

private:
    std::uint64_t now_us_ = 0;
    std::uint16_t samples_ = 0;
};

using Loop = batdeck::hal::SensingLoop<ConstPort, batdeck::reference_pipeline>;
using Channel = batdeck::hal::SensorChannel<ConstPort, batdeck::reference_pipeline>;

constinit batdeck::reference_pipeline pipeline;
constinit batdeck::reference_float_pipeline float_pipeline;
constinit batdeck::EchoPipeline<340, 3, 20, 3, batdeck::ExactMagnitude> box_pipeline;
constinit batdeck::adaptive_pipeline adaptive;
constinit batdeck::adaptive_static_pipeline adaptive_static;
constinit batdeck::control::OaController controller{7};
constinit ConstPort port;
constinit std::array<IqSample, 340> buffer{};
constinit Loop loop{port, pipeline, controller, buffer};

constinit ConstPort port_b;
constinit batdeck::reference_pipeline pipeline_b;
constinit batdeck::reference_pipeline pipeline_c;
constinit batdeck::control::OaController multi_controller{8};
constinit std::array<IqSample, 340> buffer_b{};
constinit std::array<IqSample, 340> buffer_c{};
constinit batdeck::hal::MultiSensorLoop<Channel, 2> multi{
    {Channel{port_b, pipeline_b, buffer_b}, Channel{port_b, pipeline_c, buffer_c}},
    multi_controller};

static_assert(batdeck::EchoDetector<batdeck::reference_pipeline>);
static_assert(batdeck::EchoDetector<batdeck::reference_float_pipeline>);
static_assert(batdeck::EchoDetector<batdeck::adaptive_pipeline>);

TEST(Constinit, ObjectsStartInTheirConstructedState) {
    EXPECT_EQ(pipeline.settings().threshold, batdeck::paper_threshold);
    EXPECT_EQ(float_pipeline.settings().threshold, batdeck::paper_threshold);
    EXPECT_EQ(box_pipeline.shape().kf, 3U);
    EXPECT_FALSE(adaptive.calibrated());
    EXPECT_EQ(adaptive.adaptive_settings().level_spreads,
              batdeck::AdaptiveSettings{}.level_spreads);
    EXPECT_EQ(adaptive_static.threshold(100), batdeck::paper_threshold);
    EXPECT_EQ(controller.mode(), batdeck::control::OaMode::failsafe);
    EXPECT_FALSE(loop.configured());
    EXPECT_FALSE(multi.configured());
}

TEST(Constinit, TheLoopsRun) {
    ASSERT_TRUE(loop.start(MeasurementConfig{}).ok());
    batdeck::hal::LoopStep s;
    for (int k = 0; k < 3; ++k) { s = loop.step(); }
    ASSERT_TRUE(s.detection.has_target());
    EXPECT_EQ(s.detection.index, 100U);
    EXPECT_GT(s.setpoint.forward_mps, 0.0F);

    ASSERT_TRUE(multi.start(MeasurementConfig{}).ok());
    const batdeck::hal::MultiLoopStep<2> m = multi.step();
    EXPECT_TRUE(m.fresh());
    EXPECT_EQ(m.sensors[1].detection.index, 100U);
}

}  // namespace
