// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// One reader for any recording format, chosen at run time (host only): what a replay tool
/// or a replay port holds when the format comes from a command line. It also gives each frame's
/// ground truth when the recording has one: a version-2 log's truth lines, or the FILE.truth.csv
/// beside a CSV opened by path (truth_csv.hpp). A CSV has no time column: when its truth file
/// gives a row's t_s, that is the frame's time (Frame::t_s), as a log's timestamp would be.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "batdeck/host/amplitude_csv.hpp"
#include "batdeck/host/batdeck_log.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/iq_csv.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/truth_csv.hpp"

namespace batdeck::host {

/// The recording formats: amplitude CSV, IQ CSV, batdeck log.
enum class RecordingFormat : std::uint8_t { amplitude_csv, iq_csv, batdeck_log };

/// The command-line spelling: "amp", "iq", "log".
[[nodiscard]] constexpr const char* to_string(RecordingFormat f) noexcept {
    switch (f) {
        case RecordingFormat::amplitude_csv: return "amp";
        case RecordingFormat::iq_csv: return "iq";
        case RecordingFormat::batdeck_log: return "log";
    }
    return "unknown";
}

/// Parses "amp", "iq" or "log"; false (and `out` untouched) for anything else.
[[nodiscard]] constexpr bool recording_format_from(std::string_view s,
                                                   RecordingFormat& out) noexcept {
    if (s == "amp") {
        out = RecordingFormat::amplitude_csv;
    } else if (s == "iq") {
        out = RecordingFormat::iq_csv;
    } else if (s == "log") {
        out = RecordingFormat::batdeck_log;
    } else {
        return false;
    }
    return true;
}

/// AmplitudeCsvReader, IqCsvReader or BatdeckLogReader behind one interface.
class RecordingReader {
public:
    /// `csv_samples` is the sample count N of a CSV (ignored for a batdeck log, whose
    /// header carries it).
    RecordingReader(std::istream& in, std::string name, RecordingFormat format,
                    std::size_t csv_samples, ReaderOptions options = {})
        : reader_(make(in, std::move(name), format, csv_samples, options)) {}

    /// Opens a file; failure is reported by error() (kind cannot_open, line 0). A CSV's ground
    /// truth is read from truth_csv_path(path) when that file exists (see truth()).
    [[nodiscard]] static RecordingReader open(const std::filesystem::path& path,
                                              RecordingFormat format, std::size_t csv_samples,
                                              ReaderOptions options = {}) {
        if (format == RecordingFormat::batdeck_log) {
            return RecordingReader(BatdeckLogReader::open(path, options));
        }
        RecordingReader r =
            format == RecordingFormat::iq_csv
                ? RecordingReader(IqCsvReader::open(path, csv_samples, options))
                : RecordingReader(AmplitudeCsvReader::open(path, csv_samples, options));
        const std::filesystem::path truth = truth_csv_path(path);
        std::error_code ec;
        if (truth != path && std::filesystem::is_regular_file(truth, ec)) {
            (void)r.read_truth_csv(truth, options);
        }
        return r;
    }

    /// Reads the frames' ground truth from the truth CSV `path` (truth_csv.hpp), e.g. for a
    /// CSV read from a stream. False, with error() set, when the file cannot be opened or its
    /// header is malformed; false without an error for a batdeck log, which carries its own.
    /// Call it before the first next().
    [[nodiscard]] bool read_truth_csv(const std::filesystem::path& path,
                                      ReaderOptions options = {}) {
        if (format() == RecordingFormat::batdeck_log) { return false; }
        truth_csv_.emplace(TruthCsvReader::open(path, options));
        if (truth_csv_->error()) {
            own_error_ = truth_csv_->error();
            return false;
        }
        return true;
    }

    /// Reads the next measurement into `frame`; false at the end or on an error (see error()).
    /// A recording that ends without a measurement is refused (kind empty): whoever analyses
    /// it (batdeck-replay, Python) would report a result of nothing.
    [[nodiscard]] bool next(Frame& frame) {
        truth_.reset();
        if (own_error_) { return false; }
        const bool ok = std::visit([&frame](auto& r) { return r.next(frame); }, reader_);
        if (!ok && !inner_error() && frames_read() == 0) {
            own_error_ = ParseError{name(), 0, 0, ParseErrorKind::empty,
                                    "no measurement in the input (empty recording)"};
            return false;
        }
        if (truth_csv_) {
            if (ok) {
                truth_ = truth_csv_->at(frame.index);
                if (!frame.t_s) { frame.t_s = truth_csv_->time_s(); }  // the CSV has no time
            } else if (!inner_error()) {
                (void)truth_csv_->finish(frames_read());  // every frame was returned
            }
            if (truth_csv_->error()) {
                own_error_ = truth_csv_->error();
                truth_.reset();
                refused_ = ok ? 1U : 0U;  // the frame read with a bad truth row is not returned
                return false;
            }
        }
        return ok;
    }
    /// Why reading stopped early, or empty: the recording's error, else its truth file's
    /// (or kind empty: no measurement at all).
    [[nodiscard]] const std::optional<ParseError>& error() const noexcept {
        const std::optional<ParseError>& e = inner_error();
        return e ? e : own_error_;
    }
    /// The ground truth of the frame the last next() returned, if the recording has one for it
    /// (a version-2 log's truth line, or a row of the CSV's FILE.truth.csv).
    [[nodiscard]] const std::optional<LogTruth>& truth() const noexcept {
        if (const auto* log = std::get_if<BatdeckLogReader>(&reader_)) { return log->truth(); }
        return truth_;
    }
    /// True when frames may carry ground truth: a version-2 log, or a CSV with a truth file.
    [[nodiscard]] bool has_truth() const noexcept {
        const LogHeader* h = log_header();
        return truth_csv_.has_value() || (h != nullptr && h->truth);
    }
    /// True when a CSV's truth file names a t_s column: its rows' times are the frames' times.
    [[nodiscard]] bool truth_times() const noexcept {
        return truth_csv_.has_value() && truth_csv_->has_times();
    }
    /// The truth file read beside a CSV, or empty.
    [[nodiscard]] std::string truth_file() const {
        return truth_csv_ ? truth_csv_->name() : std::string();
    }
    /// The format chosen at construction.
    [[nodiscard]] RecordingFormat format() const noexcept {
        return static_cast<RecordingFormat>(reader_.index());
    }
    /// Amplitudes or I/Q.
    [[nodiscard]] SampleKind kind() const noexcept {
        return std::visit([](const auto& r) { return r.kind(); }, reader_);
    }
    /// Samples per frame (a log's header value; the caller's N for a CSV).
    [[nodiscard]] std::size_t samples() const noexcept {
        return std::visit([](const auto& r) { return r.samples(); }, reader_);
    }
    /// Measurements returned by next() so far.
    [[nodiscard]] std::size_t frames_read() const noexcept {
        return std::visit([](const auto& r) { return r.frames_read(); }, reader_) - refused_;
    }
    /// The display name used in messages (usually the path).
    [[nodiscard]] const std::string& name() const noexcept {
        return std::visit([](const auto& r) -> const std::string& { return r.name(); }, reader_);
    }
    /// The batdeck-log header when the format is log and its header was valid; else null.
    [[nodiscard]] const LogHeader* log_header() const noexcept {
        const auto* log = std::get_if<BatdeckLogReader>(&reader_);
        return log != nullptr && log->header_ok() ? &log->header() : nullptr;
    }

private:
    // the alternatives' order is RecordingFormat's
    using Variant = std::variant<AmplitudeCsvReader, IqCsvReader, BatdeckLogReader>;

    explicit RecordingReader(AmplitudeCsvReader r) : reader_(std::move(r)) {}
    explicit RecordingReader(IqCsvReader r) : reader_(std::move(r)) {}
    explicit RecordingReader(BatdeckLogReader r) : reader_(std::move(r)) {}

    static Variant make(std::istream& in, std::string name, RecordingFormat format,
                        std::size_t csv_samples, ReaderOptions options) {
        switch (format) {
            case RecordingFormat::iq_csv:
                return Variant(std::in_place_type<IqCsvReader>, in, std::move(name), csv_samples,
                               options);
            case RecordingFormat::batdeck_log:
                return Variant(std::in_place_type<BatdeckLogReader>, in, std::move(name), options);
            case RecordingFormat::amplitude_csv: break;
        }
        return Variant(std::in_place_type<AmplitudeCsvReader>, in, std::move(name), csv_samples,
                       options);
    }

    [[nodiscard]] const std::optional<ParseError>& inner_error() const noexcept {
        return std::visit(
            [](const auto& r) -> const std::optional<ParseError>& { return r.error(); }, reader_);
    }

    Variant reader_;
    std::optional<TruthCsvReader> truth_csv_;  // a CSV's FILE.truth.csv
    std::optional<LogTruth> truth_;            // of the frame last returned (CSV)
    std::optional<ParseError> own_error_;      // the truth file's first problem, or empty
    std::size_t refused_ = 0;                  // 1: the reader's last frame was not returned
};

}  // namespace batdeck::host
