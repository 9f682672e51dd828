// SPDX-License-Identifier: Apache-2.0
// RecordingReader: the three formats behind one run-time choice (what batdeck-replay uses).

#include <batdeck/hal/measurement.hpp>
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "batdeck/host/formats.hpp"
#include "host/format_test_support.hpp"

namespace {

using batdeck::IqSample;
using batdeck::host::Frame;
using batdeck::host::ParseErrorKind;
using batdeck::host::RecordingFormat;
using batdeck::host::RecordingReader;
using batdeck::host::SampleKind;

TEST(RecordingReader, FormatNames) {
    RecordingFormat f{};
    ASSERT_TRUE(batdeck::host::recording_format_from("amp", f));
    EXPECT_EQ(f, RecordingFormat::amplitude_csv);
    ASSERT_TRUE(batdeck::host::recording_format_from("iq", f));
    EXPECT_EQ(f, RecordingFormat::iq_csv);
    ASSERT_TRUE(batdeck::host::recording_format_from("log", f));
    EXPECT_EQ(f, RecordingFormat::batdeck_log);
    EXPECT_FALSE(batdeck::host::recording_format_from("csv", f));
    EXPECT_EQ(f, RecordingFormat::batdeck_log);  // untouched
    for (const RecordingFormat g :
         {RecordingFormat::amplitude_csv, RecordingFormat::iq_csv, RecordingFormat::batdeck_log}) {
        RecordingFormat back{};
        ASSERT_TRUE(batdeck::host::recording_format_from(batdeck::host::to_string(g), back));
        EXPECT_EQ(back, g);
    }
    SampleKind k{};
    EXPECT_TRUE(batdeck::host::sample_kind_from("iq", k));
    EXPECT_EQ(k, SampleKind::iq);
    EXPECT_FALSE(batdeck::host::sample_kind_from("IQ", k));
    EXPECT_STREQ(batdeck::to_string(SampleKind::amplitude), "amp");
    EXPECT_STREQ(batdeck::to_string(SampleKind::iq), "iq");
    // One type for recordings and the sensor configuration: the two cannot disagree.
    static_assert(std::is_same_v<SampleKind, batdeck::hal::SampleFormat>);
}

TEST(RecordingReader, AmplitudeCsv) {
    std::istringstream in("1,2\n3,4\n");
    RecordingReader r(in, "a.csv", RecordingFormat::amplitude_csv, 2);
    EXPECT_EQ(r.format(), RecordingFormat::amplitude_csv);
    EXPECT_EQ(r.kind(), SampleKind::amplitude);
    EXPECT_EQ(r.samples(), 2U);
    EXPECT_EQ(r.log_header(), nullptr);
    EXPECT_EQ(r.name(), "a.csv");
    const auto res = batdeck_test::drain(r);
    ASSERT_FALSE(res.error);
    ASSERT_EQ(res.frames.size(), 2U);
    EXPECT_EQ(res.frames[1].amplitudes, (std::vector<std::uint16_t>{3, 4}));
    EXPECT_EQ(r.frames_read(), 2U);
}

TEST(RecordingReader, IqCsv) {
    std::istringstream in("1,2,3,4\n");
    RecordingReader r(in, "q.csv", RecordingFormat::iq_csv, 2);
    EXPECT_EQ(r.kind(), SampleKind::iq);
    const auto res = batdeck_test::drain(r);
    ASSERT_FALSE(res.error);
    ASSERT_EQ(res.frames.size(), 1U);
    EXPECT_EQ(res.frames[0].iq, (std::vector<IqSample>{{1, 2}, {3, 4}}));
}

TEST(RecordingReader, LogCarriesItsOwnSettings) {
    std::istringstream in("# batdeck-log 1\n# f_op_hz: 51000\n# odr_div: 2\n# samples: 1\n"
                          "# period_s: 0.05\n# kind: iq\n0.5,7,-7\n");
    RecordingReader r(in, "x.log", RecordingFormat::batdeck_log, 340);  // 340 is ignored
    EXPECT_EQ(r.format(), RecordingFormat::batdeck_log);
    EXPECT_EQ(r.kind(), SampleKind::iq);
    EXPECT_EQ(r.samples(), 1U);
    ASSERT_NE(r.log_header(), nullptr);
    EXPECT_EQ(r.log_header()->f_op_hz, 51000.0);
    EXPECT_EQ(r.log_header()->period_s, 0.05);
    const auto res = batdeck_test::drain(r);
    ASSERT_FALSE(res.error) << res.error->message();
    ASSERT_EQ(res.frames.size(), 1U);
    EXPECT_EQ(res.frames[0].t_s, 0.5);
    EXPECT_EQ(res.frames[0].iq, (std::vector<IqSample>{{7, -7}}));
}

TEST(RecordingReader, ErrorsPassThrough) {
    std::istringstream in("# batdeck-log 1\n");
    RecordingReader r(in, "x.log", RecordingFormat::batdeck_log, 340);
    EXPECT_EQ(r.log_header(), nullptr);
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->message(), "x.log:1:1: missing required header key 'f_op_hz'");

    for (const RecordingFormat f :
         {RecordingFormat::amplitude_csv, RecordingFormat::iq_csv, RecordingFormat::batdeck_log}) {
        auto missing = RecordingReader::open("/nonexistent/batdeck.rec", f, 340);
        Frame frame;
        EXPECT_FALSE(missing.next(frame));
        ASSERT_TRUE(missing.error());
        EXPECT_EQ(missing.error()->kind, ParseErrorKind::cannot_open);
        EXPECT_EQ(missing.format(), f);
    }
}

// A recording without a measurement has nothing to analyse: the reader refuses it (kind empty),
// once for batdeck-replay and Python (each refused it on its own, the frame-by-frame Python
// reader not at all). A log's header without rows, a CSV of comments, an empty stream.
TEST(RecordingReader, RefusesARecordingWithoutMeasurement) {
    const char* log = "# batdeck-log 1\n# f_op_hz: 50000\n# odr_div: 4\n# samples: 2\n"
                      "# period_s: 0.03\n# kind: amp\n";
    struct Case {
        const char* text;
        RecordingFormat format;
    };
    for (const Case c : {Case{log, RecordingFormat::batdeck_log},
                         Case{"# a comment\n\n", RecordingFormat::amplitude_csv},
                         Case{"", RecordingFormat::iq_csv}}) {
        std::istringstream in(c.text);
        RecordingReader r(in, "e.rec", c.format, 2);
        ASSERT_FALSE(r.error());
        Frame frame;
        EXPECT_FALSE(r.next(frame));
        ASSERT_TRUE(r.error());
        EXPECT_EQ(r.error()->kind, ParseErrorKind::empty);
        EXPECT_EQ(r.error()->message(), "e.rec: no measurement in the input (empty recording)");
        EXPECT_STREQ(batdeck::host::to_string(r.error()->kind), "empty");
        EXPECT_FALSE(r.next(frame));  // sticky
        EXPECT_EQ(r.frames_read(), 0U);
    }
    // one measurement is a recording: the end after it is no error
    std::istringstream one("1,2\n");
    RecordingReader r(one, "a.csv", RecordingFormat::amplitude_csv, 2);
    EXPECT_EQ(batdeck_test::drain(r).frames.size(), 1U);
    EXPECT_FALSE(r.error());
}

TEST(RecordingReader, OpensEachFormatFromDisk) {
    const auto dir = std::filesystem::temp_directory_path() / "batdeck_recording_reader_test";
    std::filesystem::create_directories(dir);
    {
        std::ofstream(dir / "a.csv") << "1,2\n";
        std::ofstream(dir / "q.csv") << "1,2,3,4\n";
        std::ofstream log(dir / "x.log");
        batdeck::host::LogHeader h;
        h.samples = 2;
        batdeck::host::BatdeckLogWriter w(log, h);
        const std::vector<std::uint16_t> row{9, 8};
        ASSERT_EQ(w.write(0.25, row), batdeck::host::WriteStatus::ok);
    }
    auto a = RecordingReader::open(dir / "a.csv", RecordingFormat::amplitude_csv, 2);
    auto q = RecordingReader::open(dir / "q.csv", RecordingFormat::iq_csv, 2);
    auto x = RecordingReader::open(dir / "x.log", RecordingFormat::batdeck_log, 340);
    // readers are movable: the log's first row, read with the header, survives the move
    RecordingReader moved = std::move(x);
    EXPECT_EQ(batdeck_test::drain(a).frames.size(), 1U);
    EXPECT_EQ(batdeck_test::drain(q).frames.size(), 1U);
    const auto res = batdeck_test::drain(moved);
    ASSERT_FALSE(res.error) << res.error->message();
    ASSERT_EQ(res.frames.size(), 1U);
    EXPECT_EQ(res.frames[0].amplitudes, (std::vector<std::uint16_t>{9, 8}));
    EXPECT_EQ(res.frames[0].t_s, 0.25);
    std::filesystem::remove_all(dir);
}

}  // namespace
