// SPDX-License-Identifier: Apache-2.0
// IQ CSV reader: 2N int16 per line in SonicLib order q0,i0,q1,i1,...

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/host/iq_csv.hpp"
#include "host/format_test_support.hpp"

namespace {

using batdeck::IqSample;
using batdeck::host::Frame;
using batdeck::host::IqCsvReader;
using batdeck::host::ParseErrorKind;
using batdeck::host::SampleKind;
using batdeck_test::drain;
using batdeck_test::expect_error;
using batdeck_test::ReadResult;

ReadResult read(const std::string& text, std::size_t samples) {
    std::istringstream in(text);
    IqCsvReader reader(in, "iq.csv", samples);
    return drain(reader);
}

TEST(IqCsv, ReadsQThenI) {
    const ReadResult r = read("1,-2,3,-4\n-32768,32767,0,0,\n", 2);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[0].kind, SampleKind::iq);
    EXPECT_EQ(r.frames[0].iq, (std::vector<IqSample>{{1, -2}, {3, -4}}));
    EXPECT_EQ(r.frames[0].iq[0].q, 1);  // the first value of a pair is Q (ch_iq_sample_t)
    EXPECT_EQ(r.frames[0].iq[0].i, -2);
    EXPECT_EQ(r.frames[1].iq, (std::vector<IqSample>{{-32768, 32767}, {0, 0}}));
    EXPECT_TRUE(r.frames[0].amplitudes.empty());
    EXPECT_EQ(r.frames[1].samples(), 2U);
    EXPECT_EQ(r.frames[1].line, 2U);
}

TEST(IqCsv, LexicalToleranceAsTheAmplitudeCsv) {
    const ReadResult r = read("# q,i pairs\r\n\r\n 5 , -6 ,\r\n7,8", 1);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 2U);
    EXPECT_EQ(r.frames[0].iq, (std::vector<IqSample>{{5, -6}}));
    EXPECT_EQ(r.frames[1].iq, (std::vector<IqSample>{{7, 8}}));
    EXPECT_TRUE(read("", 340).frames.empty());
    EXPECT_FALSE(read("", 340).error);
}

TEST(IqCsv, FullFrameOf340Pairs) {
    const std::string row = batdeck_test::csv_row(680, [](std::size_t k) {
        const int v = static_cast<int>(k);
        return k % 2 == 0 ? v : -v;
    });
    const ReadResult r = read(row + "\n", 340);
    ASSERT_FALSE(r.error) << r.error->message();
    ASSERT_EQ(r.frames.size(), 1U);
    ASSERT_EQ(r.frames[0].iq.size(), 340U);
    EXPECT_EQ(r.frames[0].iq[339].q, 678);
    EXPECT_EQ(r.frames[0].iq[339].i, -679);
}

TEST(IqCsv, OutOfRange) {
    expect_error(read("0,32768\n", 1), 1, 3, ParseErrorKind::out_of_range,
                 "value 32768 out of range -32768..32767");
    expect_error(read("-32769,0\n", 1), 1, 1, ParseErrorKind::out_of_range,
                 "value -32769 out of range -32768..32767");
}

TEST(IqCsv, NonNumeric) {
    expect_error(read("1,2\n3,i4\n", 1), 2, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found 'i4'");
    expect_error(read("1,-\n", 1), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '-'");
    expect_error(read("1,--2\n", 1), 1, 3, ParseErrorKind::not_a_number,
                 "expected an integer, found '--2'");
}

TEST(IqCsv, WrongCountNamesPairs) {
    expect_error(read("1,2,3\n", 2), 1, 6, ParseErrorKind::wrong_count,
                 "expected 4 values (2 I/Q pairs), found 3");
    expect_error(read("1,2,3,4,5,6\n", 2), 1, 9, ParseErrorKind::wrong_count,
                 "expected 4 values (2 I/Q pairs), found 6");
    expect_error(read("1,2,3\n", 1), 1, 5, ParseErrorKind::wrong_count,
                 "expected 2 values (1 I/Q pair), found 3");
}

TEST(IqCsv, Truncated) {
    expect_error(read("1,2,3,4\n1,2,3", 2), 2, 6, ParseErrorKind::truncated_line,
                 "truncated line: expected 4 values (2 I/Q pairs), found 3 before the end of the "
                 "file");
    // cut right after a minus sign
    expect_error(read("1,2,3,-", 2), 1, 7, ParseErrorKind::truncated_line,
                 "truncated line: expected 4 values (2 I/Q pairs), found 3 before the end of the "
                 "file");
}

TEST(IqCsv, StreamsWithoutReallocating) {
    std::stringstream text;
    for (int line = 0; line < 10000; ++line) {
        text << line % 32768 << ',' << -(line % 32768) << ",0,1\n";
    }
    IqCsvReader reader(text, "generated.csv", 2);
    Frame f;
    int count = 0;
    const IqSample* storage = nullptr;
    while (reader.next(f)) {
        if (count == 0) { storage = f.iq.data(); }
        ASSERT_EQ(f.iq.data(), storage);
        ASSERT_EQ(f.iq[0].q, count % 32768);
        ASSERT_EQ(f.iq[0].i, -(count % 32768));
        ++count;
    }
    ASSERT_FALSE(reader.error()) << reader.error()->message();
    EXPECT_EQ(count, 10000);
}

TEST(IqCsv, WriterRowsReadBack) {
    std::ostringstream out;
    const std::vector<IqSample> a{{-32768, 32767}, {0, -1}};
    ASSERT_TRUE(batdeck::host::write_iq_csv_row(out, a));
    EXPECT_EQ(out.str(), "-32768,32767,0,-1\n");
    const ReadResult r = read(out.str(), 2);
    ASSERT_FALSE(r.error);
    ASSERT_EQ(r.frames.size(), 1U);
    EXPECT_EQ(r.frames[0].iq, a);
}

TEST(IqCsv, OpenMissingFile) {
    auto reader = IqCsvReader::open("/nonexistent/batdeck/iq.csv", 340);
    Frame f;
    EXPECT_FALSE(reader.next(f));
    ASSERT_TRUE(reader.error());
    EXPECT_EQ(reader.error()->kind, ParseErrorKind::cannot_open);
    EXPECT_EQ(reader.error()->message(),
              "/nonexistent/batdeck/iq.csv: cannot open: No such file or directory");
}

}  // namespace
