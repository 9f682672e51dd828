// SPDX-License-Identifier: Apache-2.0
// The ground truth beside a CSV recording (FILE.truth.csv, what batdeck-sim record --csv writes):
// TruthCsvReader on its own, and RecordingReader giving it frame by frame.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <string>

#include "batdeck/host/formats.hpp"

namespace {

namespace fs = std::filesystem;
using batdeck::host::Frame;
using batdeck::host::LogTruth;
using batdeck::host::ParseErrorKind;
using batdeck::host::RecordingFormat;
using batdeck::host::RecordingReader;
using batdeck::host::TruthCsvReader;

constexpr const char* header =
    "frame,t_s,echo_present,distance_m,peak_index,first_index,last_index,peak_lsb,saturated,"
    "obstacle,material\n";

TEST(TruthCsv, PathBesideTheCsv) {
    EXPECT_EQ(batdeck::host::truth_csv_path("d/wall.csv"), fs::path("d/wall.truth.csv"));
    EXPECT_EQ(batdeck::host::truth_csv_path("wall"), fs::path("wall.truth.csv"));
}

TEST(TruthCsv, ReadsRowsByColumnNameInFrameOrder) {
    std::istringstream in(std::string(header) +
                          "0,0,1,2.0003,149,143,156,5512,0,concrete wall,concrete\n"
                          "# a comment\n"
                          "2,0.4,0,,,,,0,0,,\n"
                          "3,0.6,1,1.5,110,104,117,4000,0,\"glass, door \"\"A\"\"\",glass\n");
    TruthCsvReader r(in, "t.truth.csv");
    ASSERT_FALSE(r.error());
    const std::optional<LogTruth> t0 = r.at(0);
    ASSERT_TRUE(t0);
    EXPECT_TRUE(t0->echo_present);
    EXPECT_DOUBLE_EQ(t0->distance_m.value(), 2.0003);
    EXPECT_EQ(t0->peak_index, std::optional<std::size_t>(149));
    EXPECT_EQ(t0->first_index, std::optional<std::size_t>(143));
    EXPECT_EQ(t0->last_index, std::optional<std::size_t>(156));
    EXPECT_EQ(t0->obstacle, "concrete wall");
    EXPECT_FALSE(r.at(1));  // no row: no truth
    const std::optional<LogTruth> t2 = r.at(2);
    ASSERT_TRUE(t2);
    EXPECT_FALSE(t2->echo_present);
    EXPECT_FALSE(t2->distance_m || t2->peak_index || t2->first_index || t2->last_index);
    const std::optional<LogTruth> t3 = r.at(3);
    ASSERT_TRUE(t3);
    EXPECT_EQ(t3->obstacle, "glass, door \"A\"");
    EXPECT_EQ(t3->material, "glass");
    EXPECT_TRUE(r.finish(4));
    EXPECT_FALSE(r.error());
}

TEST(TruthCsv, CrlfBlanksAndQuotedNames) {
    std::istringstream in("frame , echo_present,obstacle\r\n 0 ,1 , \" wall, west \" \r\n"
                          "1,0,\"door\"\r\n");
    TruthCsvReader r(in, "t");
    const std::optional<LogTruth> t0 = r.at(0);
    ASSERT_TRUE(t0) << (r.error() ? r.error()->message() : "");
    EXPECT_EQ(t0->obstacle, " wall, west ");  // the quotes keep its blanks
    const std::optional<LogTruth> t1 = r.at(1);
    ASSERT_TRUE(t1) << (r.error() ? r.error()->message() : "");
    EXPECT_EQ(t1->obstacle, "door");
    EXPECT_TRUE(r.finish(2));
    // the writer quotes a name with blanks at its ends, so that it reads back whole
    batdeck::host::TruthCsvRow row;
    row.truth.obstacle = " wall ";
    std::ostringstream out;
    ASSERT_TRUE(batdeck::host::write_truth_csv_header(out));
    ASSERT_TRUE(batdeck::host::write_truth_csv_row(out, row));
    std::istringstream back(out.str());
    TruthCsvReader rb(back, "b");
    const std::optional<LogTruth> tb = rb.at(0);
    ASSERT_TRUE(tb);
    EXPECT_EQ(tb->obstacle, " wall ");
}

TEST(TruthCsv, OnlyFrameAndEchoPresentAreRequired) {
    std::istringstream in("echo_present,frame,extra\n1,0,x\n0,1,y\n");
    TruthCsvReader r(in, "t");
    ASSERT_TRUE(r.at(0));
    EXPECT_TRUE(r.at(0) == std::nullopt);  // asked again: already given
    ASSERT_TRUE(r.at(1));
    EXPECT_TRUE(r.finish(2));
}

TEST(TruthCsv, CountsInWords) {
    // a recording of one frame is "1 frame" (it said "the recording's 1 frames")
    std::istringstream in("frame,echo_present\n5,1\n");
    TruthCsvReader r(in, "t.truth.csv");
    (void)r.at(0);
    EXPECT_FALSE(r.finish(1));
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->reason, "frame 5 outside the recording's 1 frame");
    EXPECT_EQ(batdeck::host::counted(0, "value"), "0 values");
    EXPECT_EQ(batdeck::host::counted(1, "I/Q pair"), "1 I/Q pair");
    EXPECT_EQ(batdeck::host::counted(2, "frame"), "2 frames");
}

struct BadTruth {
    const char* text;
    std::size_t frames;  // of the recording
    ParseErrorKind kind;
    std::size_t line;
    const char* reason;  // part of the message
};

class TruthCsvRefuses : public ::testing::TestWithParam<BadTruth> {};

TEST_P(TruthCsvRefuses, WithItsLineAndReason) {
    const BadTruth& b = GetParam();
    std::istringstream in(b.text);
    TruthCsvReader r(in, "t.truth.csv");
    for (std::size_t k = 0; k < b.frames && !r.error(); ++k) { (void)r.at(k); }
    EXPECT_FALSE(r.finish(b.frames));
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->kind, b.kind) << r.error()->message();
    EXPECT_EQ(r.error()->line, b.line) << r.error()->message();
    EXPECT_NE(r.error()->message().find(b.reason), std::string::npos) << r.error()->message();
    EXPECT_FALSE(r.at(b.frames));  // sticky: nothing after an error
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, TruthCsvRefuses,
    ::testing::Values(BadTruth{"", 1, ParseErrorKind::bad_header, 0, "expected a header line"},
                      BadTruth{"a,b\n0,1\n", 1, ParseErrorKind::bad_header, 1, "no 'frame' column"},
                      BadTruth{"frame,echo_present\n0,2\n", 1, ParseErrorKind::not_a_number, 2,
                               "echo_present: expected 0 or 1"},
                      BadTruth{"frame,echo_present\n1,1\n0,1\n", 2, ParseErrorKind::out_of_range, 3,
                               "rows must come in frame order"},
                      BadTruth{"frame,echo_present\n5,1\n", 3, ParseErrorKind::out_of_range, 2,
                               "frame 5 outside the recording's 3 frames"},
                      // the row right after the last frame: refused, and not given afterwards
                      // (fuzzing found it)
                      BadTruth{"frame,echo_present\n5,1\n", 5, ParseErrorKind::out_of_range, 2,
                               "frame 5 outside the recording's 5 frames"},
                      BadTruth{"frame,echo_present\n0,1,9\n", 1, ParseErrorKind::wrong_count, 2,
                               "expected 2 fields"},
                      BadTruth{"frame,echo_present,distance_m\n0,1,-1\n", 1,
                               ParseErrorKind::not_a_number, 2, "distance_m: expected a distance"},
                      BadTruth{"frame,echo_present,distance_m\n0,1,nan\n", 1,
                               ParseErrorKind::not_a_number, 2, "distance_m"},
                      BadTruth{"frame,echo_present,peak_index\n0,1,5000\n", 1,
                               ParseErrorKind::out_of_range, 2,
                               "peak_index: expected an integer 0..4096"},
                      BadTruth{"frame,echo_present,obstacle\n0,1,\"open\n", 1,
                               ParseErrorKind::not_a_number, 2, "quoted field does not end"},
                      BadTruth{"frame,echo_present\n,1\n", 1, ParseErrorKind::not_a_number, 2,
                               "frame: expected the frame's number"},
                      BadTruth{"frame,echo_present\n0,1", 1, ParseErrorKind::truncated_line, 2,
                               "no final newline"}));

class TruthBesideCsv : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("batdeck_truth_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::create_directories(dir_);
        std::ofstream(dir_ / "wall.csv") << "1,2,3\n4,5,6\n7,8,9\n";
    }
    void TearDown() override { fs::remove_all(dir_); }
    void truth(const std::string& text) const {
        std::ofstream(dir_ / "wall.truth.csv", std::ios::binary) << text;
    }
    [[nodiscard]] RecordingReader open() const {
        return RecordingReader::open(dir_ / "wall.csv", RecordingFormat::amplitude_csv, 3);
    }
    fs::path dir_;
};

TEST_F(TruthBesideCsv, NoTruthFileNoTruth) {
    RecordingReader r = open();
    EXPECT_FALSE(r.has_truth());
    Frame f;
    while (r.next(f)) { EXPECT_FALSE(r.truth()); }
    EXPECT_FALSE(r.error());
    EXPECT_EQ(r.frames_read(), 3U);
}

TEST_F(TruthBesideCsv, EachFrameGetsItsRow) {
    truth(std::string(header) + "0,0,1,2.0,149,143,156,5680,0,wall,concrete\n" +
          "2,0.4,0,,,,,0,0,,\n");
    RecordingReader r = open();
    EXPECT_TRUE(r.has_truth());
    EXPECT_EQ(fs::path(r.truth_file()), dir_ / "wall.truth.csv");
    Frame f;
    ASSERT_TRUE(r.next(f));
    ASSERT_TRUE(r.truth());
    EXPECT_EQ(r.truth()->obstacle, "wall");
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.truth());
    ASSERT_TRUE(r.next(f));
    ASSERT_TRUE(r.truth());
    EXPECT_FALSE(r.truth()->echo_present);
    EXPECT_FALSE(r.next(f));
    EXPECT_FALSE(r.truth());
    EXPECT_FALSE(r.error());
}

TEST_F(TruthBesideCsv, ABadTruthFileStopsTheRecordingWithItsError) {
    truth("frame,echo_present\n0,1\n1,x\n");
    RecordingReader r = open();
    Frame f;
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.next(f));
    EXPECT_EQ(r.frames_read(), 1U);  // frame 1, whose truth row is bad, was not returned
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->line, 3U);
    EXPECT_NE(r.error()->message().find("wall.truth.csv:3:3: echo_present"), std::string::npos)
        << r.error()->message();
    EXPECT_FALSE(r.next(f));  // sticky
    EXPECT_EQ(r.frames_read(), 1U);
}

TEST_F(TruthBesideCsv, TruthForAFrameTheRecordingLacksIsAnError) {
    truth("frame,echo_present\n0,1\n9,1\n");
    RecordingReader r = open();
    Frame f;
    while (r.next(f)) {}
    ASSERT_TRUE(r.error());
    EXPECT_NE(r.error()->message().find("frame 9 outside the recording's 3 frames"),
              std::string::npos)
        << r.error()->message();
}

TEST(TruthCsv, RecordingReaderGivesALogsTruthLinesToo) {
    batdeck::host::LogHeader h;
    h.samples = 3;
    h.truth = true;
    std::ostringstream out;
    batdeck::host::BatdeckLogWriter w(out, h);
    LogTruth a;
    a.echo_present = true;
    a.distance_m = 1.5;
    const std::uint16_t v[3] = {1, 2, 3};
    ASSERT_EQ(w.write(0.0, std::span<const std::uint16_t>(v), a), batdeck::host::WriteStatus::ok);
    ASSERT_EQ(w.write(0.03, std::span<const std::uint16_t>(v)), batdeck::host::WriteStatus::ok);
    std::istringstream in(out.str());
    RecordingReader r(in, "x.log", RecordingFormat::batdeck_log, 3);
    Frame f;
    ASSERT_TRUE(r.next(f)) << (r.error() ? r.error()->message() : "");
    EXPECT_TRUE(r.has_truth());
    ASSERT_TRUE(r.truth());
    EXPECT_DOUBLE_EQ(r.truth()->distance_m.value(), 1.5);
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.truth());
}

}  // namespace

namespace {

batdeck::Detection detection_at(std::uint16_t index) {
    batdeck::Detection d;
    d.target = true;
    d.index = index;
    return d;
}

TEST(TruthScore, CountsFirstDetectionsAgainstTheEchoSpan) {
    using batdeck::host::TruthScore;
    LogTruth echo;
    echo.echo_present = true;
    echo.first_index = 143;
    echo.last_index = 156;
    LogTruth faded = echo;  // the echo's place is known, but it faded out
    faded.echo_present = false;
    TruthScore s;
    s.add(echo, detection_at(135));          // 8 samples before the span: on the echo
    s.add(echo, detection_at(134));          // 9 before: ahead (a false alarm)
    s.add(echo, detection_at(164));          // 8 after: on the echo
    s.add(echo, detection_at(165));          // behind
    s.add(echo, batdeck::Detection{});       // nothing: missed
    s.add(faded, detection_at(150));         // a detection without an echo
    s.add(faded, detection_at(20));          // ... ahead of where the echo would be
    s.add(std::nullopt, detection_at(150));  // no truth: not counted
    // no echo in range (a flight's open space): nothing to be ahead of, as docs/tools.md says
    LogTruth nothing;
    nothing.echo_present = false;
    s.add(nothing, detection_at(20));  // a detection without an echo, not "ahead"
    EXPECT_EQ(s.frames, 8U);
    EXPECT_EQ(s.with_echo, 5U);
    EXPECT_EQ(s.on_echo, 2U);
    EXPECT_EQ(s.ahead, 2U);
    EXPECT_EQ(s.behind, 1U);
    EXPECT_EQ(s.missed, 1U);
    EXPECT_EQ(s.without_echo, 3U);
    EXPECT_EQ(s.detected_without_echo, 3U);
    EXPECT_DOUBLE_EQ(s.detection_rate(), 0.4);
    EXPECT_DOUBLE_EQ(s.false_alarm_rate(), 2.0 / 8.0);
    std::size_t listed = 0;
    for (const auto& f : TruthScore::fields) { listed += s.*f.member; }
    EXPECT_EQ(listed, 8U + 5U + 2U + 1U + 1U + 2U + 3U + 3U);  // every count, once
    EXPECT_EQ(TruthScore{}.detection_rate(), 0.0);
}

}  // namespace

namespace {

TEST(TruthCsv, WriterRowsReadBack) {
    using batdeck::host::TruthCsvRow;
    TruthCsvRow a;
    a.frame = 0;
    a.t_s = 0.0;
    a.truth.echo_present = true;
    a.truth.distance_m = 2.00031;
    a.truth.peak_index = 149;
    a.truth.first_index = 143;
    a.truth.last_index = 156;
    a.truth.obstacle = "glass, door \"A\"";
    a.truth.material = "glass";
    a.peak_lsb = 5512.4;
    TruthCsvRow b;  // nothing known but the frame
    b.frame = 3;
    b.t_s = 0.625;
    std::ostringstream out;
    ASSERT_TRUE(batdeck::host::write_truth_csv_header(out));
    ASSERT_TRUE(batdeck::host::write_truth_csv_row(out, a));
    ASSERT_TRUE(batdeck::host::write_truth_csv_row(out, b));
    EXPECT_EQ(out.str(),
              std::string(header) +
                  "0,0.000000,1,2.0003,149,143,156,5512,0,\"glass, door \"\"A\"\"\",glass\n"
                  "3,0.625000,0,,,,,0,0,,\n");
    std::istringstream in(out.str());
    TruthCsvReader r(in, "back.truth.csv");
    const std::optional<LogTruth> ta = r.at(0);
    ASSERT_TRUE(ta);
    EXPECT_EQ(ta->obstacle, a.truth.obstacle);
    EXPECT_DOUBLE_EQ(ta->distance_m.value(), 2.0003);  // 0.1 mm
    EXPECT_EQ(ta->last_index, a.truth.last_index);
    EXPECT_FALSE(r.at(1) || r.at(2));
    const std::optional<LogTruth> tb = r.at(3);
    ASSERT_TRUE(tb);
    EXPECT_EQ(*tb, b.truth);
    EXPECT_TRUE(r.finish(4));
}

// Times print with 6 decimals (1 us), not the shortest round trip of a double (0.36363599999999996
// for frame 1 at 2.75 Hz); an unknown time (NaN) is an empty field.
TEST(TruthCsv, WriterTimesHaveSixDecimals) {
    batdeck::host::TruthCsvRow a;
    a.frame = 1;
    a.t_s = 0.36363599999999996;
    batdeck::host::TruthCsvRow b;
    b.frame = 2;
    b.t_s = std::nan("");
    std::ostringstream out;
    ASSERT_TRUE(batdeck::host::write_truth_csv_row(out, a));
    ASSERT_TRUE(batdeck::host::write_truth_csv_row(out, b));
    EXPECT_EQ(out.str(), "1,0.363636,0,,,,,0,0,,\n2,,0,,,,,0,0,,\n");
}

// A row the reader would refuse is not written: a t_s of 1e300 did not fit the writer's number
// buffer, and to_chars' failure appended the buffer's 64 uninitialised bytes to the file.
TEST(TruthCsv, WriterRefusesRowsTheReaderWouldRefuse) {
    using batdeck::host::truth_csv_row_problem;
    using batdeck::host::TruthCsvRow;
    TruthCsvRow good;
    good.frame = 1;
    good.t_s = 0.5;
    EXPECT_EQ(truth_csv_row_problem(good), "");
    TruthCsvRow huge = good;
    huge.t_s = 1e300;
    std::ostringstream out;
    EXPECT_FALSE(batdeck::host::write_truth_csv_row(out, huge));
    EXPECT_EQ(out.str(), "");  // nothing written
    EXPECT_EQ(truth_csv_row_problem(huge), "t_s 1e+300 is not within 0 .. 1e9 s");
    TruthCsvRow negative = good;
    negative.t_s = -0.1;
    EXPECT_EQ(truth_csv_row_problem(negative), "t_s -0.1 is not within 0 .. 1e9 s");
    TruthCsvRow far = good;
    far.truth.distance_m = std::numeric_limits<double>::infinity();
    EXPECT_EQ(truth_csv_row_problem(far), "distance_m inf is not within 0 .. 1e6 m");
    TruthCsvRow peak = good;
    peak.peak_lsb = 1e300;  // written with 0 decimals: 301 digits
    EXPECT_FALSE(batdeck::host::write_truth_csv_row(out, peak));
    EXPECT_EQ(out.str(), "");
    TruthCsvRow half = good;
    half.truth.first_index = 143;
    EXPECT_EQ(truth_csv_row_problem(half),
              "first_index 143 without a last_index: an echo's span needs both ends");
    good.t_s = std::nan("");  // no time: fine, an empty field
    EXPECT_TRUE(batdeck::host::write_truth_csv_row(out, good));
    EXPECT_EQ(out.str(), "1,,0,,,,,0,0,,\n");
}

// Half a span places no echo: every frame would score as "without an echo", silently (a
// header without last_index read as a recording without echoes). Refused at the end it has.
TEST(TruthCsv, RefusesHalfASpan) {
    std::istringstream first_only("frame,echo_present,first_index\n0,1,143\n");
    TruthCsvReader r(first_only, "half.truth.csv");
    EXPECT_FALSE(r.at(0));
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->message(),
              "half.truth.csv:2:5: first_index 143 without a last_index: an echo's span needs "
              "both ends");
    std::istringstream last_empty(std::string(header) +
                                  "0,0,1,2.0,149,,156,5512,0,wall,concrete\n");
    TruthCsvReader e(last_empty, "half.truth.csv");
    EXPECT_FALSE(e.at(0));
    ASSERT_TRUE(e.error());
    EXPECT_EQ(e.error()->message(),
              "half.truth.csv:2:16: last_index 156 without a first_index: an echo's span needs "
              "both ends");
    std::istringstream none(std::string(header) + "0,0,0,,,,,0,0,,\n");  // no span: fine
    TruthCsvReader n(none, "none.truth.csv");
    EXPECT_TRUE(n.at(0));
    EXPECT_FALSE(n.error());
}

// A span whose first sample lies after its last would score any detection near it "on the
// echo": the reader refuses it where the span starts.
TEST(TruthCsv, RefusesASpanThatEndsBeforeItStarts) {
    std::istringstream in(std::string(header) + "0,0,1,2.0,149,156,143,5512,0,wall,concrete\n");
    TruthCsvReader r(in, "span.truth.csv");
    EXPECT_FALSE(r.at(0));
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->kind, ParseErrorKind::out_of_range);
    EXPECT_EQ(r.error()->message(),
              "span.truth.csv:2:15: first_index 156 after last_index 143: an echo's span must not "
              "end before it starts");
}

// The t_s column gives each row's time (a CSV's frames have none of their own); a time earlier
// than the previous row's is refused, as a batdeck log refuses it.
TEST(TruthCsv, TimesAreReadAndMustNotRunBack) {
    std::istringstream in(std::string(header) + "0,0.000000,0,,,,,0,0,,\n2,0.416667,0,,,,,0,0,,\n"
                                                "3,,0,,,,,0,0,,\n4,0.2,0,,,,,0,0,,\n");
    TruthCsvReader r(in, "t.truth.csv");
    EXPECT_TRUE(r.has_times());
    ASSERT_TRUE(r.at(0));
    EXPECT_EQ(r.time_s(), 0.0);
    EXPECT_FALSE(r.at(1));
    EXPECT_FALSE(r.time_s());  // no row, no time
    ASSERT_TRUE(r.at(2));
    EXPECT_DOUBLE_EQ(r.time_s().value(), 0.416667);
    ASSERT_TRUE(r.at(3));
    EXPECT_FALSE(r.time_s());  // an empty field
    EXPECT_FALSE(r.at(4));
    ASSERT_TRUE(r.error());
    EXPECT_EQ(r.error()->message(),
              "t.truth.csv:5:3: t_s 0.2 is earlier than the previous row's 0.416667");
    std::istringstream without("frame,echo_present\n0,1\n");
    TruthCsvReader w(without, "w.truth.csv");
    EXPECT_FALSE(w.has_times());
}

// RecordingReader gives a CSV's frames the times of their truth rows.
TEST(TruthCsv, RecordingReaderTimesACsvFromItsTruth) {
    const fs::path dir = fs::path(::testing::TempDir()) / "batdeck_truth_times";
    fs::create_directories(dir);
    std::ofstream(dir / "r.csv") << "1,2\n3,4\n5,6\n";
    std::ofstream(dir / "r.truth.csv") << header << "0,0.000000,0,,,,,0,0,,\n"
                                       << "1,0.208333,0,,,,,0,0,,\n";
    RecordingReader r = RecordingReader::open(dir / "r.csv", RecordingFormat::amplitude_csv, 2);
    EXPECT_TRUE(r.truth_times());
    Frame f;
    ASSERT_TRUE(r.next(f));
    EXPECT_EQ(f.t_s, 0.0);
    ASSERT_TRUE(r.next(f));
    EXPECT_DOUBLE_EQ(f.t_s.value(), 0.208333);
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(f.t_s);  // no truth row: no time
    EXPECT_FALSE(r.next(f));
    EXPECT_FALSE(r.error());
}

}  // namespace
