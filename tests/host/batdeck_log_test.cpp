// SPDX-License-Identifier: Apache-2.0
// batdeck log: header, rows with timestamps, every refusal with its location, and the
// writer's output read back exactly.

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/core/units.hpp"
#include "batdeck/host/batdeck_log.hpp"
#include "host/format_test_support.hpp"

namespace {

using batdeck::IqSample;
using batdeck::OdrDivider;
using batdeck::host::BatdeckLogReader;
using batdeck::host::BatdeckLogWriter;
using batdeck::host::Frame;
using batdeck::host::LogHeader;
using batdeck::host::ParseErrorKind;
using batdeck::host::SampleKind;
using batdeck::host::WriteStatus;
using batdeck_test::drain;
using batdeck_test::expect_error;
using batdeck_test::ReadResult;

constexpr const char* header3 = "# batdeck-log 1\n"
                                "# f_op_hz: 50000\n"
                                "# odr_div: 4\n"
                                "# samples: 3\n"
                                "# period_s: 0.03\n"
                                "# kind: amp\n";

ReadResult read(const std::string& text) {
    std::istringstream in(text);
    BatdeckLogReader reader(in, "flight.log");
    return drain(reader);
}

/// The reference header with one line replaced (or removed when `with` is empty).
std::string header_with(const std::string& key, const std::string& with) {
    std::istringstream in(header3);
    std::string out;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("# " + key + ":", 0) == 0) {
            if (!with.empty()) { out += with + "\n"; }
        } else {
            out += line + "\n";
        }
    }
    return out;
}

TEST(BatdeckLog, ReadsHeaderAndRows) {
    const std::string text = std::string(header3) + "# sensor: front horn\n"
                                                    "0,1,2,3\n"
                                                    "0.03,4,5,6,\n";
    std::istringstream in(text);
    BatdeckLogReader reader(in, "flight.log");
    ASSERT_TRUE(reader.header_ok());
    ASSERT_FALSE(reader.error());
    const LogHeader& h = reader.header();
    EXPECT_EQ(h.f_op_hz, 50000.0);
    EXPECT_EQ(h.odr, OdrDivider::div4);
    EXPECT_EQ(h.samples, 3U);
    EXPECT_EQ(h.period_s, 0.03);
    EXPECT_EQ(h.kind, SampleKind::amplitude);
    EXPECT_EQ(reader.kind(), SampleKind::amplitude);
    EXPECT_EQ(reader.samples(), 3U);
    ASSERT_EQ(h.extra.size(), 1U);
    EXPECT_EQ(h.extra[0].first, "sensor");
    EXPECT_EQ(h.extra[0].second, "front horn");
    EXPECT_EQ(h.values_per_row(), 3U);
    EXPECT_NEAR(static_cast<double>(h.geometry().metres_per_sample()), 0.01372, 1e-6);

    const ReadResult r = drain(reader);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[0].t_s, 0.0);
    EXPECT_EQ(r.frames[1].t_s, 0.03);
    EXPECT_EQ(r.frames[0].amplitudes, (std::vector<std::uint16_t>{1, 2, 3}));
    EXPECT_EQ(r.frames[1].amplitudes, (std::vector<std::uint16_t>{4, 5, 6}));
    EXPECT_EQ(r.frames[0].line, 8U);
    EXPECT_EQ(r.frames[1].line, 9U);
    EXPECT_EQ(r.frames[1].index, 1U);
}

TEST(BatdeckLog, IqRowsCrlfCommentsAndRepeatedTimestamps) {
    const std::string text = "\xEF\xBB\xBF#batdeck-log   1  \r\n"
                             "# recorded on the bench (a comment: no key before the colon)\r\n"
                             "\r\n"
                             "#kind:iq\r\n"
                             "# samples : 2\r\n"
                             "#  period_s:  3e-2 \r\n"
                             "# odr_div: 8\r\n"
                             "# f_op_hz: 48213.5\r\n"
                             "1.5, 1,-2, 3,-4\r\n"
                             "# stale frame follows\r\n"
                             "\r\n"
                             "1.5,5,6,7,8\r\n"
                             "1.53,-32768,32767,0,0";
    std::istringstream in(text);
    BatdeckLogReader reader(in, "iq.log");
    ASSERT_TRUE(reader.header_ok()) << reader.error()->message();
    EXPECT_EQ(reader.header().kind, SampleKind::iq);
    EXPECT_EQ(reader.header().odr, OdrDivider::div8);
    EXPECT_EQ(reader.header().f_op_hz, 48213.5);
    EXPECT_EQ(reader.header().period_s, 0.03);
    EXPECT_TRUE(reader.header().extra.empty());
    const ReadResult r = drain(reader);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 3U);
    EXPECT_EQ(r.frames[0].iq, (std::vector<IqSample>{{1, -2}, {3, -4}}));
    EXPECT_EQ(r.frames[1].t_s, 1.5);  // repeated: allowed (a stale frame)
    EXPECT_EQ(r.frames[2].iq, (std::vector<IqSample>{{-32768, 32767}, {0, 0}}));
    EXPECT_EQ(r.frames[2].line, 13U);
    EXPECT_TRUE(r.frames[2].amplitudes.empty());
}

TEST(BatdeckLog, HeaderWithoutRowsHoldsNoFrames) {
    std::istringstream in(header3);
    BatdeckLogReader reader(in, "flight.log");
    EXPECT_TRUE(reader.header_ok());
    const ReadResult r = drain(reader);
    EXPECT_FALSE(r.error);
    EXPECT_TRUE(r.frames.empty());
}

TEST(BatdeckLog, EmptyOrForeignFiles) {
    expect_error(read(""), 1, 1, ParseErrorKind::bad_header,
                 "empty file: expected '# batdeck-log 1' on the first line");
    const std::string not_log = "not a batdeck log: the first line must be '# batdeck-log 1'";
    expect_error(read("1,2,3\n"), 1, 1, ParseErrorKind::bad_header, not_log);
    expect_error(read("\n# batdeck-log 1\n"), 1, 1, ParseErrorKind::bad_header, not_log);
    expect_error(read("# batdeck log 1\n"), 1, 3, ParseErrorKind::bad_header, not_log);
    expect_error(read("# batdeck-log\n"), 1, 14, ParseErrorKind::bad_header,
                 "expected a version number after 'batdeck-log'");
    expect_error(read("# batdeck-log1\n"), 1, 14, ParseErrorKind::bad_header,
                 "expected a version number after 'batdeck-log'");
    expect_error(read("# batdeck-log 1.0\n"), 1, 15, ParseErrorKind::bad_header,
                 "expected a version number after 'batdeck-log', found '1.0'");
    expect_error(read("# batdeck-log 3\n"), 1, 15, ParseErrorKind::bad_header,
                 "unsupported batdeck-log version 3 (this reader reads versions 1 and 2)");
    expect_error(read("# batdeck-log 0\n"), 1, 15, ParseErrorKind::bad_header,
                 "unsupported batdeck-log version 0 (this reader reads versions 1 and 2)");
    expect_error(read("# batdeck-log 99999999999999999999999\n"), 1, 15, ParseErrorKind::bad_header,
                 "unsupported batdeck-log version 99999999999999999999999 (this reader reads "
                 "versions 1 and 2)");
    std::istringstream in("# batdeck-log 3\n0,1,2,3\n");
    BatdeckLogReader reader(in, "flight.log");
    EXPECT_FALSE(reader.header_ok());
    Frame f;
    EXPECT_FALSE(reader.next(f));
}

TEST(BatdeckLog, MissingRequiredKeys) {
    for (const char* key : {"f_op_hz", "odr_div", "samples", "period_s", "kind"}) {
        expect_error(read(header_with(key, "") + "0,1,2,3\n"), 1, 1, ParseErrorKind::bad_header,
                     std::string("missing required header key '") + key + "'");
    }
    // a header key after the first row is only a comment
    expect_error(read(header_with("kind", "") + "0,1,2,3\n# kind: amp\n"), 1, 1,
                 ParseErrorKind::bad_header, "missing required header key 'kind'");
}

TEST(BatdeckLog, BadHeaderValues) {
    const auto bad = [](const std::string& key, const std::string& line, std::size_t line_no,
                        std::size_t column, const std::string& reason) {
        SCOPED_TRACE(line);
        expect_error(read(header_with(key, line) + "0,1,2,3\n"), line_no, column,
                     ParseErrorKind::bad_header, reason);
    };
    // f_op_hz is line 2, odr_div 3, samples 4, period_s 5, kind 6
    bad("f_op_hz", "# f_op_hz: fast", 2, 12, "expected a number for f_op_hz, found 'fast'");
    bad("f_op_hz", "# f_op_hz:", 2, 11, "expected a number for f_op_hz, found an empty value");
    bad("f_op_hz", "# f_op_hz: 50 kHz", 2, 12, "expected a number for f_op_hz, found '50 kHz'");
    bad("f_op_hz", "# f_op_hz: 300000", 2, 12, "f_op_hz 300000 out of range 20000..250000 Hz");
    bad("f_op_hz", "# f_op_hz: 19999.9", 2, 12, "f_op_hz 19999.9 out of range 20000..250000 Hz");
    bad("f_op_hz", "# f_op_hz: nan", 2, 12, "f_op_hz nan out of range 20000..250000 Hz");
    bad("f_op_hz", "# f_op_hz: 1e999", 2, 12, "f_op_hz 1e999 out of range 20000..250000 Hz");
    bad("odr_div", "# odr_div: 3", 3, 12, "bad ODR divider 3 (must be 2, 4 or 8)");
    bad("odr_div", "# odr_div: -4", 3, 12, "bad ODR divider -4 (must be 2, 4 or 8)");
    bad("odr_div", "# odr_div: 16", 3, 12, "bad ODR divider 16 (must be 2, 4 or 8)");
    bad("odr_div", "# odr_div: 4294967300", 3, 12,
        "bad ODR divider 4294967300 (must be 2, 4 or 8)");
    bad("odr_div", "# odr_div: four", 3, 12, "expected an integer for odr_div, found 'four'");
    bad("samples", "# samples: 0", 4, 12, "samples 0 out of range 1..4096");
    bad("samples", "# samples: 4097", 4, 12, "samples 4097 out of range 1..4096");
    bad("samples", "# samples: 340.0", 4, 12, "expected an integer for samples, found '340.0'");
    bad("period_s", "# period_s: 0", 5, 13, "period_s must be positive and finite, found '0'");
    bad("period_s", "# period_s: -0.03", 5, 13,
        "period_s must be positive and finite, found '-0.03'");
    bad("period_s", "# period_s: inf", 5, 13, "period_s must be positive and finite, found 'inf'");
    bad("period_s", "# period_s: 30ms", 5, 13, "expected a number for period_s, found '30ms'");
    bad("kind", "# kind: foo", 6, 9, "bad kind 'foo' (must be amp or iq)");
    bad("kind", "# kind: AMP", 6, 9, "bad kind 'AMP' (must be amp or iq)");
    bad("kind", "# kind:", 6, 8, "bad kind '' (must be amp or iq)");
    bad("kind", "# kind: amp\n# samples: 3", 7, 3, "duplicate header key 'samples'");
}

TEST(BatdeckLog, UnknownKeysAreKeptWithinLimits) {
    std::string text = header3;
    for (std::size_t k = 0; k < batdeck::host::max_log_extra_entries; ++k) {
        text += "# note" + std::to_string(k) + ": " + std::to_string(k) + "\n";
    }
    {
        std::istringstream in(text);
        BatdeckLogReader reader(in, "flight.log");
        ASSERT_TRUE(reader.header_ok());
        EXPECT_EQ(reader.header().extra.size(), batdeck::host::max_log_extra_entries);
        EXPECT_EQ(reader.header().extra[255],
                  (std::pair<std::string, std::string>{"note255", "255"}));
    }
    text += "# one-too-many: x\n";
    expect_error(read(text), 7 + batdeck::host::max_log_extra_entries, 3,
                 ParseErrorKind::bad_header,
                 "too many unknown header keys (at most 256 keys and 65536 bytes)");
}

TEST(BatdeckLog, RowErrors) {
    const std::string h = header3;  // rows start on line 7
    expect_error(read(h + "x,1,2,3\n"), 7, 1, ParseErrorKind::not_a_number,
                 "expected a timestamp in seconds, found 'x'");
    expect_error(read(h + ",1,2,3\n"), 7, 1, ParseErrorKind::not_a_number,
                 "expected a timestamp in seconds, found an empty field");
    expect_error(read(h + "nan,1,2,3\n"), 7, 1, ParseErrorKind::bad_timestamp,
                 "timestamp must be finite, found 'nan'");
    expect_error(read(h + "-inf,1,2,3\n"), 7, 1, ParseErrorKind::bad_timestamp,
                 "timestamp must be finite, found '-inf'");
    expect_error(read(h + "1e999,1,2,3\n"), 7, 1, ParseErrorKind::bad_timestamp,
                 "timestamp 1e999 out of range");
    // finite but beyond the replay clock's microseconds: it wrapped to 0 (a "stale" frame)
    expect_error(read(h + "0,1,2,3\n1e300,1,2,3\n"), 8, 1, ParseErrorKind::bad_timestamp,
                 "timestamp 1e300 out of range (at most 9e9 s: the replay clock counts "
                 "microseconds)");
    expect_error(read(h + "-1.9e13,1,2,3\n"), 7, 1, ParseErrorKind::bad_timestamp,
                 "timestamp -1.9e13 out of range (at most 9e9 s: the replay clock counts "
                 "microseconds)");
    EXPECT_EQ(read(h + "1734480000.000001,1,2,3\n").frames.size(), 1U);  // Unix time fits
    expect_error(read(h + "0.06,1,2,3\n0.03,1,2,3\n"), 8, 1, ParseErrorKind::bad_timestamp,
                 "timestamp 0.03 is earlier than the previous row's 0.06");
    expect_error(read(h + "0,1,x,3\n"), 7, 5, ParseErrorKind::not_a_number,
                 "expected an integer, found 'x'");
    expect_error(read(h + "0,1,70000,3\n"), 7, 5, ParseErrorKind::out_of_range,
                 "value 70000 out of range 0..65535");
    expect_error(read(h + "0.03,1,2\n"), 7, 9, ParseErrorKind::wrong_count,
                 "expected 3 values, found 2");
    expect_error(read(h + "0.03\n"), 7, 5, ParseErrorKind::wrong_count,
                 "expected 3 values, found 0");
    expect_error(read(h + "0.03,1,2,3,4\n"), 7, 12, ParseErrorKind::wrong_count,
                 "expected 3 values, found 4");
    expect_error(read(h + "0,1,2,3\n0.03,1,2"), 8, 9, ParseErrorKind::truncated_line,
                 "truncated line: expected 3 values, found 2 before the end of the file");
    expect_error(read(h + "0,1,2,3\n0.0"), 8, 4, ParseErrorKind::truncated_line,
                 "truncated line: expected 3 values, found 0 before the end of the file");
    // the first row is the one kept aside while the header was read: same checks
    const ReadResult r = read(h + "0,1,2,3\n0,4,5,6\n-1,7,8,9\n");
    ASSERT_EQ(r.frames.size(), 2U);
    expect_error(r, 9, 1, ParseErrorKind::bad_timestamp,
                 "timestamp -1 is earlier than the previous row's 0");
}

TEST(BatdeckLog, HeaderLineTooLong) {
    batdeck::host::ReaderOptions small;
    small.max_line_bytes = 32;
    std::istringstream in(std::string(header3) + "# note: " + std::string(100, 'n') + "\n");
    BatdeckLogReader reader(in, "flight.log", small);
    EXPECT_FALSE(reader.header_ok());
    ASSERT_TRUE(reader.error());
    EXPECT_EQ(reader.error()->message(), "flight.log:7:33: line too long (more than 32 bytes)");
}

LogHeader example_header(SampleKind kind, std::size_t samples) {
    LogHeader h;
    h.f_op_hz = 48213.69921875;  // a float's value, as SampleGeometry holds it
    h.odr = OdrDivider::div2;
    h.samples = samples;
    h.period_s = 1.0 / 30.0;
    h.kind = kind;
    h.extra = {{"sensor", "front"}, {"firmware", "batdeck 0.1.0 (a1b2c3)"}, {"empty", ""}};
    return h;
}

TEST(BatdeckLog, WriterOutputIsExact) {
    std::ostringstream out;
    LogHeader h;
    h.samples = 2;
    h.extra = {{"sensor", "front"}};
    BatdeckLogWriter w(out, h);
    const std::vector<std::uint16_t> a{1, 65535};
    EXPECT_EQ(w.write(0.0, a), WriteStatus::ok);
    EXPECT_EQ(w.write(0.03, a), WriteStatus::ok);
    EXPECT_EQ(w.write(0.1 + 0.2, a), WriteStatus::ok);
    EXPECT_EQ(out.str(), "# batdeck-log 1\n"
                         "# f_op_hz: 50000\n"
                         "# odr_div: 4\n"
                         "# samples: 2\n"
                         "# period_s: 0.03\n"
                         "# kind: amp\n"
                         "# sensor: front\n"
                         "0,1,65535\n"
                         "0.03,1,65535\n"
                         "0.30000000000000004,1,65535\n");
    EXPECT_EQ(w.rows_written(), 3U);
}

TEST(BatdeckLog, RoundTripAmplitudes) {
    const LogHeader h = example_header(SampleKind::amplitude, 340);
    std::stringstream file;
    BatdeckLogWriter w(file, h);
    ASSERT_EQ(w.status(), WriteStatus::ok);
    std::vector<Frame> written;
    double t = -0.5;
    for (std::size_t n = 0; n < 200; ++n) {
        Frame f;
        f.kind = SampleKind::amplitude;
        f.amplitudes.resize(340);
        for (std::size_t k = 0; k < 340; ++k) {
            f.amplitudes[k] = static_cast<std::uint16_t>((n * 131U + k * 977U) % 65536U);
        }
        if (n % 7 != 3) { t += h.period_s * (1.0 + 1e-9 * static_cast<double>(n)); }  // some repeat
        f.t_s = t;
        f.index = n;
        ASSERT_EQ(w.write(f), WriteStatus::ok);
        written.push_back(f);
    }
    ASSERT_TRUE(w.flush());

    BatdeckLogReader reader(file, "roundtrip.log");
    ASSERT_TRUE(reader.header_ok()) << reader.error()->message();
    EXPECT_EQ(reader.header(), h);
    const ReadResult r = drain(reader);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), written.size());
    for (std::size_t n = 0; n < written.size(); ++n) {
        EXPECT_EQ(r.frames[n].t_s, written[n].t_s) << n;  // bit-exact timestamps
        EXPECT_EQ(r.frames[n].amplitudes, written[n].amplitudes) << n;
        EXPECT_EQ(r.frames[n].index, n);
    }
    EXPECT_EQ(static_cast<float>(reader.header().f_op_hz), 48213.69921875F);
}

TEST(BatdeckLog, RoundTripIqAndAwkwardTimestamps) {
    const LogHeader h = example_header(SampleKind::iq, 3);
    std::stringstream file;
    BatdeckLogWriter w(file, h);
    // every double the format takes (|t_s| <= max_timestamp_s, 9e9 s: the replay clock's
    // microseconds) comes back exactly, exponents and the smallest subnormal included
    const std::vector<double> times{
        -9e9, -0.0, 0.0, 5e-324, 1e-7, 0.1, 1.0 / 3, 2.0 / 3, 123.456789012345678, 1e9, 9e9};
    std::vector<std::vector<IqSample>> rows;
    for (std::size_t n = 0; n < times.size(); ++n) {
        const auto v = static_cast<std::int16_t>(n);
        rows.push_back({{-32768, 32767}, {v, static_cast<std::int16_t>(-v)}, {0, -1}});
        ASSERT_EQ(w.write(times[n], rows.back()), WriteStatus::ok) << times[n];
    }
    const ReadResult r = [&] {
        BatdeckLogReader reader(file, "iq.log");
        EXPECT_EQ(reader.header(), h);
        return drain(reader);
    }();
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), times.size());
    for (std::size_t n = 0; n < times.size(); ++n) {
        ASSERT_TRUE(r.frames[n].t_s);
        EXPECT_EQ(*r.frames[n].t_s, times[n]);
        EXPECT_EQ(std::signbit(*r.frames[n].t_s), std::signbit(times[n]));
        EXPECT_EQ(r.frames[n].iq, rows[n]);
    }
}

TEST(BatdeckLog, WriterRefusesWhatTheReaderWouldRefuse) {
    std::ostringstream out;
    BatdeckLogWriter w(out, example_header(SampleKind::amplitude, 2));
    const std::vector<std::uint16_t> two{1, 2};
    const std::vector<std::uint16_t> three{1, 2, 3};
    const std::vector<IqSample> iq{{1, 2}, {3, 4}};
    EXPECT_EQ(w.write(1.0, two), WriteStatus::ok);
    EXPECT_EQ(w.write(1.0, two), WriteStatus::ok);  // repeated: fine
    EXPECT_EQ(w.write(0.5, two), WriteStatus::bad_timestamp);
    EXPECT_EQ(w.write(std::numeric_limits<double>::quiet_NaN(), two), WriteStatus::bad_timestamp);
    EXPECT_EQ(w.write(std::numeric_limits<double>::infinity(), two), WriteStatus::bad_timestamp);
    EXPECT_EQ(w.write(1e300, two), WriteStatus::bad_timestamp);  // no reader would read it
    EXPECT_EQ(w.write(2.0, three), WriteStatus::wrong_count);
    EXPECT_EQ(w.write(2.0, iq), WriteStatus::wrong_kind);
    Frame no_time;
    no_time.amplitudes = two;
    EXPECT_EQ(w.write(no_time), WriteStatus::bad_timestamp);
    EXPECT_EQ(w.status(), WriteStatus::ok);  // refused rows are not sticky
    EXPECT_EQ(w.rows_written(), 2U);
    const ReadResult r = read(out.str());
    EXPECT_FALSE(r.error);
    EXPECT_EQ(r.frames.size(), 2U);

    const auto refused = [](LogHeader h) {
        std::ostringstream o;
        BatdeckLogWriter bad(o, std::move(h));
        EXPECT_EQ(bad.status(), WriteStatus::bad_header);
        EXPECT_TRUE(o.str().empty());
        const std::vector<std::uint16_t> row(340, 0);
        EXPECT_EQ(bad.write(0.0, row), WriteStatus::bad_header);
        return !batdeck::host::log_header_problem(bad.header()).empty();
    };
    LogHeader h;
    h.f_op_hz = 10000.0;
    EXPECT_TRUE(refused(h));
    h = LogHeader{};
    h.samples = 0;
    EXPECT_TRUE(refused(h));
    h = LogHeader{};
    h.period_s = 0.0;
    EXPECT_TRUE(refused(h));
    h = LogHeader{};
    h.odr = static_cast<OdrDivider>(3);
    EXPECT_TRUE(refused(h));
    for (const auto& kv : std::vector<std::pair<std::string, std::string>>{
             {"bad key", "x"}, {"", "x"}, {"samples", "3"}, {"k", "two\nlines"}, {"k", " pad"}}) {
        h = LogHeader{};
        h.extra = {kv};
        EXPECT_TRUE(refused(h)) << kv.first;
    }
}

TEST(BatdeckLog, WriterReportsStreamFailure) {
    std::ostringstream out;
    out.setstate(std::ios::badbit);
    BatdeckLogWriter w(out, LogHeader{});
    EXPECT_EQ(w.status(), WriteStatus::stream_error);
    const std::vector<std::uint16_t> row(340, 0);
    EXPECT_EQ(w.write(0.0, row), WriteStatus::stream_error);
    EXPECT_FALSE(w.flush());
    EXPECT_STREQ(batdeck::host::to_string(WriteStatus::stream_error), "output stream failed");
}

TEST(BatdeckLog, StreamsTenThousandRows) {
    LogHeader h;
    const std::size_t rows = 10000;
    batdeck_test::GeneratedStreambuf buf(rows + 1, [&](std::size_t line) {
        if (line == 0) {
            std::ostringstream header;
            BatdeckLogWriter w(header, h);
            return header.str();
        }
        const std::size_t n = line - 1;
        std::ostringstream row;
        row << static_cast<double>(n) * 0.03;
        for (std::size_t k = 0; k < 340; ++k) { row << ',' << n % 65536U; }
        row << '\n';
        return row.str();
    });
    std::istream in(&buf);
    BatdeckLogReader reader(in, "long.log");
    ASSERT_TRUE(reader.header_ok());
    Frame f;
    std::size_t count = 0;
    while (reader.next(f)) {
        ASSERT_EQ(f.amplitudes[339], count % 65536U);
        ++count;
    }
    ASSERT_FALSE(reader.error()) << reader.error()->message();
    EXPECT_EQ(count, rows);
}

// Version 2 (issue 14): ground truth per row, read back exactly; version 1 logs still read,
// and a "# truth:" line in a version-1 log is an unknown header key or a comment, as before.
TEST(BatdeckLog, TruthRoundTripsInVersion2) {
    LogHeader h;
    h.samples = 3;
    h.truth = true;
    h.extra = {{"source", "batdeck-sim"}};
    std::ostringstream out;
    BatdeckLogWriter w(out, h);
    batdeck::host::LogTruth a;
    a.echo_present = true;
    a.distance_m = 2.0;
    a.peak_index = 149;
    a.first_index = 143;
    a.last_index = 156;
    a.obstacle = "wall, 50% glass";
    a.material = "glass";
    batdeck::host::LogTruth b;  // nothing in view: every field unknown
    const std::uint16_t v[3] = {1, 2, 3};
    EXPECT_EQ(w.write(0.0, std::span<const std::uint16_t>(v), a), WriteStatus::ok);
    EXPECT_EQ(w.write(0.25, std::span<const std::uint16_t>(v), b), WriteStatus::ok);
    EXPECT_EQ(w.write(0.5, std::span<const std::uint16_t>(v)), WriteStatus::ok);  // no truth
    ASSERT_TRUE(w.flush());
    const std::string text = out.str();
    EXPECT_EQ(text.rfind("# batdeck-log 2\n", 0), 0U);
    EXPECT_NE(text.find("# truth: 1,2,149,143,156,wall%2C 50%25 glass,glass\n"), std::string::npos);
    EXPECT_NE(text.find("# truth: 0,,,,,,\n"), std::string::npos);

    std::istringstream in(text);
    BatdeckLogReader r(in, "truth.log");
    ASSERT_TRUE(r.header_ok());
    EXPECT_EQ(r.version(), 2);
    EXPECT_TRUE(r.header().truth);
    EXPECT_EQ(r.header().extra, h.extra);
    Frame f;
    ASSERT_TRUE(r.next(f));
    ASSERT_TRUE(r.truth().has_value());
    EXPECT_EQ(*r.truth(), a);
    ASSERT_TRUE(r.next(f));
    ASSERT_TRUE(r.truth().has_value());
    EXPECT_EQ(*r.truth(), b);
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.truth().has_value());
    EXPECT_EQ(f.amplitudes, (std::vector<std::uint16_t>{1, 2, 3}));
    EXPECT_FALSE(r.next(f));
    EXPECT_FALSE(r.error().has_value());
}

TEST(BatdeckLog, Version1StillReadsAndWritesWithoutTruth) {
    LogHeader h;
    h.samples = 3;
    std::ostringstream out;
    BatdeckLogWriter w(out, h);
    const std::uint16_t v[3] = {4, 5, 6};
    EXPECT_EQ(w.write(0.0, std::span<const std::uint16_t>(v), batdeck::host::LogTruth{}),
              WriteStatus::no_truth);
    EXPECT_EQ(w.rows_written(), 0U);
    EXPECT_EQ(w.write(0.0, std::span<const std::uint16_t>(v)), WriteStatus::ok);
    EXPECT_EQ(out.str().rfind("# batdeck-log 1\n", 0), 0U);
    // a truth line in a version-1 log is what it always was: a header key, or a comment
    std::istringstream in(std::string(header3) +
                          "# truth: 1,2,,,,,\n0,1,2,3\n# truth: x\n0.1,4,5,6\n");
    BatdeckLogReader r(in, "old.log");
    ASSERT_TRUE(r.header_ok());
    EXPECT_EQ(r.version(), 1);
    ASSERT_EQ(r.header().extra.size(), 1U);
    EXPECT_EQ(r.header().extra[0].first, "truth");
    Frame f;
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.truth().has_value());
    ASSERT_TRUE(r.next(f));
    EXPECT_FALSE(r.truth().has_value());
    EXPECT_FALSE(r.error().has_value());
}

TEST(BatdeckLog, MalformedTruthIsLocated) {
    std::string v2 = header3;
    v2.replace(0, std::string("# batdeck-log 1").size(), "# batdeck-log 2");
    for (const char* bad : {"# truth: 2,1,,,,,", "# truth: 1,x,,,,,", "# truth: 1,1,,,,",
                            "# truth: 1,1,-3,,,,", "# truth: 1,1,,,,a%2,b",
                            "# truth: 1,1,150,156,143,,"}) {  // a span that ends before it starts
        SCOPED_TRACE(bad);
        std::istringstream in(v2 + "0,1,2,3\n" + bad + "\n0.1,4,5,6\n");
        BatdeckLogReader r(in, "bad.log");
        ASSERT_TRUE(r.header_ok());
        Frame f;
        ASSERT_TRUE(r.next(f));
        EXPECT_FALSE(r.next(f));
        ASSERT_TRUE(r.error().has_value());
        EXPECT_EQ(r.error()->line, 8U);
        EXPECT_NE(r.error()->message().find("truth line"), std::string::npos);
    }
}

}  // namespace
