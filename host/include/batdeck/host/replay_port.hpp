// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: a sensor port that replays a recording, so host tools run the very
/// `SensingLoop` the firmware runs.
///
/// Its clock is the recording's: a batdeck log's timestamps (relative to the first row), a CSV's
/// truth-file times (Frame::t_s), or frame index x period for a frame without a time (the
/// configuration's whole milliseconds, or the exact period of set_period_s(); after a timed frame
/// the period counts on from that frame's time). The port reads one frame ahead so
/// that `now_us()` at the start of a loop step is the time of the frame that step will read,
/// and the controller gets the real time between measurements. A repeated log timestamp is
/// passed through, and the loop reports that frame as stale; a decreasing one never arrives (the
/// log reader refuses it, bad_timestamp), so the clock never runs back.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "batdeck/core/iq_sample.hpp"
#include "batdeck/hal/measurement.hpp"
#include "batdeck/hal/port.hpp"
#include "batdeck/host/frame.hpp"
#include "batdeck/host/parse_error.hpp"
#include "batdeck/host/recording.hpp"

namespace batdeck::host {

/// A sensor port (hal::IqPort and hal::AmplitudePort) that plays a recording, frame by frame, in
/// the recording's own time.
class ReplayPort {
public:
    /// The reader must outlive the port.
    explicit ReplayPort(RecordingReader& reader) : reader_(&reader) {}

    /// The period of frames without a time, to the microsecond (e.g. 0.208333 s for 4.8 Hz, which
    /// MeasurementConfig's whole milliseconds cannot hold); it wins over the configuration's.
    /// Ignored unless finite and positive.
    void set_period_s(double period_s) {
        if (period_s > 0.0 && period_s < 1e6) {
            exact_period_us_ = static_cast<std::uint64_t>(std::llround(period_s * 1e6));
        }
    }

    /// Accepts a configuration whose sample count and format match the recording, and for a
    /// batdeck log its ODR divider too (a recording cannot be resampled: another divider would
    /// scale every distance), else bad_config; reads the first frame. A log's f_op is its
    /// header's (the sensor's calibrated value, as a real port reports it), whatever the
    /// configuration's nominal f_op; a CSV's is the configuration's.
    hal::PortStatus configure(const hal::MeasurementConfig& c) {
        const SampleKind wanted =
            c.format == hal::SampleFormat::iq ? SampleKind::iq : SampleKind::amplitude;
        if (c.samples != reader_->samples() || wanted != reader_->kind()) {
            return hal::PortStatus::bad_config;
        }
        const LogHeader* header = reader_->log_header();
        if (header != nullptr && header->odr != c.odr) { return hal::PortStatus::bad_config; }
        period_us_ = exact_period_us_ > 0 ? exact_period_us_ : std::uint64_t{c.period_ms} * 1000U;
        f_op_hz_ = header != nullptr ? static_cast<float>(header->f_op_hz) : c.f_op_hz;
        configured_ = true;
        current_ = false;
        first_t_s_.reset();
        last_timed_.reset();
        pending_ = reader_->next(next_);
        next_truth_ = reader_->truth();
        if (pending_) { next_us_ = clock(next_); }
        return hal::PortStatus::ok;
    }

    /// Makes the next frame of the recording current; end_of_data when there is none.
    hal::PortStatus trigger() {
        if (!configured_) { return hal::PortStatus::not_configured; }
        current_ = false;
        if (!pending_) { return hal::PortStatus::end_of_data; }
        std::swap(frame_, next_);
        std::swap(truth_, next_truth_);
        frame_us_ = next_us_;
        current_ = true;
        pending_ = reader_->next(next_);
        next_truth_ = reader_->truth();
        if (pending_) { next_us_ = clock(next_); }
        return hal::PortStatus::ok;
    }

    /// ok when trigger() made a frame current, else timeout (a recording never waits).
    hal::PortStatus wait_ready(std::uint32_t /*timeout_ms*/) const {
        return current_ ? hal::PortStatus::ok : hal::PortStatus::timeout;
    }

    /// Copies the current I/Q frame; wrong_length when the buffer's size differs, timeout without a
    /// frame.
    hal::ReadResult read(std::span<IqSample> out) const { return copy(frame_.iq, out); }
    /// Copies the current amplitude frame; wrong_length when the buffer's size differs, timeout
    /// without a frame.
    hal::ReadResult read(std::span<std::uint16_t> out) const {
        return copy(frame_.amplitudes, out);
    }

    /// The recording's f_op: a log header's, a CSV's from the configuration.
    [[nodiscard]] float operating_frequency_hz() const { return f_op_hz_; }
    /// Time of the frame the next trigger() delivers (or one period after the last one).
    [[nodiscard]] std::uint64_t now_us() const {
        return pending_ ? next_us_ : frame_us_ + period_us_;
    }

    /// The frame delivered by the latest trigger(): its line, index and timestamp.
    [[nodiscard]] const Frame& frame() const { return frame_; }
    /// The ground truth of the frame delivered by the latest trigger(), if the recording has one
    /// (RecordingReader::truth(); the port reads one frame ahead, so ask the port, not the
    /// reader).
    [[nodiscard]] const std::optional<LogTruth>& truth() const { return truth_; }
    /// Seconds since the start of the recording of the latest frame.
    [[nodiscard]] double frame_time_s() const { return static_cast<double>(frame_us_) * 1e-6; }
    /// True when the recording ended cleanly, false when a read error stopped it.
    [[nodiscard]] bool finished_cleanly() const { return !pending_ && !reader_->error(); }
    /// True when the recording has no frame left (cleanly or after a read error).
    [[nodiscard]] bool exhausted() const { return !pending_; }

private:
    // The frame's time: from the first timed frame on, its t_s relative to that frame's (which
    // keeps the time frame index x period gave it); a frame without a time one period per frame
    // after the latest timed one (or index x period before any).
    [[nodiscard]] std::uint64_t clock(const Frame& f) {
        const std::uint64_t untimed =
            last_timed_
                ? last_timed_->second +
                      (static_cast<std::uint64_t>(f.index) - last_timed_->first) * period_us_
                : static_cast<std::uint64_t>(f.index) * period_us_;
        if (!f.t_s) { return untimed; }
        if (!first_t_s_) {
            first_t_s_ = f.t_s;
            anchor_us_ = untimed;
        }
        const double us = std::round((*f.t_s - *first_t_s_) * 1e6);
        const std::uint64_t t = anchor_us_ + (us > 0.0 ? static_cast<std::uint64_t>(us) : 0U);
        last_timed_.emplace(static_cast<std::uint64_t>(f.index), t);
        return t;
    }

    template <class T>
    hal::ReadResult copy(const std::vector<T>& from, std::span<T> out) const {
        if (!current_) { return {hal::PortStatus::timeout, 0, 0}; }
        if (from.size() != out.size()) {
            return {hal::PortStatus::wrong_length, static_cast<std::uint16_t>(from.size()),
                    frame_us_};
        }
        std::copy(from.begin(), from.end(), out.begin());
        return {hal::PortStatus::ok, static_cast<std::uint16_t>(from.size()), frame_us_};
    }

    RecordingReader* reader_;
    Frame frame_{};
    Frame next_{};
    std::optional<LogTruth> truth_{};
    std::optional<LogTruth> next_truth_{};
    std::optional<double> first_t_s_{};
    std::optional<std::pair<std::uint64_t, std::uint64_t>> last_timed_{};  // frame index, us
    std::uint64_t anchor_us_ = 0;  // the first timed frame's time
    std::uint64_t next_us_ = 0;    // of next_
    std::uint64_t exact_period_us_ = 0;
    std::uint64_t period_us_ = 30000;
    std::uint64_t frame_us_ = 0;
    float f_op_hz_ = 50000.0F;
    bool configured_ = false;
    bool pending_ = false;
    bool current_ = false;
};

static_assert(hal::IqPort<ReplayPort>);
static_assert(hal::AmplitudePort<ReplayPort>);

}  // namespace batdeck::host
