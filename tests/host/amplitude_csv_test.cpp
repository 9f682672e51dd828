// SPDX-License-Identifier: Apache-2.0
// Amplitude CSV reader: what Crazyflie ICU-30201 loggers write (N unsigned values per line),
// its lexical tolerance and every way a file is refused, with exact line and column.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "batdeck/host/amplitude_csv.hpp"
#include "host/format_test_support.hpp"

namespace {

using batdeck::host::AmplitudeCsvReader;
using batdeck::host::Frame;
using batdeck::host::ParseErrorKind;
using batdeck::host::ReaderOptions;
using batdeck::host::SampleKind;
using batdeck_test::drain;
using batdeck_test::expect_error;
using batdeck_test::ReadResult;

ReadResult read(const std::string& text, std::size_t samples, ReaderOptions options = {}) {
    std::istringstream in(text);
    AmplitudeCsvReader reader(in, "amp.csv", samples, options);
    return drain(reader);
}

std::vector<std::uint16_t> values(std::initializer_list<std::uint16_t> v) { return v; }

TEST(AmplitudeCsv, ReadsOneFramePerLine) {
    const ReadResult r = read("1,2,3\n4,5,6\n", 3);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[0].amplitudes, values({1, 2, 3}));
    EXPECT_EQ(r.frames[1].amplitudes, values({4, 5, 6}));
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(r.frames[k].kind, SampleKind::amplitude);
        EXPECT_EQ(r.frames[k].index, k);
        EXPECT_EQ(r.frames[k].line, k + 1);
        EXPECT_FALSE(r.frames[k].t_s.has_value());
        EXPECT_TRUE(r.frames[k].iq.empty());
        EXPECT_EQ(r.frames[k].samples(), 3U);
    }
}

TEST(AmplitudeCsv, FullIcu30201Frame) {
    const std::string row = batdeck_test::csv_row(340, [](std::size_t k) { return 1700 + k; });
    const ReadResult r = read(row + "\n" + row + ",\n", 340);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    for (const Frame& f : r.frames) {
        ASSERT_EQ(f.amplitudes.size(), 340U);
        EXPECT_EQ(f.amplitudes.front(), 1700);
        EXPECT_EQ(f.amplitudes.back(), 1700 + 339);
    }
}

TEST(AmplitudeCsv, LexicalTolerance) {
    // comments, blank lines, CRLF, blanks around values, trailing commas, a last line that
    // is complete but lacks its newline
    const std::string text = "# logger v2, 340 samples\r\n"
                             "\r\n"
                             " 1 , 2,3,\r\n"
                             "\t4,5 ,6\t,\r\n"
                             "   # indented comment\n"
                             "  \t \n"
                             "7,8,9";
    const ReadResult r = read(text, 3);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 3U);
    EXPECT_EQ(r.frames[0].amplitudes, values({1, 2, 3}));
    EXPECT_EQ(r.frames[1].amplitudes, values({4, 5, 6}));
    EXPECT_EQ(r.frames[2].amplitudes, values({7, 8, 9}));
    EXPECT_EQ(r.frames[0].line, 3U);
    EXPECT_EQ(r.frames[1].line, 4U);
    EXPECT_EQ(r.frames[2].line, 7U);
    EXPECT_EQ(r.frames[2].index, 2U);
}

TEST(AmplitudeCsv, FullScaleAndLeadingZeros) {
    const ReadResult r = read("0,65535,007\n", 3);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 1U);
    EXPECT_EQ(r.frames[0].amplitudes, values({0, 65535, 7}));
}

TEST(AmplitudeCsv, ByteOrderMarkIsSkippedAndNotCounted) {
    const ReadResult ok = read("\xEF\xBB\xBF"
                               "1,2\n",
                               2);
    ASSERT_FALSE(ok.error) << ok.error->message();
    ASSERT_EQ(ok.frames.size(), 1U);
    const ReadResult bad = read("\xEF\xBB\xBF"
                                "1,x\n",
                                2);
    expect_error(bad, 1, 3, ParseErrorKind::not_a_number, "expected an integer, found 'x'");
}

TEST(AmplitudeCsv, EmptyInputsHoldNoFramesAndNoError) {
    for (const char* text : {"", "\n", "\r\n\r\n", "# only a comment\n", "  \t", "# no newline"}) {
        const ReadResult r = read(text, 340);
        EXPECT_FALSE(r.error) << r.error->message();
        EXPECT_TRUE(r.frames.empty()) << text;
    }
}

TEST(AmplitudeCsv, NonNumeric) {
    const ReadResult r = read("1,2,3\n1,x,3\n", 3);
    ASSERT_EQ(r.frames.size(), 1U);  // the good line before the bad one
    expect_error(r, 2, 3, ParseErrorKind::not_a_number, "expected an integer, found 'x'");
    expect_error(read("1,2.5,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '2.5'");
    expect_error(read("1,+2,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '+2'");
    expect_error(read("1,0x10,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '0x10'");
    expect_error(read("1,1e3,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '1e3'");
    expect_error(read("1, 2 3 ,4\n", 3), 1, 4, ParseErrorKind::not_a_number,
                 "expected an integer, found '2 3'");
    expect_error(read("1;2;3\n", 3), 1, 1, ParseErrorKind::not_a_number,
                 "expected an integer, found '1;2;3'");
    expect_error(read("1,2,3 # note\n", 3), 1, 5, ParseErrorKind::not_a_number,
                 "expected an integer, found '3 # note'");
    // control bytes and backslashes are escaped, long tokens shortened
    expect_error(read("1,\x01\\,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '\\x01\\\\'");
    expect_error(read("1," + std::string(100, 'a') + "\n", 2), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '" + std::string(40, 'a') + "...'");
}

TEST(AmplitudeCsv, EmptyFields) {
    expect_error(read("1,,3\n", 3), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found an empty field");
    expect_error(read(",1,2\n", 3), 1, 1, ParseErrorKind::not_a_number,
                 "expected an integer, found an empty field");
    expect_error(read("1,2,3,,\n", 3), 1, 7, ParseErrorKind::wrong_count,
                 "expected 3 values, found 4");  // one trailing comma only
    expect_error(read(",\n", 1), 1, 1, ParseErrorKind::not_a_number,
                 "expected an integer, found an empty field");
}

TEST(AmplitudeCsv, OutOfRange) {
    expect_error(read("1,70000,3\n", 3), 1, 3, ParseErrorKind::out_of_range,
                 "value 70000 out of range 0..65535");
    expect_error(read("1,65536,3\n", 3), 1, 3, ParseErrorKind::out_of_range,
                 "value 65536 out of range 0..65535");
    expect_error(read("1,2,-1\n", 3), 1, 5, ParseErrorKind::out_of_range,
                 "value -1 out of range 0..65535");
    expect_error(read("99999999999999999999999,2,3\n", 3), 1, 1, ParseErrorKind::out_of_range,
                 "value 99999999999999999999999 out of range 0..65535");
}

TEST(AmplitudeCsv, WrongCount) {
    const std::string row339 = batdeck_test::csv_row(339, [](std::size_t k) { return k; });
    const ReadResult r = read(row339 + "\n", 340);
    expect_error(r, 1, row339.size() + 1, ParseErrorKind::wrong_count,
                 "expected 340 values, found 339");
    expect_error(read("1,2,3\n1,2\n", 3), 2, 4, ParseErrorKind::wrong_count,
                 "expected 3 values, found 2");
    expect_error(read("1,2,  \n", 3), 1, 5, ParseErrorKind::wrong_count,
                 "expected 3 values, found 2");
    // too many: the column of the first value too many, the count of all of them
    expect_error(read("1,2,3,4,5\n", 3), 1, 7, ParseErrorKind::wrong_count,
                 "expected 3 values, found 5");
    expect_error(read("1,2,3,x,\n", 3), 1, 7, ParseErrorKind::wrong_count,
                 "expected 3 values, found 4");
    // one sample is "1 value" (it said "expected 1 values")
    expect_error(read("1,2\n", 1), 1, 3, ParseErrorKind::wrong_count, "expected 1 value, found 2");
}

TEST(AmplitudeCsv, TruncatedLastLine) {
    const ReadResult r = read("1,2,3\n4,5", 3);
    ASSERT_EQ(r.frames.size(), 1U);
    expect_error(r, 2, 4, ParseErrorKind::truncated_line,
                 "truncated line: expected 3 values, found 2 before the end of the file");
    expect_error(read("1,2,", 3), 1, 5, ParseErrorKind::truncated_line,
                 "truncated line: expected 3 values, found 2 before the end of the file");
    // a complete last line without newline is fine; an over-full one is a wrong count
    EXPECT_FALSE(read("1,2,3", 3).error);
    expect_error(read("1,2,3,4", 3), 1, 7, ParseErrorKind::wrong_count,
                 "expected 3 values, found 4");
}

TEST(AmplitudeCsv, LineTooLong) {
    ReaderOptions small;
    small.max_line_bytes = 16;
    EXPECT_FALSE(read("1,2,3,4,5,6,7,8\n", 8, small).error);  // exactly 15 bytes + "\n"
    const ReadResult r = read("1,2\n" + std::string(40, '7') + "\n1,2\n", 2, small);
    ASSERT_EQ(r.frames.size(), 1U);
    expect_error(r, 2, 17, ParseErrorKind::line_too_long, "line too long (more than 16 bytes)");

    // a file without any newline cannot eat memory: stopped at 1 MiB by default
    const std::string huge(3U << 20, '1');
    expect_error(read(huge, 340), 1, (std::size_t{1} << 20) + 1, ParseErrorKind::line_too_long,
                 "line too long (more than 1048576 bytes)");
}

TEST(AmplitudeCsv, LongLegalLines) {
    // 4096 values padded with blanks: ~57 KiB per line, well under the limit
    std::string row;
    for (std::size_t k = 0; k < 4096; ++k) { row += "   65535 ,"; }
    const ReadResult r = read(row + "\n" + row, 4096);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[1].amplitudes.size(), 4096U);
    EXPECT_EQ(r.frames[1].amplitudes[4095], 65535);
}

TEST(AmplitudeCsv, ErrorsAreSticky) {
    std::istringstream in("1\nx\n2\n3\n");
    AmplitudeCsvReader reader(in, "amp.csv", 1);
    Frame f;
    ASSERT_TRUE(reader.next(f));
    EXPECT_FALSE(reader.next(f));
    EXPECT_FALSE(reader.next(f));
    EXPECT_FALSE(reader.next(f));
    ASSERT_TRUE(reader.error());
    EXPECT_EQ(reader.error()->line, 2U);
    EXPECT_EQ(reader.frames_read(), 1U);
}

TEST(AmplitudeCsv, RefusesBadSampleCounts) {
    for (const std::size_t n : {std::size_t{0}, std::size_t{4097}}) {
        std::istringstream in("1\n");
        AmplitudeCsvReader reader(in, "amp.csv", n);
        Frame f;
        EXPECT_FALSE(reader.next(f));
        ASSERT_TRUE(reader.error());
        EXPECT_EQ(reader.error()->kind, ParseErrorKind::bad_argument);
        EXPECT_EQ(reader.error()->message(),
                  "amp.csv: sample count " + std::to_string(n) + " out of range 1..4096");
    }
}

TEST(AmplitudeCsv, OpensFilesAndReportsWhyNot) {
    const auto dir = std::filesystem::temp_directory_path() / "batdeck_amplitude_csv_test";
    std::filesystem::create_directories(dir);
    const auto path = dir / "flight.csv";
    {
        std::ofstream out(path, std::ios::binary);
        out << "10,20\r\n30,40\r\n";
    }
    auto reader = AmplitudeCsvReader::open(path, 2);
    EXPECT_EQ(reader.name(), path.string());
    const ReadResult r = drain(reader);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[1].amplitudes, values({30, 40}));

    auto missing = AmplitudeCsvReader::open(dir / "missing.csv", 2);
    Frame f;
    EXPECT_FALSE(missing.next(f));
    ASSERT_TRUE(missing.error());
    EXPECT_EQ(missing.error()->kind, ParseErrorKind::cannot_open);
    EXPECT_EQ(missing.error()->line, 0U);
    EXPECT_EQ(missing.error()->message(),
              (dir / "missing.csv").string() + ": cannot open: No such file or directory");

    auto directory = AmplitudeCsvReader::open(dir, 2);
    EXPECT_FALSE(directory.next(f));
    ASSERT_TRUE(directory.error());
    EXPECT_EQ(directory.error()->message(), dir.string() + ": cannot open: is a directory");
    std::filesystem::remove_all(dir);
}

TEST(AmplitudeCsv, FailedOrThrowingStreamsAreReportedNotThrown) {
    std::ifstream closed;  // never opened: failbit is clear but the stream has no file
    closed.setstate(std::ios::failbit);
    AmplitudeCsvReader a(closed, "closed.csv", 3);
    Frame f;
    EXPECT_FALSE(a.next(f));
    ASSERT_TRUE(a.error());
    EXPECT_EQ(a.error()->kind, ParseErrorKind::read_error);

    batdeck_test::ThrowingStreambuf buf;
    std::istream in(&buf);
    AmplitudeCsvReader b(in, "broken.csv", 3);
    EXPECT_FALSE(b.next(f));
    ASSERT_TRUE(b.error());
    EXPECT_EQ(b.error()->kind, ParseErrorKind::read_error);
    EXPECT_EQ(b.error()->message(), "broken.csv:1:1: read error (the stream failed)");
}

TEST(AmplitudeCsv, StreamsTenThousandLinesWithoutReallocating) {
    constexpr std::size_t lines = 10000;
    constexpr std::size_t n = 340;
    const auto value = [](std::size_t line, std::size_t k) {
        return static_cast<std::uint16_t>((line * 7919U + k * 104729U) % 65536U);
    };
    batdeck_test::GeneratedStreambuf buf(lines, [&](std::size_t line) {
        return batdeck_test::csv_row(n, [&](std::size_t k) { return value(line, k); }) + "\r\n";
    });
    std::istream in(&buf);
    AmplitudeCsvReader reader(in, "generated.csv", n);
    Frame f;
    std::size_t count = 0;
    const std::uint16_t* storage = nullptr;
    bool all_match = true;
    while (reader.next(f)) {
        if (count == 0) { storage = f.amplitudes.data(); }
        EXPECT_EQ(f.amplitudes.data(), storage);  // no reallocation after the first frame
        for (std::size_t k = 0; k < n; ++k) {
            all_match = all_match && f.amplitudes[k] == value(count, k);
        }
        EXPECT_EQ(f.line, count + 1);
        ++count;
    }
    EXPECT_TRUE(all_match);
    ASSERT_FALSE(reader.error()) << reader.error()->message();
    EXPECT_EQ(count, lines);
    EXPECT_EQ(reader.frames_read(), lines);
    EXPECT_GT(buf.bytes_produced(), 10U * 1000U * 1000U);  // ~20 MB went through
    EXPECT_LT(buf.largest_chunk(), 4096U);                 // one line at a time
}

TEST(AmplitudeCsv, WriterRowsReadBack) {
    std::ostringstream out;
    const std::vector<std::uint16_t> a{0, 1, 65535};
    const std::vector<std::uint16_t> b{7, 8, 9};
    ASSERT_TRUE(batdeck::host::write_amplitude_csv_row(out, a));
    ASSERT_TRUE(batdeck::host::write_amplitude_csv_row(out, b));
    EXPECT_EQ(out.str(), "0,1,65535\n7,8,9\n");
    const ReadResult r = read(out.str(), 3);
    ASSERT_FALSE(r.error);
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[0].amplitudes, a);
    EXPECT_EQ(r.frames[1].amplitudes, b);
}

}  // namespace
