// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: IqCsvReader on arbitrary bytes. Input: one control byte (sample count,
// line limit; see fuzz_support.hpp), then the file. Checks frame shapes, error locations, and
// that frames written again with write_iq_csv_row read back identically.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/host/iq_csv.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) { return 0; }
    const batdeck_fuzz::Control ctl = batdeck_fuzz::control(data[0]);
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);

    std::istringstream in{std::string(input)};
    batdeck::host::IqCsvReader reader(in, "fuzz.csv", ctl.samples, ctl.options);
    batdeck::host::Frame frame;
    std::vector<std::vector<batdeck::IqSample>> frames;
    std::ostringstream rewritten;
    std::size_t last_line = 0;
    while (reader.next(frame)) {
        BATDECK_FUZZ_CHECK(frame.kind == batdeck::host::SampleKind::iq);
        BATDECK_FUZZ_CHECK(frame.iq.size() == ctl.samples);
        BATDECK_FUZZ_CHECK(frame.amplitudes.empty());
        BATDECK_FUZZ_CHECK(!frame.t_s.has_value());
        BATDECK_FUZZ_CHECK(frame.index == frames.size());
        BATDECK_FUZZ_CHECK(frame.line > last_line);
        last_line = frame.line;
        frames.push_back(frame.iq);
        BATDECK_FUZZ_CHECK(batdeck::host::write_iq_csv_row(rewritten, frame.iq));
    }
    BATDECK_FUZZ_CHECK(!reader.next(frame));
    if (reader.error()) { batdeck_fuzz::check_error(*reader.error(), input, "fuzz.csv"); }

    std::istringstream again(rewritten.str());
    batdeck::host::IqCsvReader back(again, "again.csv", ctl.samples);
    std::size_t n = 0;
    while (back.next(frame)) {
        BATDECK_FUZZ_CHECK(n < frames.size() && frame.iq == frames[n]);
        ++n;
    }
    BATDECK_FUZZ_CHECK(!back.error(), back.error()->message());
    BATDECK_FUZZ_CHECK(n == frames.size());
    return 0;
}
