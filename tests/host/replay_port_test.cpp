// SPDX-License-Identifier: Apache-2.0
// host::ReplayPort's clock: a log's timestamps, a CSV's truth-file times, frame index x period
// (to the microsecond with set_period_s) for frames without a time.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "batdeck/control/oa_controller.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/sensing_loop.hpp"
#include "batdeck/host/formats.hpp"
#include "batdeck/host/replay_port.hpp"

namespace {

using batdeck::host::RecordingFormat;
using batdeck::host::RecordingReader;
using batdeck::host::ReplayPort;

batdeck::hal::MeasurementConfig amp_config(std::uint16_t samples, std::uint16_t period_ms) {
    batdeck::hal::MeasurementConfig c;
    c.samples = samples;
    c.period_ms = period_ms;
    c.format = batdeck::hal::SampleFormat::amplitude;
    return c;
}

// The frames' times in microseconds, as the loop sees them (now_us() before each trigger).
std::vector<std::uint64_t> times_us(ReplayPort& port) {
    std::vector<std::uint64_t> t;
    for (;;) {
        const std::uint64_t now = port.now_us();
        if (port.trigger() != batdeck::hal::PortStatus::ok) { break; }
        EXPECT_EQ(now, static_cast<std::uint64_t>(port.frame_time_s() * 1e6 + 0.5));
        t.push_back(now);
    }
    return t;
}

// A CSV of 4.8 Hz frames: the whole milliseconds of MeasurementConfig would make it 208 ms
// (0.8 s off after 1,000 frames); set_period_s keeps 208,333 us.
TEST(ReplayPort, ExactPeriodForACsv) {
    std::istringstream in("1,2\n3,4\n5,6\n");
    RecordingReader reader(in, "a.csv", RecordingFormat::amplitude_csv, 2);
    ReplayPort port(reader);
    port.set_period_s(0.2083333);
    ASSERT_EQ(port.configure(amp_config(2, 208)), batdeck::hal::PortStatus::ok);
    EXPECT_EQ(times_us(port), (std::vector<std::uint64_t>{0, 208333, 416666}));
}

TEST(ReplayPort, ConfiguredPeriodWithoutSetPeriod) {
    std::istringstream in("1,2\n3,4\n");
    RecordingReader reader(in, "a.csv", RecordingFormat::amplitude_csv, 2);
    ReplayPort port(reader);
    port.set_period_s(-1.0);  // ignored
    ASSERT_EQ(port.configure(amp_config(2, 30)), batdeck::hal::PortStatus::ok);
    EXPECT_EQ(times_us(port), (std::vector<std::uint64_t>{0, 30000}));
}

// Truth rows give frames 1 and 2 their times: frame 0 (no row) is at 0, frame 1 keeps the time
// index x period gave it and frame 2 follows its t_s; frame 3 (no row) comes one period after
// frame 2.
TEST(ReplayPort, TruthTimesAndGaps) {
    std::istringstream in("1,2\n3,4\n5,6\n7,8\n");
    RecordingReader reader(in, "a.csv", RecordingFormat::amplitude_csv, 2);
    const std::string dir = ::testing::TempDir();
    std::ofstream(dir + "/port.truth.csv") << "frame,t_s,echo_present\n1,10.0,0\n2,10.5,0\n";
    ASSERT_TRUE(reader.read_truth_csv(dir + "/port.truth.csv"));
    ReplayPort port(reader);
    ASSERT_EQ(port.configure(amp_config(2, 100)), batdeck::hal::PortStatus::ok);
    EXPECT_EQ(times_us(port), (std::vector<std::uint64_t>{0, 100000, 600000, 700000}));
    EXPECT_FALSE(reader.error());
}

}  // namespace

// A log carries its sensor's f_op and ODR divider. The port reports the header's f_op (it used to
// report the configuration's nominal 50 kHz, so a 48 kHz log gave distances 4 % long through
// SensingLoop) and refuses another ODR divider (ODR 8 on an ODR-4 log doubled every distance).
TEST(ReplayPort, ALogsFopAndOdrWinOverTheConfiguration) {
    const std::string log =
        "# batdeck-log 1\n# f_op_hz: 48000\n# odr_div: 4\n# samples: 2\n# period_s: 0.03\n"
        "# kind: amp\n0.000,5,6\n0.030,7,8\n";
    {
        std::istringstream in(log);
        RecordingReader reader(in, "a.log", RecordingFormat::batdeck_log, 0);
        ReplayPort port(reader);
        ASSERT_EQ(port.configure(amp_config(2, 30)), batdeck::hal::PortStatus::ok);
        EXPECT_EQ(port.operating_frequency_hz(), 48000.0F);
    }
    {
        std::istringstream in(log);
        RecordingReader reader(in, "a.log", RecordingFormat::batdeck_log, 0);
        ReplayPort port(reader);
        batdeck::hal::MeasurementConfig c = amp_config(2, 30);
        c.odr = batdeck::OdrDivider::div8;
        EXPECT_EQ(port.configure(c), batdeck::hal::PortStatus::bad_config);
        c.odr = batdeck::OdrDivider::div4;
        EXPECT_EQ(port.configure(c), batdeck::hal::PortStatus::ok);
    }
    {
        // a CSV has no header: the configuration's f_op
        std::istringstream in("1,2\n");
        RecordingReader reader(in, "a.csv", RecordingFormat::amplitude_csv, 2);
        ReplayPort port(reader);
        batdeck::hal::MeasurementConfig c = amp_config(2, 30);
        c.f_op_hz = 45000.0F;
        ASSERT_EQ(port.configure(c), batdeck::hal::PortStatus::ok);
        EXPECT_EQ(port.operating_frequency_hz(), 45000.0F);
    }
}

// Through the README's host loop: the default MeasurementConfig on a 48 kHz log measures with
// the log's f_op, as batdeck-replay does.
TEST(ReplayPort, SensingLoopUsesTheLogsFop) {
    std::string rows;
    for (int k = 0; k < 3; ++k) {
        rows += std::to_string(0.03 * k) + ",100";
        for (int i = 1; i < 340; ++i) { rows += i >= 150 && i < 158 ? ",9000" : ",1200"; }
        rows += "\n";
    }
    const std::string log = "# batdeck-log 1\n# f_op_hz: 48000\n# odr_div: 4\n# samples: 340\n"
                            "# period_s: 0.03\n# kind: amp\n" +
                            rows;
    std::istringstream in(log);
    RecordingReader reader(in, "a.log", RecordingFormat::batdeck_log, 0);
    ReplayPort port(reader);
    batdeck::reference_pipeline pipeline;
    batdeck::control::OaController controller{1};
    std::array<std::uint16_t, 340> buffer{};
    batdeck::hal::SensingLoop<ReplayPort, batdeck::reference_pipeline,
                              batdeck::control::OaController, std::uint16_t>
        loop{port, pipeline, controller, std::span<std::uint16_t>{buffer}};
    batdeck::hal::MeasurementConfig c;
    c.format = batdeck::hal::SampleFormat::amplitude;
    ASSERT_TRUE(loop.start(c).ok());
    EXPECT_EQ(pipeline.settings().geometry.f_op_hz, 48000.0F);
    const batdeck::hal::LoopStep s = loop.step();
    ASSERT_TRUE(s.detection.has_target());
    EXPECT_EQ(s.detection.index, 150U);
    batdeck::SampleGeometry g;
    g.f_op_hz = 48000.0F;
    EXPECT_FLOAT_EQ(s.detection.distance_m, g.distance_m(150.0F));  // 50 kHz: 2.003 m
}
