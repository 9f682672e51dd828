// SPDX-License-Identifier: Apache-2.0
// batdeck_m4_cost: the instruction-count image. Runs each component of the reference chain, the
// reference pipeline (M4 kernel and portable loop, on I/Q and on the same scenes as on-sensor
// amplitudes), the controller, pipeline + controller and a
// plain hand-written float loop of the same chain over the golden frames, then the adaptive
// pipeline + controller over the adaptive golden sequence (first frame, start-up, steady state),
// each region between two marker stores that the QEMU plugin (insn_count_plugin.c) uses to count
// the instructions executed in between. scripts/m4-cost.sh builds and runs it and prints the
// table.
//
// Without the plugin it is an ordinary test image: it checks that the kernels and the portable
// loops agree on every frame and exits 0 if so.

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "batdeck/batdeck.hpp"
#include "batdeck/dsp/kernels/packed_adaptive.hpp"
#include "batdeck/dsp/kernels/packed_bands.hpp"
#include "batdeck/profile/cortex_m4.hpp"
#include "golden/adaptive_world.hpp"
#include "golden/golden_vectors.hpp"
#include "pitch_catch_cost.hpp"
#include "semihosting.hpp"
#include "spatial_port.hpp"
#include "startup.hpp"

// The marker array the plugin watches (base=<its address>): a store to element id opens region
// id, a store to element 0 closes it.
extern "C" {
volatile std::uint32_t batdeck_cost_markers[64];
__attribute__((noinline, used)) void batdeck_cost_mark(std::uint32_t id) {
    batdeck_cost_markers[id] = 0U;
}
}

namespace {

using batdeck::IqSample;
using batdeck::Mag16;
using batdeck::image::Line;
constexpr std::size_t N = 340;
constexpr std::size_t R = batdeck::paper_ringdown_samples;
constexpr std::size_t T = N - R;  // tracked samples
constexpr std::size_t none = static_cast<std::size_t>(-1);

enum Region : std::uint32_t {
    calibration = 1,
    r_magnitude_portable,
    r_magnitude_m4,
    r_ema_portable,
    r_ema_m4,
    ranging,
    controller_step,
    pipeline_kernel,
    pipeline_portable,
    pipeline_and_controller,
    plain_float_loop,
    plain_float_loop_and_controller,
    first_frame_pipeline_and_controller,
    frame_checks,
    adaptive_first_frame,
    adaptive_calibration,
    adaptive_steady,
    adaptive_pipeline_steady,
    adaptive_portable_steady,
    adaptive_rejected,
    adaptive_amplitudes,
    adaptive_residual,
    adaptive_magnitude,
    adaptive_prefilter,
    adaptive_template,
    adaptive_bands,
    harsh_startup,
    harsh_steady,
    adaptive_template_alternate,
    adaptive_bands_alternate,
    amplitude_pipeline_kernel,
    amplitude_pipeline_and_controller,
    amplitude_pipeline_portable,
    spatial_reference_all,
    spatial_reference_computed,
    spatial_adaptive_startup,
    spatial_adaptive_all,
    spatial_fusion,
    spatial_adaptive_computed,
    spatial_pitch_catch,
    region_end
};

constexpr const char* region_names[region_end] = {
    "",
    "calibration (empty call)",
    "magnitude: SqrtfMagnitude + to_mag16 (portable)",
    "magnitude: SMUAD + VSQRT + VCVT.U16 #1 (m4::mag16_pair)",
    "EMA: SlowTimeEma<Mag16,320,3>::update (portable)",
    "EMA: packed SMMLAR/SMMULR (packed ema_pair)",
    "ranging: FirstPeakRanger + crossing_detection",
    "controller step: OaController",
    "pipeline: reference_pipeline::process (M4 kernel)",
    "pipeline: reference_pipeline::process_portable",
    "pipeline + controller (reference, M4 kernel)",
    "plain float loop of the chain (baseline)",
    "plain float loop + controller (baseline)",
    "first frame after reset: pipeline + controller",
    "frame checks: check_frame",
    "adaptive + controller: first frame after reset",
    "adaptive + controller: start-up (calibration, frames 2-48)",
    "adaptive + controller: steady state",
    "adaptive_pipeline::process alone: steady state",
    "adaptive_pipeline::process_portable alone: steady state",
    "adaptive + controller: rejected frame",
    "adaptive + controller: on-sensor amplitudes, steady state",
    "adaptive: residual magnitude (iq - template) + EMA, samples 0-63 (residual_ema_groups)",
    "adaptive: sqrtf magnitude + EMA, samples 64-339 (sqrtf_ema_groups)",
    "adaptive: band maxima, 43 bands (kernels::band_maxima: one LDM per pair of bands)",
    "adaptive: ringdown template EMA, 64 samples (RingdownTemplate::learn)",
    "adaptive: band peaks + thresholds, 43 bands (BandPeakTracker::update)",
    "adaptive + controller: burst stream, start-up hover (frames 1-48)",
    "adaptive + controller: burst stream, steady state (bursts in 25 % of frames)",
    "adaptive: ringdown template EMA, half window, 32 samples (RingdownTemplate::learn_alternate, "
    "steady state)",
    "adaptive: band peaks + thresholds, half of the bands (BandPeakTracker::update_alternate, "
    "steady state)",
    "pipeline: reference_pipeline::process (on-sensor amplitudes, uint16)",
    "pipeline + controller (reference, on-sensor amplitudes)",
    "pipeline: reference_pipeline::process_portable (on-sensor amplitudes, uint16)",
    "spatial: 4 x reference_pipeline + 4 ToF + picture + DirectionController, all 4 in the period",
    "spatial: the computed schedule (1 sensor per period) + 4 ToF + picture + controller",
    "spatial: 4 x adaptive_pipeline + 4 ToF + picture + controller, start-up hover",
    "spatial: 4 x adaptive_pipeline + 4 ToF + picture + DirectionController, all 4 in the period",
    "spatial: fusion alone (4 + 4 picture updates, DirectionController)",
    "spatial: the computed schedule with adaptive_pipeline (1 sensor per period) + 4 ToF + "
    "picture + controller",
    "spatial: pitch-catch (1 transmitter + its listener per period, bistatic fusion) + 4 ToF + "
    "picture (4 pairs more) + controller",
};

template <class F>
__attribute__((always_inline)) inline void measure(std::uint32_t id, F&& f) {
    batdeck_cost_mark(id);
    f();
    batdeck_cost_mark(0);
}

// A plain hand-written float loop of the same chain (what one writes first): float magnitudes,
// a float slow-time EMA with a division, the threshold test. Not bit-identical to batdeck's
// Mag16 chain; here only for its cost.
struct PlainFloatChain {
    std::array<float, T> y{};
    bool seeded = false;

    __attribute__((noinline)) std::size_t run(const IqSample* frame) {
        std::size_t first = none;
        for (std::size_t j = 0; j < T; ++j) {
            const auto i = static_cast<float>(frame[R + j].i);
            const auto q = static_cast<float>(frame[R + j].q);
            const float m = std::sqrt(i * i + q * q);
            const float v = seeded ? y[j] + (m - y[j]) / 3.0F : m;
            y[j] = v;
            if (first == none && v > batdeck::paper_threshold) { first = j; }
        }
        seeded = true;
        return first;
    }
};

batdeck::control::RangeMeasurement plain_measurement(std::size_t first) {
    if (first == none) { return batdeck::control::RangeMeasurement::free_range(); }
    const float k = static_cast<float>(first + R) - 4.0F;
    return batdeck::control::RangeMeasurement::obstacle_at(k > 0.0F ? k * 0.01372F : 0.0F);
}

__attribute__((noinline)) void empty_work(void*) { __asm__ volatile("" ::: "memory"); }

__attribute__((noinline)) void magnitudes_portable(const IqSample* f, Mag16* out) {
    const batdeck::SqrtfMagnitude magnitude{};
    for (std::size_t j = 0; j < T; ++j) { out[j] = batdeck::to_mag16(magnitude(f[R + j])); }
}

__attribute__((noinline)) void magnitudes_m4(const IqSample* f, Mag16* out) {
    for (std::size_t j = 0; j < T; j += 2) {
        std::uint32_t w[2];
        std::memcpy(w, f + R + j, sizeof w);
        std::uint32_t a;
        std::uint32_t b;
        batdeck::m4::mag16_pair(batdeck::m4::iq_square_sum(w[0]), batdeck::m4::iq_square_sum(w[1]),
                                a, b);
        out[j] = static_cast<Mag16>(a);
        out[j + 1] = static_cast<Mag16>(b);
    }
}

__attribute__((noinline)) void ema_portable(batdeck::SlowTimeEma<Mag16, T, 3>& ema,
                                            const Mag16* x) {
    for (std::size_t j = 0; j < T; ++j) { (void)ema(j, x[j]); }
    ema.end_frame();
}

__attribute__((noinline)) void ema_m4(Mag16* state, const Mag16* x) {
    for (std::size_t j = 0; j < T; j += 2) {
        std::uint32_t yy;
        std::memcpy(&yy, state + j, sizeof yy);
        yy = batdeck::packed::kdetail::ema_pair<3>(yy, x[j], x[j + 1]);
        std::memcpy(state + j, &yy, sizeof yy);
    }
}

__attribute__((noinline)) batdeck::Detection range(std::span<const Mag16, T> filtered,
                                                   const batdeck::PipelineSettings& s) {
    const Mag16 thr = batdeck::threshold_as<Mag16>(s.threshold);
    const std::size_t first = batdeck::FirstPeakRanger<Mag16>{thr}(filtered);
    return batdeck::crossing_detection<Mag16>(filtered, first, R, thr, s);
}

struct State {
    batdeck::reference_pipeline kernel;
    batdeck::reference_pipeline portable;
    batdeck::reference_pipeline headline;
    batdeck::control::OaController controller{1};
    batdeck::control::OaController headline_controller{1};
    batdeck::control::OaController plain_controller{1};
    batdeck::SlowTimeEma<Mag16, T, 3> ema;
    alignas(4) std::array<Mag16, T> ema_state{};
    alignas(4) std::array<Mag16, T> mags{};
    PlainFloatChain plain;
    alignas(4) std::array<IqSample, N> frame{};
    // the same scenes as on-sensor amplitudes (floor |iq|, what CH_OUTPUT_AMP delivers)
    batdeck::reference_pipeline amplitude;
    batdeck::reference_pipeline amplitude_portable;
    batdeck::reference_pipeline amplitude_headline;
    batdeck::control::OaController amplitude_controller{1};
    alignas(4) std::array<std::uint16_t, N> amplitudes{};
};

// The adaptive pipeline + controller over the adaptive golden sequence, in order (its state
// carries from frame to frame), with the sequence's resets and settings changes. Each frame is
// measured in the region of its phase: the first frame after a reset (it seeds every filter), the
// start-up hover (ringdown calibration, then band calibration: 48 valid frames), steady state.
// A second pipeline runs process_portable() on the same frames; both must agree on every frame.
struct AdaptiveState {
    batdeck::adaptive_pipeline headline;
    batdeck::adaptive_pipeline alone;
    batdeck::adaptive_pipeline portable;
    batdeck::control::OaController controller{1};
    alignas(4) std::array<IqSample, N> frame{};
    alignas(4) std::array<std::uint16_t, N> amplitudes{};
    // copies of the pipeline's stages for the component regions
    batdeck::RingdownTemplate<64> ringdown;
    batdeck::BandPeakTracker<N, 8> bands;
    alignas(4) std::array<Mag16, N> filtered{};
    std::uint32_t maxima[batdeck::BandPeakTracker<N, 8>::pair_words] = {};
};

// The stages of a steady-state frame, each on a copy of the pipeline's state (the measured
// pipelines are not touched): the window's residual loop, the |iq| loop of the rest, the band
// maxima, the template's EMA, the band update (a frame with nothing detected
// takes all of them).
void adaptive_components(AdaptiveState& st, std::span<const IqSample> frame) {
    namespace k4 = batdeck::packed;
    std::memcpy(st.filtered.data(), st.alone.filtered_values().data(), sizeof st.filtered);
    st.ringdown = st.alone.ringdown_template();
    st.bands = st.alone.noise_peaks();
    measure(adaptive_residual, [&] {
        k4::residual_ema_groups<3, 16>(st.frame.data(), st.ringdown.values().data(),
                                       st.filtered.data());
    });
    measure(adaptive_magnitude,
            [&] { k4::sqrtf_ema_groups<3, 69>(st.frame.data() + 64, st.filtered.data() + 64); });
    volatile bool done = false;  // the pipeline's band maxima (its search tests the thresholds)
    measure(adaptive_prefilter,
            [&] { done = batdeck::kernels::band_maxima<N>(st.filtered.data(), st.maxima); });
    (void)done;
    const batdeck::RingdownTemplate<64> ringdown = st.ringdown;
    const batdeck::BandPeakTracker<N, 8> bands = st.bands;
    measure(adaptive_template, [&] { st.ringdown.learn(frame); });
    measure(adaptive_bands, [&] { st.bands.update(st.filtered, N, st.maxima); });
    // the steady state's amortised forms: one half each (the halves alternate from frame to frame)
    st.ringdown = ringdown;
    st.bands = bands;
    measure(adaptive_template_alternate, [&] { st.ringdown.learn_alternate(frame); });
    measure(adaptive_bands_alternate,
            [&] { st.bands.update_alternate(st.filtered, N, st.maxima); });
}

void apply(batdeck::adaptive_pipeline& p, const batdeck::golden::AdaptiveInput& in) {
    using batdeck::golden::AdaptiveAction;
    if (in.reset != 0U) { p.reset(); }
    switch (static_cast<AdaptiveAction>(in.action)) {
        case AdaptiveAction::reconfigure: {
            batdeck::AdaptiveSettings a;
            a.peak_spreads = 1.6F;
            a.cfar_spreads = 2.5F;
            a.min_threshold = 2500.0F;
            (void)p.configure(a);
            break;
        }
        case AdaptiveAction::set_threshold: (void)p.set_threshold(7000.0F); break;
        case AdaptiveAction::defaults:
            (void)p.configure(batdeck::PipelineSettings{});
            (void)p.configure(batdeck::AdaptiveSettings{});
            break;
        default: break;
    }
}

bool same(const batdeck::Detection& a, const batdeck::Detection& b) {
    return a.status == b.status && a.target == b.target && a.index == b.index &&
           std::memcmp(&a.distance_m, &b.distance_m, sizeof(float)) == 0 &&
           std::memcmp(&a.amplitude, &b.amplitude, sizeof(float)) == 0;
}

unsigned adaptive_costs(std::uint32_t& worst_stack) {
    namespace golden = batdeck::golden;
    AdaptiveState st;  // constructed here: firmware runs no global constructors
    unsigned mismatches = 0;
    unsigned since_reset = 0;         // valid frames since the last reset
    constexpr unsigned startup = 10;  // AdaptiveSettings::calibration_frames
    for (std::uint32_t k = 0; k < golden::adaptive_frame_count; ++k) {
        const golden::AdaptiveInput& in = golden::adaptive_inputs[k];
        std::memcpy(st.frame.data(), golden::adaptive_frames[k], sizeof st.frame);
        apply(st.headline, in);
        apply(st.alone, in);
        apply(st.portable, in);
        if (in.reset != 0U) { since_reset = 0; }
        const bool rejected = golden::adaptive_expected[k].detection.status != 0;
        const std::span<const IqSample> frame(st.frame.data(), in.length);
        const float dt = std::bit_cast<float>(in.dt_bits);

        if (static_cast<golden::AdaptiveAction>(in.action) == golden::AdaptiveAction::amplitudes) {
            const batdeck::ExactMagnitude magnitude{};
            for (std::size_t j = 0; j < N; ++j) { st.amplitudes[j] = magnitude(st.frame[j]); }
            const std::span<const std::uint16_t> amp(st.amplitudes.data(), in.length);
            batdeck::Detection d{};
            measure(adaptive_amplitudes, [&] {
                d = st.headline.process(amp);
                (void)st.controller(d, dt);
            });
            (void)st.alone.process(amp);
            mismatches += same(d, st.portable.process(amp)) ? 0U : 1U;
            ++since_reset;
            continue;
        }

        const std::uint32_t region = rejected                ? adaptive_rejected
                                     : since_reset == 0      ? adaptive_first_frame
                                     : since_reset < startup ? adaptive_calibration
                                                             : adaptive_steady;
        batdeck::image::paint_stack(4);
        const std::uint32_t* const sp = batdeck::image::current_sp();
        batdeck::Detection d{};
        measure(region, [&] {
            d = st.headline.process(frame);
            (void)st.controller(d, dt);
        });
        const std::uint32_t used = static_cast<std::uint32_t>(
            reinterpret_cast<const char*>(sp) -
            reinterpret_cast<const char*>(batdeck::image::stack_low_water()));
        worst_stack = used > worst_stack ? used : worst_stack;

        batdeck::Detection a{};
        batdeck::Detection p{};
        if (region == adaptive_steady) {
            adaptive_components(st, frame);
            measure(adaptive_pipeline_steady, [&] { a = st.alone.process(frame); });
            measure(adaptive_portable_steady, [&] { p = st.portable.process_portable(frame); });
        } else {
            a = st.alone.process(frame);
            p = st.portable.process_portable(frame);
        }
        if (!same(d, a) || !same(d, p)) {
            Line()
                .str("MISMATCH: adaptive kernels and portable loops differ on frame ")
                .u32(k)
                .print();
            ++mismatches;
        }
        since_reset += rejected ? 0U : 1U;
    }
    return mismatches;
}

// The burst stream: the adaptive golden sequence's synthetic world (3.5k AU floor, 40-sample
// ringdown) with random scenes, harsher than the sequence: a start-up hover of 48 frames without
// echoes, then frames with an echo in two of three (anywhere in the frame, 2k-42k AU) and a
// motor-noise burst in one of four (10-130 samples at 1-2.6 x the noise). The adaptive pipeline +
// controller runs every frame in order (region harsh_startup for the hover, harsh_steady after
// it); a second pipeline runs process_portable() on the same frames and must agree.
struct HarshState {
    batdeck::adaptive_pipeline headline;
    batdeck::adaptive_pipeline portable;
    batdeck::control::OaController controller{1};
    batdeck::golden::AdaptiveWorld world{0xB0257ULL};
    batdeck::control::Pcg32 rng{0xB0257ULL, 0x5CE7EULL};
    alignas(4) std::array<IqSample, N> frame{};
};

constexpr std::uint32_t harsh_frames = 48 + 1000;

unsigned harsh_costs(std::uint32_t& worst_stack) {
    HarshState st;  // constructed here: firmware runs no global constructors
    unsigned mismatches = 0;
    const auto below = [&](std::uint32_t n) { return st.rng() % n; };
    for (std::uint32_t k = 0; k < harsh_frames; ++k) {
        const bool hover = k < 48;
        const batdeck::golden::AdaptiveScene sc = batdeck::golden::random_scene(below, !hover);
        st.world(st.frame, sc);
        const std::span<const IqSample> frame(st.frame);
        batdeck::image::paint_stack(4);
        const std::uint32_t* const sp = batdeck::image::current_sp();
        batdeck::Detection d{};
        measure(hover ? harsh_startup : harsh_steady, [&] {
            d = st.headline.process(frame);
            (void)st.controller(d, 0.030F);
        });
        const std::uint32_t used = static_cast<std::uint32_t>(
            reinterpret_cast<const char*>(sp) -
            reinterpret_cast<const char*>(batdeck::image::stack_low_water()));
        worst_stack = used > worst_stack ? used : worst_stack;
        if (!same(d, st.portable.process_portable(frame))) {
            Line()
                .str("MISMATCH: adaptive kernels and portable loops differ on burst frame ")
                .u32(k)
                .print();
            ++mismatches;
        }
    }
    return mismatches;
}

// Issue 13: four ICU-30201s (SensorArray, one pipeline each, the cross-talk gates), the
// Multi-ranger's four ToF ranges, the obstacle picture and the direction-aware controller in one
// 30 ms period. `all_together` makes every sensor measure in the period: the worst case of any
// schedule (on one f_op the computed schedule fires one sensor per period, the forward one in two of
// three; measured too). The
// port (spatial_port.hpp) hands each sensor its frame of the period (a memcpy standing in for
// the SPI DMA).

template <class Pipeline>
struct SpatialDeck {
    using Array = batdeck::hal::SensorArray<spatial::Port, Pipeline, 4>;
    std::uint64_t clock = 1'000'000;
    spatial::Port ports[4];
    Pipeline pipelines[4];
    alignas(4) std::array<IqSample, N> buffer{};  // the DMA target, shared by the sensors
    alignas(4) std::array<IqSample, N> frames[4]{};
    Array array;
    batdeck::control::ObstaclePicture<8> picture;
    batdeck::control::DirectionController controller{1};

    SpatialDeck()
        : array({&ports[0], &ports[1], &ports[2], &ports[3]},
                {&pipelines[0], &pipelines[1], &pipelines[2], &pipelines[3]},
                std::span<IqSample>(buffer)) {
        for (std::size_t i = 0; i < 4; ++i) {
            ports[i].next = frames[i].data();
            ports[i].clock = &clock;
        }
    }
    bool start(batdeck::hal::ScheduleMode mode) {
        constexpr batdeck::hal::SensorMount x4[4] = {{0.0F, 0.02F, 0.0F, 50000.0F},
                                                     {90.0F, 0.0F, 0.02F, 50000.0F},
                                                     {180.0F, -0.02F, 0.0F, 50000.0F},
                                                     {-90.0F, 0.0F, -0.02F, 50000.0F}};
        batdeck::hal::ArraySettings a;
        a.schedule.mode = mode;
        if (array.start(x4, 4, batdeck::hal::MeasurementConfig{}, a) !=
            batdeck::hal::PortStatus::ok) {
            return false;
        }
        using K = batdeck::control::RangeSensorKind;
        const batdeck::control::RangeSource src[8] = {
            {0.0F, K::ultrasound, 0.16F},   {90.0F, K::ultrasound, 0.16F},
            {180.0F, K::ultrasound, 0.16F}, {-90.0F, K::ultrasound, 0.16F},
            {0.0F, K::tof, 0.07F},          {90.0F, K::tof, 0.07F},
            {180.0F, K::tof, 0.07F},        {-90.0F, K::tof, 0.07F}};
        return picture.configure(src, 8) == batdeck::control::PictureStatus::ok;
    }
    // the ToF ranges of the period: 0 = no return
    void fuse(const batdeck::hal::ArrayStep<4>& st, const float (&tof_m)[4]) {
        constexpr std::uint8_t own[4] = {0, 1, 2, 3};
        constexpr std::uint8_t none[4] = {0xFF, 0xFF, 0xFF, 0xFF};
        Array::publish(st, picture, own, none);
        for (std::size_t k = 0; k < 4; ++k) {
            picture.update(4 + k,
                           tof_m[k] > 0.0F
                               ? batdeck::control::RangeMeasurement::obstacle_at(tof_m[k])
                               : batdeck::control::RangeMeasurement::free_range(),
                           clock);
        }
        (void)controller(picture, clock, st.dt_s);
    }
    void period(const float (&tof_m)[4]) {
        clock += 30'000;
        fuse(array.step(), tof_m);
    }
};

// 4 x reference over the realistic golden frames (sensor i of period p: frame 4 p + i).
unsigned spatial_reference_costs() {
    SpatialDeck<batdeck::reference_pipeline> all;
    SpatialDeck<batdeck::reference_pipeline> computed;
    if (!all.start(batdeck::hal::ScheduleMode::all_together) ||
        !computed.start(batdeck::hal::ScheduleMode::groups) ||
        all.array.schedule().slot_count() != 1 || computed.array.schedule().slot_count() != 9) {
        Line().str("MISMATCH: the spatial deck did not start").print();
        return 1;
    }
    std::uint32_t realistic[batdeck::golden::frame_count] = {};
    const std::uint32_t count = spatial::realistic_frames(realistic);
    batdeck::control::Pcg32 rng{0x5A7ULL, 0x13ULL};
    float tof_m[4] = {};
    unsigned checks = 0;
    for (std::uint32_t p = 0; p < 120; ++p) {
        for (std::size_t i = 0; i < 4; ++i) {
            const std::uint32_t k = realistic[(4 * p + i) % count];
            std::memcpy(all.frames[i].data(), batdeck::golden::frames[k], sizeof all.frames[i]);
            std::memcpy(computed.frames[i].data(), batdeck::golden::frames[k],
                        sizeof computed.frames[i]);
        }
        spatial::tof_ranges(rng, tof_m);
        if (p < 2) {  // the first frame of each sensor seeds its filter (measured above)
            all.period(tof_m);
            computed.period(tof_m);
            continue;
        }
        measure(spatial_reference_all, [&] { all.period(tof_m); });
        measure(spatial_reference_computed, [&] { computed.period(tof_m); });
        // the fusion alone, on a copy of the step the array just made
        all.clock += 30'000;
        const batdeck::hal::ArrayStep<4> st = all.array.step();
        measure(spatial_fusion, [&] { all.fuse(st, tof_m); });
        checks += st.count == 4 ? 0U : 1U;
    }
    if (checks != 0) { Line().str("MISMATCH: a spatial period missed a sensor").print(); }
    return checks;
}

// 4 x adaptive over the burst stream's world: a start-up hover of 64 periods, then 150.
unsigned spatial_adaptive_costs() {
    SpatialDeck<batdeck::adaptive_pipeline> deck;
    SpatialDeck<batdeck::adaptive_pipeline> computed;
    if (!deck.start(batdeck::hal::ScheduleMode::all_together) ||
        !computed.start(batdeck::hal::ScheduleMode::groups)) {
        Line().str("MISMATCH: the adaptive spatial deck did not start").print();
        return 1;
    }
    batdeck::golden::AdaptiveWorld world{0x5A7A1ULL};
    batdeck::control::Pcg32 rng{0x5A7A1ULL, 0x17ULL};
    const auto below = [&](std::uint32_t n) { return rng() % n; };
    float tof_m[4] = {};
    // 64 hover periods: 16 frames of each sensor under the computed schedule, more than the
    // detector's calibration needs
    for (std::uint32_t p = 0; p < 64 + 150; ++p) {
        const bool hover = p < 64;
        for (std::size_t i = 0; i < 4; ++i) {
            world(deck.frames[i], batdeck::golden::random_scene(below, !hover));
            computed.frames[i] = deck.frames[i];
        }
        spatial::tof_ranges(rng, tof_m);
        if (p == 0) {
            deck.period(tof_m);
            continue;
        }
        measure(hover ? spatial_adaptive_startup : spatial_adaptive_all,
                [&] { deck.period(tof_m); });
        if (hover) {
            computed.period(tof_m);  // each sensor sees every fourth hover frame
        } else {
            measure(spatial_adaptive_computed, [&] { computed.period(tof_m); });
        }
    }
    return 0;
}

using SpatialReferenceDeck = SpatialDeck<batdeck::reference_pipeline>;
using SpatialAdaptiveDeck = SpatialDeck<batdeck::adaptive_pipeline>;
// the state of the multi-sensor loop: array (schedule, gates), pipelines, picture, controller
// and the shared frame buffer (the test frames and the ports are the harness's)
template <class Deck>
constexpr std::uint32_t spatial_state_bytes() {
    return static_cast<std::uint32_t>(sizeof(typename Deck::Array) + sizeof(Deck::pipelines) +
                                      sizeof(Deck::picture) + sizeof(Deck::controller) +
                                      sizeof(Deck::buffer));
}

}  // namespace

extern "C" int batdeck_image_main() {
    Line().str("batdeck_m4_cost: regions").print();
    for (std::uint32_t id = 1; id < region_end; ++id) {
        Line().str("region ").u32(id).str(" ").str(region_names[id]).print();
    }
    Line().str("sizeof reference_pipeline ").u32(sizeof(batdeck::reference_pipeline)).print();
    Line().str("sizeof OaController ").u32(sizeof(batdeck::control::OaController)).print();
    Line().str("sizeof adaptive_pipeline ").u32(sizeof(batdeck::adaptive_pipeline)).print();
    Line()
        .str("sizeof spatial_reference ")
        .u32(spatial_state_bytes<SpatialReferenceDeck>())
        .print();
    Line().str("sizeof spatial_adaptive ").u32(spatial_state_bytes<SpatialAdaptiveDeck>()).print();
    Line().str("sizeof spatial_pitch_catch ").u32(batdeck_cost::pitch_catch_state_bytes()).print();

    State st;  // constructed here: firmware runs no global constructors
    unsigned mismatches = 0;
    if (!batdeck::packed::aligned(st.frame.data(), st.kernel.tracked_values().data())) {
        // the kernel would take its one-sample fallback: same bits, twice the instructions
        Line().str("MISMATCH: reference_pipeline state is not word-aligned").print();
        ++mismatches;
    }
    unsigned frames = 0;
    std::uint32_t worst_stack = 0;
    bool first_frame = true;
    for (std::uint32_t k = 0; k < batdeck::golden::frame_count; ++k) {
        const auto& in = batdeck::golden::inputs[k];
        if (in.length != N ||
            in.kind == static_cast<std::uint8_t>(batdeck::golden::FrameKind::special) ||
            batdeck::golden::expected[k].detection.status != 0) {
            continue;  // realistic frames only (walls and free range)
        }
        std::memcpy(st.frame.data(), batdeck::golden::frames[k], sizeof st.frame);
        const std::span<const IqSample> frame(st.frame);
        const batdeck::ExactMagnitude exact{};
        for (std::size_t j = 0; j < N; ++j) { st.amplitudes[j] = exact(st.frame[j]); }
        const std::span<const std::uint16_t> amplitudes(st.amplitudes);
        ++frames;

        if (first_frame) {
            // The unseeded first frame runs the portable loop; measured once, separately.
            measure(first_frame_pipeline_and_controller, [&] {
                const batdeck::Detection d = st.headline.process(frame);
                (void)st.headline_controller(d, 0.030F);
            });
            (void)st.kernel.process(frame);
            (void)st.portable.process_portable(frame);
            (void)st.controller(st.kernel.process(frame), 0.030F);
            (void)st.amplitude.process(amplitudes);
            (void)st.amplitude_portable.process_portable(amplitudes);
            (void)st.amplitude_controller(st.amplitude_headline.process(amplitudes), 0.030F);
            first_frame = false;
            continue;
        }

        measure(calibration, [&] { empty_work(&st); });
        measure(frame_checks, [&] {
            volatile auto s = batdeck::check_frame(frame, N, R);
            (void)s;
        });
        measure(r_magnitude_portable,
                [&] { magnitudes_portable(st.frame.data(), st.mags.data()); });
        measure(r_magnitude_m4, [&] { magnitudes_m4(st.frame.data(), st.mags.data()); });
        measure(r_ema_portable, [&] { ema_portable(st.ema, st.mags.data()); });
        measure(r_ema_m4, [&] { ema_m4(st.ema_state.data(), st.mags.data()); });
        batdeck::Detection ranged{};
        measure(ranging, [&] { ranged = range(st.ema.values(), st.kernel.settings()); });
        (void)ranged;

        batdeck::Detection dk{};
        batdeck::Detection dp{};
        measure(pipeline_kernel, [&] { dk = st.kernel.process(frame); });
        measure(pipeline_portable, [&] { dp = st.portable.process_portable(frame); });
        measure(controller_step, [&] { (void)st.controller(dk, 0.030F); });

        batdeck::image::paint_stack(4);
        const std::uint32_t* const sp = batdeck::image::current_sp();
        measure(pipeline_and_controller, [&] {
            const batdeck::Detection d = st.headline.process(frame);
            (void)st.headline_controller(d, 0.030F);
        });
        const std::uint32_t used = static_cast<std::uint32_t>(
            reinterpret_cast<const char*>(sp) -
            reinterpret_cast<const char*>(batdeck::image::stack_low_water()));
        worst_stack = used > worst_stack ? used : worst_stack;

        batdeck::Detection da{};
        batdeck::Detection dap{};
        measure(amplitude_pipeline_kernel, [&] { da = st.amplitude.process(amplitudes); });
        measure(amplitude_pipeline_portable,
                [&] { dap = st.amplitude_portable.process_portable(amplitudes); });
        measure(amplitude_pipeline_and_controller, [&] {
            const batdeck::Detection d = st.amplitude_headline.process(amplitudes);
            (void)st.amplitude_controller(d, 0.030F);
        });

        measure(plain_float_loop, [&] { (void)st.plain.run(st.frame.data()); });
        measure(plain_float_loop_and_controller, [&] {
            (void)st.plain_controller(plain_measurement(st.plain.run(st.frame.data())), 0.030F);
        });

        const auto a = st.kernel.tracked_values();
        const auto b = st.portable.tracked_values();
        const auto c = st.amplitude.tracked_values();
        const auto e = st.amplitude_portable.tracked_values();
        bool same = dk.status == dp.status && dk.target == dp.target && dk.index == dp.index &&
                    std::memcmp(&dk.distance_m, &dp.distance_m, sizeof(float)) == 0 &&
                    da.status == dap.status && da.target == dap.target && da.index == dap.index &&
                    std::memcmp(&da.distance_m, &dap.distance_m, sizeof(float)) == 0;
        for (std::size_t j = 0; j < T; ++j) { same = same && a[j] == b[j] && c[j] == e[j]; }
        if (!same) {
            Line().str("MISMATCH: kernel and portable loop differ on frame ").u32(k).print();
            ++mismatches;
        }
    }
    Line().str("frames ").u32(frames).print();
    Line().str("stack pipeline+controller ").u32(worst_stack).print();
    std::uint32_t adaptive_stack = 0;
    mismatches += adaptive_costs(adaptive_stack);
    mismatches += harsh_costs(adaptive_stack);
    mismatches += spatial_reference_costs();
    mismatches += spatial_adaptive_costs();
    if (batdeck_cost::pitch_catch_costs(spatial_pitch_catch) != 0) {
        Line().str("MISMATCH: the pitch-catch deck did not start").print();
        ++mismatches;
    }
    Line().str("stack adaptive+controller ").u32(adaptive_stack).print();
    Line().str(mismatches == 0 ? "PASS" : "FAIL").print();
    return mismatches == 0 ? 0 : 1;
}
