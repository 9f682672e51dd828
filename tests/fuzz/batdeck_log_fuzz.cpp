// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: BatdeckLogReader on arbitrary bytes. Input: one control byte (line limit;
// see fuzz_support.hpp; the sample count comes from the header), then the file. Checks that
// frames follow the header (kind, count, finite non-decreasing timestamps), that errors are
// located inside the input, and that BatdeckLogWriter accepts every header and row the reader
// accepted and writes a file that reads back identically (header, timestamps bit for bit,
// values).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "batdeck/host/batdeck_log.hpp"
#include "fuzz_support.hpp"

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) { return 0; }
    const batdeck_fuzz::Control ctl = batdeck_fuzz::control(data[0]);
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);

    std::istringstream in{std::string(input)};
    batdeck::host::BatdeckLogReader reader(in, "fuzz.log", ctl.options);
    batdeck::host::Frame frame;
    std::vector<batdeck::host::Frame> frames;
    if (reader.header_ok()) {
        const batdeck::host::LogHeader& h = reader.header();
        BATDECK_FUZZ_CHECK(batdeck::host::log_header_problem(h).empty(),
                           batdeck::host::log_header_problem(h));
        std::optional<double> last;
        while (reader.next(frame)) {
            BATDECK_FUZZ_CHECK(frame.kind == h.kind);
            BATDECK_FUZZ_CHECK(frame.samples() == h.samples);
            BATDECK_FUZZ_CHECK(h.kind == batdeck::host::SampleKind::iq ? frame.amplitudes.empty()
                                                                       : frame.iq.empty());
            BATDECK_FUZZ_CHECK(frame.t_s.has_value() && std::isfinite(*frame.t_s));
            BATDECK_FUZZ_CHECK(!last || *frame.t_s >= *last);
            BATDECK_FUZZ_CHECK(frame.index == frames.size());
            last = frame.t_s;
            frames.push_back(frame);
        }
    } else {
        BATDECK_FUZZ_CHECK(reader.error().has_value());  // no header without a reason
        BATDECK_FUZZ_CHECK(!reader.next(frame));
    }
    BATDECK_FUZZ_CHECK(!reader.next(frame));
    if (reader.error()) { batdeck_fuzz::check_error(*reader.error(), input, "fuzz.log"); }
    if (!reader.header_ok()) { return 0; }

    // round trip through the writer
    std::stringstream file;
    batdeck::host::BatdeckLogWriter writer(file, reader.header());
    BATDECK_FUZZ_CHECK(writer.status() == batdeck::host::WriteStatus::ok);
    for (const batdeck::host::Frame& f : frames) {
        BATDECK_FUZZ_CHECK(writer.write(f) == batdeck::host::WriteStatus::ok);
    }
    batdeck::host::BatdeckLogReader back(file, "again.log");
    BATDECK_FUZZ_CHECK(back.header_ok(), back.error()->message());
    BATDECK_FUZZ_CHECK(back.header() == reader.header());
    std::size_t n = 0;
    while (back.next(frame)) {
        BATDECK_FUZZ_CHECK(n < frames.size());
        BATDECK_FUZZ_CHECK(same_bits(*frame.t_s, *frames[n].t_s));
        BATDECK_FUZZ_CHECK(frame.amplitudes == frames[n].amplitudes);
        BATDECK_FUZZ_CHECK(frame.iq == frames[n].iq);
        ++n;
    }
    BATDECK_FUZZ_CHECK(!back.error(), back.error()->message());
    BATDECK_FUZZ_CHECK(n == frames.size());
    return 0;
}
