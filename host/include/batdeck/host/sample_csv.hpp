// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// The reader of the two sample CSVs (host only): one measurement per line, N amplitudes
/// (amplitude_csv.hpp, AmplitudeCsvReader) or N Q/I pairs (iq_csv.hpp, IqCsvReader), with the
/// lexical rules of detail/text.hpp. One class for both: the kind only changes what a row holds.

#include <cstddef>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "batdeck/host/detail/text.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/text_reader.hpp"

namespace batdeck::host {

/// Streams the frames of a CSV of one sample kind; memory stays constant whatever the file's
/// size. Named by its kinds: AmplitudeCsvReader and IqCsvReader. An empty file is not an error
/// (error() stays empty; host::RecordingReader refuses a recording without a measurement).
///
///     auto reader = AmplitudeCsvReader::open("flight.csv", 340);
///     Frame frame;
///     while (reader.next(frame)) { use(frame.amplitudes); }
///     if (reader.error()) { std::cerr << reader.error()->message() << '\n'; }
template <SampleKind Kind>
class SampleCsvReader : public TextReader<SampleCsvReader<Kind>> {
public:
    /// Reads `in` (which must outlive the reader); `name` is used in messages. `samples` is N,
    /// the amplitudes or I/Q pairs of a measurement (an I/Q row holds 2N integers); a count
    /// outside 1..max_recording_samples is reported by error() and yields no frame.
    SampleCsvReader(std::istream& in, std::string name, std::size_t samples,
                    ReaderOptions options = {})
        : SampleCsvReader(detail::ReaderCore(in, std::move(name), options), samples) {}

    /// Opens a file; a file that cannot be opened is reported by error() (kind cannot_open,
    /// line 0), never thrown. (It hides TextReader::open: a CSV needs its sample count.)
    [[nodiscard]] static SampleCsvReader open(const std::filesystem::path& path,
                                              std::size_t samples, ReaderOptions options = {}) {
        return SampleCsvReader(detail::ReaderCore::open(path, options), samples);
    }

    /// Reads the next measurement into `frame` (of kind(), `samples()` values or pairs, no
    /// timestamp). False at the end of the file or on the first error (then error() is set);
    /// every later call returns false too.
    [[nodiscard]] bool next(Frame& frame) {
        std::string_view line;
        bool terminated = true;
        if (!core_.next_row(line, terminated)) { return false; }
        detail::FieldScanner fields(line);
        const std::size_t line_no = core_.lines.line_number();
        if (!detail::parse_values(core_, fields, line_no, terminated, Kind, samples_, frame)) {
            return false;
        }
        frame.index = core_.frames++;
        frame.line = line_no;
        frame.t_s.reset();
        return true;
    }

    /// Amplitudes or I/Q: the reader's kind.
    [[nodiscard]] static constexpr SampleKind kind() noexcept { return Kind; }
    /// Samples per measurement N, as given to the constructor.
    [[nodiscard]] std::size_t samples() const noexcept { return samples_; }
    /// Measurements returned by next() so far.
    [[nodiscard]] std::size_t frames_read() const noexcept { return core_.frames; }

private:
    using TextReader<SampleCsvReader>::core_;

    SampleCsvReader(detail::ReaderCore core, std::size_t samples)
        : TextReader<SampleCsvReader>(std::move(core)), samples_(samples) {
        detail::check_sample_count(core_, samples_);
    }

    std::size_t samples_;
};

}  // namespace batdeck::host
