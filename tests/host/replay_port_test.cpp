// SPDX-License-Identifier: Apache-2.0
// host::ReplayPort's clock: a log's timestamps, a CSV's truth-file times, frame index x period
// (to the microsecond with set_period_s) for frames without a time.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
