// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: TruthCsvReader (the FILE.truth.csv beside a CSV recording) on arbitrary
// bytes. Input: one control byte (the recording's frame count 0..63 in its low six bits, the
// line limit in bit 6), then the file. Besides "no crash, no leak, no UB", checks that a truth is
// given only for a frame asked for and at most once, that its indices and distance are in range,
// that an error is sticky and located inside the input (line 0 only for a file without a
// header), that the writer's rows read back the same, and that reading the same input again
// gives the same truths.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "batdeck/host/truth_csv.hpp"
#include "fuzz_support.hpp"

namespace {

std::vector<std::optional<batdeck::host::LogTruth>>
read_all(std::string_view input, std::size_t frames, batdeck::host::ReaderOptions options,
         std::optional<batdeck::host::ParseError>& error) {
    std::istringstream in{std::string(input)};
    batdeck::host::TruthCsvReader reader(in, "fuzz.truth.csv", options);
    std::vector<std::optional<batdeck::host::LogTruth>> out;
    for (std::size_t k = 0; k < frames; ++k) { out.push_back(reader.at(k)); }
    const bool ok = reader.finish(frames);
    BATDECK_FUZZ_CHECK(ok == !reader.error());
    BATDECK_FUZZ_CHECK(!reader.at(frames));  // past the recording: nothing
    error = reader.error();
    return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) { return 0; }
    const std::size_t frames = data[0] & 0x3FU;
    batdeck::host::ReaderOptions options;
    if ((data[0] & 0x40U) != 0) { options.max_line_bytes = 16U + (data[0] & 0x30U); }
    const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);

    std::optional<batdeck::host::ParseError> error;
    const auto truths = read_all(input, frames, options, error);
    for (const auto& t : truths) {
        if (!t) { continue; }
        for (const auto& i : {t->peak_index, t->first_index, t->last_index}) {
            BATDECK_FUZZ_CHECK(!i || *i <= batdeck::host::max_recording_samples);
        }
        BATDECK_FUZZ_CHECK(!t->distance_m ||
                           (std::isfinite(*t->distance_m) && *t->distance_m >= 0.0));
    }
    if (error) {
        if (error->line == 0) {  // only a file without a header line
            BATDECK_FUZZ_CHECK(error->kind == batdeck::host::ParseErrorKind::bad_header,
                               error->message());
            BATDECK_FUZZ_CHECK(error->file == "fuzz.truth.csv" && !error->reason.empty());
        } else {
            batdeck_fuzz::check_error(*error, input, "fuzz.truth.csv");
        }
    }
    // what was read, written with the writer, reads back the same (distances to 0.1 mm)
    std::ostringstream rewritten;
    BATDECK_FUZZ_CHECK(batdeck::host::write_truth_csv_header(rewritten));
    for (std::size_t k = 0; k < truths.size(); ++k) {
        if (!truths[k]) { continue; }
        batdeck::host::TruthCsvRow row;
        row.frame = k;
        row.truth = *truths[k];
        BATDECK_FUZZ_CHECK(batdeck::host::write_truth_csv_row(rewritten, row));
    }
    std::optional<batdeck::host::ParseError> back_error;
    const auto back = read_all(rewritten.str(), frames, {}, back_error);
    BATDECK_FUZZ_CHECK(!back_error, back_error->message());
    for (std::size_t k = 0; k < truths.size(); ++k) {
        BATDECK_FUZZ_CHECK(back[k].has_value() == truths[k].has_value());
        if (!truths[k]) { continue; }
        const batdeck::host::LogTruth& a = *truths[k];
        const batdeck::host::LogTruth& b = *back[k];
        BATDECK_FUZZ_CHECK(a.echo_present == b.echo_present && a.peak_index == b.peak_index &&
                           a.first_index == b.first_index && a.last_index == b.last_index &&
                           a.obstacle == b.obstacle && a.material == b.material);
        BATDECK_FUZZ_CHECK(a.distance_m.has_value() == b.distance_m.has_value());
        if (a.distance_m) {
            BATDECK_FUZZ_CHECK(std::fabs(*a.distance_m - *b.distance_m) <=
                               5.1e-5 * (1.0 + *a.distance_m));
        }
    }
    // deterministic: the same input gives the same truths and the same error
    std::optional<batdeck::host::ParseError> again_error;
    BATDECK_FUZZ_CHECK(read_all(input, frames, options, again_error) == truths);
    BATDECK_FUZZ_CHECK(again_error == error);
    return 0;
}
