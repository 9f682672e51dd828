// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: AmplitudeCsvReader on arbitrary bytes. Input: one control byte (sample
// count, line limit; see fuzz_support.hpp), then the file. Besides "no crash, no leak, no
// UB", checks that every frame has the asked shape, that errors are located inside the input,
// and that the frames read back identically once written with write_amplitude_csv_row.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "batdeck/host/amplitude_csv.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) { return 0; }
    const batdeck_fuzz::Control ctl = batdeck_fuzz::control(data[0]);
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);

    std::istringstream in{std::string(input)};
    batdeck::host::AmplitudeCsvReader reader(in, "fuzz.csv", ctl.samples, ctl.options);
    batdeck::host::Frame frame;
    std::vector<std::vector<std::uint16_t>> frames;
    std::ostringstream rewritten;
    std::size_t last_line = 0;
    while (reader.next(frame)) {
        BATDECK_FUZZ_CHECK(frame.kind == batdeck::host::SampleKind::amplitude);
        BATDECK_FUZZ_CHECK(frame.amplitudes.size() == ctl.samples);
        BATDECK_FUZZ_CHECK(frame.iq.empty());
        BATDECK_FUZZ_CHECK(!frame.t_s.has_value());
        BATDECK_FUZZ_CHECK(frame.index == frames.size());
        BATDECK_FUZZ_CHECK(frame.line > last_line);
        last_line = frame.line;
        frames.push_back(frame.amplitudes);
        BATDECK_FUZZ_CHECK(batdeck::host::write_amplitude_csv_row(rewritten, frame.amplitudes));
    }
    BATDECK_FUZZ_CHECK(!reader.next(frame));  // sticky end
    if (reader.error()) { batdeck_fuzz::check_error(*reader.error(), input, "fuzz.csv"); }

    // what was read, written again, reads back the same (default limits: rows may be longer)
    std::istringstream again(rewritten.str());
    batdeck::host::AmplitudeCsvReader back(again, "again.csv", ctl.samples);
    std::size_t n = 0;
    while (back.next(frame)) {
        BATDECK_FUZZ_CHECK(n < frames.size() && frame.amplitudes == frames[n]);
        ++n;
    }
    BATDECK_FUZZ_CHECK(!back.error(), back.error()->message());
    BATDECK_FUZZ_CHECK(n == frames.size());
    return 0;
}
