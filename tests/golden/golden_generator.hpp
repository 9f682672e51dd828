// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: builds the golden sequence (synthetic echoes with fixed seeds plus hand-made edge
/// cases), runs it on the host (golden_run.hpp) and renders golden_vectors.hpp. Used by
/// generate_golden.cpp (which writes the file) and by golden_test.cpp (which checks that the
/// committed file is exactly what this produces now).

#include <array>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "adaptive_world.hpp"
#include "amplitude_world.hpp"
#include "batdeck/host/synthetic_echo.hpp"
#include "golden_run.hpp"

namespace batdeck::golden {

struct GoldenSequence {
    std::vector<std::array<std::int16_t, 2 * frame_samples>> frames;
    std::vector<FrameInput> inputs;
    std::vector<Expected> expected;
    // The adaptive pipeline's sequence (adaptive_world.hpp).
    std::vector<std::array<std::int16_t, 2 * frame_samples>> adaptive_frames;
    std::vector<AdaptiveInput> adaptive_inputs;
    std::vector<AdaptiveExpected> adaptive_expected;
    // The amplitude sequence (amplitude_world.hpp): on-sensor amplitudes for every pipeline.
    std::vector<std::array<std::uint16_t, frame_samples>> amplitude_frames;
    std::vector<AmplitudeInput> amplitude_inputs;
    std::vector<AmplitudeExpected> amplitude_expected;
    bool kernels_agree = true;  ///< portable loop and unaligned fallback matched on every frame
};

namespace gen {

using Frame = std::array<std::int16_t, 2 * frame_samples>;

inline void put(Frame& f, std::size_t k, std::int16_t q, std::int16_t i) {
    f[2 * k] = q;
    f[2 * k + 1] = i;
}

inline Frame from_samples(std::span<const IqSample> s) {
    Frame f{};
    for (std::size_t k = 0; k < s.size(); ++k) { put(f, k, s[k].q, s[k].i); }
    return f;
}

inline std::uint32_t fbits(float x) { return std::bit_cast<std::uint32_t>(x); }

/// A quiet frame: small constant noise floor (about 141 LSB), ringdown above the threshold in
/// the first samples. Edge-case frames are built on top of it.
inline Frame quiet() {
    Frame f{};
    for (std::size_t k = 0; k < frame_samples; ++k) {
        const auto v = static_cast<std::int16_t>(k < 12 ? 30000 - 2400 * static_cast<int>(k) : 100);
        put(f, k, v, static_cast<std::int16_t>(k % 2 == 0 ? 100 : -100));
    }
    return f;
}

class Builder {
public:
    explicit Builder(GoldenSequence& out) : out_(out) {}

    /// A synthetic echo of a wall at `d` metres (d <= 0: no reflector).
    void wall(float d, FrameInput in = base(), float amplitude = 12000.0F) {
        host::SyntheticEchoSettings s;
        s.echo_amplitude_lsb = amplitude;
        host::SyntheticEcho echo(next_seed_++, s);
        std::array<IqSample, frame_samples> samples{};
        echo(samples, d);
        in.kind = static_cast<std::uint8_t>(d > 0.0F ? FrameKind::wall : FrameKind::free);
        in.wall_mm = d > 0.0F ? static_cast<std::uint32_t>(d * 1000.0F + 0.5F) : 0U;
        add(from_samples(samples), in);
    }
    void special(const Frame& f, FrameInput in = base()) {
        in.kind = static_cast<std::uint8_t>(FrameKind::special);
        add(f, in);
    }

    static FrameInput base() {
        FrameInput in{};
        in.length = frame_samples;
        in.dt_bits = fbits(0.030F);
        in.advance_us = 30000;
        return in;
    }

private:
    void add(const Frame& f, const FrameInput& in) {
        out_.frames.push_back(f);
        out_.inputs.push_back(in);
    }
    GoldenSequence& out_;
    std::uint32_t next_seed_ = 20240;
};

inline FrameInput with_dt(float dt, std::uint32_t advance_us = 30000) {
    FrameInput in = Builder::base();
    in.dt_bits = fbits(dt);
    in.advance_us = advance_us;
    return in;
}

inline FrameInput with_fault(PortFault f) {
    FrameInput in = Builder::base();
    in.port_fault = static_cast<std::uint8_t>(f);
    return in;
}

inline FrameInput with_reset() {
    FrameInput in = Builder::base();
    in.reset = 1;
    return in;
}

}  // namespace gen

/// The adaptive pipeline's sequence (appended to `seq`): a free-space hover through the ringdown
/// calibration (32 frames) and the band calibration (16 more), with motor-noise bursts, then
/// steady state: bursts, an obstacle at 0.25 m inside the old 20-sample mask, obstacles just
/// inside and beyond the template window, far and weak echoes, every rejection (all zero,
/// saturated, wrong length), -32768 corners in and after the window, an echo inside the old
/// mask at 0.11 m, on-sensor amplitude frames, settings changes, and a reset with a second
/// start-up.
inline void make_adaptive_sequence(GoldenSequence& seq) {
    using gen::fbits;
    AdaptiveWorld world(0xADA7DEC4ULL);
    const auto add = [&](const AdaptiveScene& sc, AdaptiveInput in) {
        std::array<IqSample, frame_samples> samples{};
        world(samples, sc);
        const gen::Frame f = gen::from_samples(samples);  // special frames are edited after
        in.echo_index = static_cast<std::int16_t>(sc.echo_index);
        in.burst = sc.burst_to > sc.burst_from ? 1U : 0U;
        if (in.kind != static_cast<std::uint8_t>(FrameKind::special)) {
            in.kind =
                static_cast<std::uint8_t>(sc.echo_index >= 0 ? FrameKind::wall : FrameKind::free);
        }
        seq.adaptive_frames.push_back(f);
        seq.adaptive_inputs.push_back(in);
    };
    const auto base = [] {
        AdaptiveInput in{};
        in.length = frame_samples;
        in.dt_bits = fbits(0.030F);
        return in;
    };
    const auto with = [&](AdaptiveAction a) {
        AdaptiveInput in = base();
        in.action = static_cast<std::uint8_t>(a);
        return in;
    };
    const auto special = [&] {
        AdaptiveInput in = base();
        in.kind = static_cast<std::uint8_t>(FrameKind::special);
        return in;
    };
    const auto echo = [](int index, std::int32_t lsb) {
        AdaptiveScene sc;
        sc.echo_index = index;
        sc.echo_lsb = lsb;
        return sc;
    };
    const auto burst = [](std::size_t from, std::size_t to, std::int32_t gain_q8) {
        AdaptiveScene sc;
        sc.burst_from = from;
        sc.burst_to = to;
        sc.burst_gain_q8 = gain_q8;
        return sc;
    };
    const AdaptiveScene none{};

    // Start-up hover in free space: 50 frames (calibration 32 + 16), two with bursts.
    for (int n = 0; n < 50; ++n) {
        if (n == 20) {
            add(burst(100, 160, 384), base());
        } else if (n == 40) {
            add(burst(200, 280, 410), base());
        } else {
            add(none, base());
        }
    }
    // Steady state.
    for (int n = 0; n < 6; ++n) { add(none, base()); }
    add(burst(60, 150, 384), base());   // a burst over the end of the template window
    add(burst(150, 240, 435), base());  // a strong one further out
    add(burst(20, 110, 410), base());
    for (int n = 0; n < 6; ++n) { add(echo(22, 20000), base()); }  // 0.25 m: inside the old mask
    for (int n = 0; n < 4; ++n) { add(none, base()); }
    {
        add(none, special());  // all zero
        seq.adaptive_frames.back().fill(0);
        add(none, special());  // saturated after the mask
        gen::Frame& f = seq.adaptive_frames.back();
        for (std::size_t k = 20; k < frame_samples; ++k) {
            gen::put(f, k, k % 2 == 0 ? std::int16_t{-32768} : std::int16_t{32767},
                     std::int16_t{32767});
        }
        AdaptiveInput in = base();
        in.length = frame_samples - 1;  // wrong length
        add(none, in);
    }
    for (int n = 0; n < 4; ++n) { add(echo(60, 18000), base()); }   // inside the window
    for (int n = 0; n < 3; ++n) { add(echo(77, 18000), base()); }   // beyond it: learning goes on
    for (int n = 0; n < 3; ++n) { add(echo(200, 16000), base()); }  // 2.7 m
    add(echo(250, 9000), base());                                   // weak and far
    for (int n = 0; n < 3; ++n) {  // a burst in front of an obstacle
        AdaptiveScene sc = burst(30, 120, 435);
        sc.echo_index = 180;
        sc.echo_lsb = 20000;
        add(sc, base());
    }
    {
        add(echo(100, 12000), special());  // -32768 corners in and after the window
        gen::Frame& f = seq.adaptive_frames.back();
        const std::int16_t lo = -32768;
        const std::int16_t hi = 32767;
        for (const std::size_t k : {5U, 30U, 31U, 63U, 64U, 65U, 150U, 339U}) {
            gen::put(f, k, lo, lo);
        }
        gen::put(f, 32, hi, lo);
        gen::put(f, 33, lo, hi);
        gen::put(f, 66, hi, hi);
    }
    for (int n = 0; n < 3; ++n) { add(echo(12, 20000), base()); }  // 0.11 m
    for (int n = 0; n < 3; ++n) { add(none, base()); }
    add(none, with(AdaptiveAction::amplitudes));
    add(echo(120, 20000), with(AdaptiveAction::amplitudes));
    add(none, with(AdaptiveAction::reconfigure));
    add(none, base());
    add(echo(100, 20000), base());
    add(echo(100, 20000), with(AdaptiveAction::set_threshold));
    add(none, base());
    add(none, with(AdaptiveAction::defaults));
    add(none, base());
    // A reset: the next frame seeds, the start-up begins again (with an obstacle in view).
    {
        AdaptiveInput in = base();
        in.reset = 1;
        add(none, in);
    }
    for (int n = 0; n < 3; ++n) { add(echo(150, 15000), base()); }
    add(none, base());

    AdaptiveGoldenRunner runner;
    for (std::size_t k = 0; k < seq.adaptive_frames.size(); ++k) {
        const AdaptiveFrameResult r =
            runner.step(seq.adaptive_frames[k].data(), seq.adaptive_inputs[k]);
        seq.adaptive_expected.push_back(r.outputs);
        seq.kernels_agree = seq.kernels_agree && r.portable_agrees && r.unaligned_agrees;
    }
}

/// The amplitude sequence (appended to `seq`): on-sensor amplitude frames with a wall in view from
/// the first one, in the four real-sensor conditions of issue 11 (floor 4.5k / echo 3.3 x at
/// 2.0 m, 4.5k / 2.5 x at 2.5 m, 5.7k / 2.0 x at 2.0 m, 5.1k / 1.9 x at 2.5 m; the ringdown tail
/// and the noise cross the fixed threshold ahead of the echo, as on the real sensors), low floors
/// of 2.1-3k without the tail (a plexiglass pane at 1 m, no reflector, a wall at 1.5 m), an
/// approach from 2.5 m to 0.3 m on a 3k floor, every rejection (all zero, wrong length), saturated frames (the
/// clipped I/Q magnitude 46340 everywhere, a clipped stretch; 65535 everywhere is rejected), resets, and
/// samples exactly at the threshold and one LSB above it.
inline void make_amplitude_sequence(GoldenSequence& seq) {
    using gen::fbits;
    AmplitudeWorld world(0xA3B1DEC4ULL);
    using AmpFrame = std::array<std::uint16_t, frame_samples>;
    const auto base = [] {
        AmplitudeInput in{};
        in.length = frame_samples;
        in.dt_bits = fbits(0.030F);
        in.echo_index = -1;
        return in;
    };
    const auto index_at_mm = [](int mm) { return mm * 25 / 343 + 4; };  // 13.72 mm per sample
    const auto add = [&](const AmplitudeScene& sc, AmplitudeInput in) {
        AmpFrame f{};
        world(f, sc);
        in.floor_lsb = static_cast<std::uint16_t>(sc.floor_lsb);
        in.echo_index = static_cast<std::int16_t>(sc.echo_index);
        if (in.kind != static_cast<std::uint8_t>(FrameKind::special)) {
            in.kind =
                static_cast<std::uint8_t>(sc.echo_index >= 0 ? FrameKind::wall : FrameKind::free);
        }
        seq.amplitude_frames.push_back(f);
        seq.amplitude_inputs.push_back(in);
    };
    const auto wall = [&](int floor, int ratio_x10, int mm, bool tail = true) {
        AmplitudeScene sc;
        sc.floor_lsb = floor;
        sc.echo_ratio_x10 = ratio_x10;
        sc.echo_index = mm > 0 ? index_at_mm(mm) : -1;
        sc.ringdown_tail = tail;
        return sc;
    };
    const auto special = [&] {
        AmplitudeInput in = base();
        in.kind = static_cast<std::uint8_t>(FrameKind::special);
        return in;
    };

    // The four recordings' conditions, the wall in view from the first frame.
    for (int n = 0; n < 12; ++n) { add(wall(4456, 33, 2000), base()); }
    for (int n = 0; n < 10; ++n) { add(wall(4508, 25, 2500), base()); }
    for (int n = 0; n < 10; ++n) { add(wall(5670, 20, 2000), base()); }
    for (int n = 0; n < 8; ++n) { add(wall(5081, 19, 2500), base()); }
    // Low floors without the ringdown tail (the fixed threshold then sees the echo): plexiglass at
    // 1 m, nothing in view, a wall at 1.5 m; then the tail comes back.
    for (int n = 0; n < 6; ++n) { add(wall(2100, 30, 1000, false), base()); }
    for (int n = 0; n < 4; ++n) { add(wall(3000, 10, 0, false), base()); }
    for (int n = 0; n < 4; ++n) { add(wall(2600, 28, 1500, false), base()); }
    for (int n = 0; n < 2; ++n) { add(wall(2600, 28, 1500), base()); }
    // Rejections and saturation.
    add(wall(4000, 20, 0), special());  // all zero
    seq.amplitude_frames.back().fill(0);
    {
        AmplitudeInput in = base();
        in.length = frame_samples - 1;  // wrong length
        add(wall(4000, 25, 1800), in);
    }
    add(wall(4000, 25, 1800), special());  // the clipped I/Q magnitude everywhere
    seq.amplitude_frames.back().fill(46340);
    add(wall(4000, 25, 1800), special());  // a clipped stretch on the wall's echo
    for (std::size_t k = 120; k < 160; ++k) { seq.amplitude_frames.back()[k] = 46340; }
    add(wall(4000, 25, 1800), special());  // full scale everywhere: rejected as saturated
    seq.amplitude_frames.back().fill(65535);
    add(wall(4000, 25, 1800), base());  // the filter comes back down
    add(wall(4000, 25, 1800), base());
    // A reset, then an approach from 2.5 m to 0.3 m on a 3k floor (echo 3.3 x), without the tail,
    // three frames per distance (the slow-time EMA needs the echo to stay).
    {
        AmplitudeInput in = base();
        in.reset = 1;
        add(wall(3000, 33, 2500, false), in);
    }
    for (const int mm : {2500, 2200, 1900, 1600, 1300, 1000, 800, 600, 450, 300}) {
        add(wall(3000, 33, mm, false), base());
        add(wall(3000, 33, mm - 5, false), base());
        add(wall(3000, 33, mm - 10, false), base());
    }
    // Exact threshold: 6000 LSB is not above the threshold, 6001 is; after a reset the frame seeds
    // the filter (y = x), the next one runs the kernel with y = x exactly. At the first tracked
    // sample, inside and at the end of an eight-sample block, and at the last sample.
    for (const std::size_t at : {20U, 27U, 100U, 339U}) {
        for (int twice = 0; twice < 2; ++twice) {
            AmplitudeInput in = special();
            in.reset = twice == 0 ? 1 : 0;
            add(wall(2000, 10, 0), in);
            AmpFrame& f = seq.amplitude_frames.back();
            for (std::size_t k = 0; k < frame_samples; ++k) {
                f[k] = static_cast<std::uint16_t>(k < 14 ? 500 : 2000 + (k % 7) * 100);
            }
            f[60] = 6000;
            f[at] = 6001;
        }
    }
    for (int n = 0; n < 3; ++n) { add(wall(5000, 22, 2300), base()); }

    AmplitudeGoldenRunner runner;
    for (std::size_t k = 0; k < seq.amplitude_frames.size(); ++k) {
        const AmplitudeFrameResult r =
            runner.step(seq.amplitude_frames[k].data(), seq.amplitude_inputs[k]);
        seq.amplitude_expected.push_back(r.outputs);
        seq.kernels_agree = seq.kernels_agree && r.portable_agrees && r.unaligned_agrees;
    }
}

/// The sequence: an approach to a wall down to the stop distance, exploration ticks (one while
/// blocked), free range, every rejection (all-zero, saturated, wrong length), -32768 corners and
/// full-scale saturation of the 16-bit state, port faults and a stale frame for the loop,
/// resets (re-seeding), crossings exactly at the threshold, at the first and the last tracked
/// sample and at every position of a four-sample group, and bad controller time steps.
inline GoldenSequence make_sequence() {
    using namespace gen;
    GoldenSequence seq;
    Builder b(seq);

    // Approach: 2.0 m down to 0.30 m, then exploration ticks (10 s period) while blocked.
    // Two frames per distance (the slow-time EMA needs the echo to stay), strong echoes.
    for (const float d : {2.0F, 1.6F, 1.2F, 1.0F, 0.85F, 0.72F, 0.6F, 0.5F, 0.42F, 0.36F}) {
        b.wall(d, Builder::base(), 20000.0F);
        b.wall(d - 0.01F, Builder::base(), 20000.0F);
    }
    b.wall(0.30F, with_dt(9.9F, 9'900'000));
    b.wall(0.30F, with_dt(0.2F, 200'000));         // tick while blocked: the turn direction is kept
    for (int k = 0; k < 3; ++k) { b.wall(0.0F); }  // free range: the velocity ramps up

    // Rejections.
    b.special(Frame{});  // all zero
    {
        Frame f = quiet();
        for (std::size_t k = 20; k < frame_samples; ++k) {
            const std::int16_t lo = std::numeric_limits<std::int16_t>::min();
            const std::int16_t hi = std::numeric_limits<std::int16_t>::max();
            switch (k % 3) {
                case 0: put(f, k, lo, hi); break;
                case 1: put(f, k, hi, lo); break;
                default: put(f, k, lo, lo); break;
            }
        }
        b.special(f);  // saturated after the mask
    }
    // -32768 corners: q² + i² = 2^31 (the one SMUAD sum beyond int32), full-scale magnitudes.
    {
        Frame f = quiet();
        const std::int16_t lo = std::numeric_limits<std::int16_t>::min();
        const std::int16_t hi = std::numeric_limits<std::int16_t>::max();
        put(f, 5, lo, lo);
        put(f, 100, lo, lo);
        put(f, 101, lo, lo);
        put(f, 150, hi, hi);
        put(f, 151, lo, 0);
        put(f, 152, 0, lo);
        put(f, 153, hi, lo);
        put(f, 203, lo, lo);
        put(f, 339, lo, lo);
        b.special(f);
        b.special(f);  // seeded: the state climbs to 65535 (full scale)
        b.special(f);
    }
    {
        FrameInput in = Builder::base();
        in.length = frame_samples - 1;  // wrong length
        b.wall(1.0F, in);
    }

    // Port faults (the sensing loop only; the direct path processes these frames normally).
    b.wall(1.0F);
    b.wall(1.0F, with_fault(PortFault::stale));
    b.wall(1.0F, with_fault(PortFault::timeout));
    b.wall(1.0F, with_fault(PortFault::bus_error));
    b.wall(1.0F, with_fault(PortFault::trigger_error));
    b.wall(1.0F, with_fault(PortFault::trigger_error));
    b.wall(1.0F, with_fault(PortFault::timeout));
    b.wall(1.0F, with_fault(PortFault::timeout));  // past the 100 ms data timeout: failsafe
    b.wall(1.0F);

    // Reset, then far and weak echoes.
    b.wall(4.4F, with_reset());
    b.wall(4.4F);
    b.wall(3.0F);
    b.wall(2.5F);
    b.wall(1.5F, Builder::base(), 6200.0F);  // weak: near the threshold
    b.wall(2.2F, Builder::base(), 7000.0F);

    // Exact threshold: 6000 LSB is not above it, 6000.5 LSB is (Mag16 12000 vs 12001).
    // Twice each: the first frame after a reset seeds (portable loop), the second runs the
    // kernel with y = x exactly.
    const auto twice = [&](const Frame& f) {
        b.special(f, with_reset());
        b.special(f);
    };
    {
        Frame f = quiet();
        put(f, 60, 0, 6000);    // exactly 6000: not a crossing
        put(f, 101, 78, 6000);  // 6000.507 -> Mag16 12001: the crossing, odd index
        twice(f);
    }
    {
        Frame f = quiet();
        put(f, 20, 0, 20000);  // the first tracked sample crosses
        put(f, 21, 0, 20000);
        twice(f);
    }
    {
        Frame f = quiet();
        put(f, 339, 9000, -9000);  // only the last sample
        twice(f);
    }
    for (std::size_t k = 200; k < 204; ++k) {  // every position within a group of four
        Frame f = quiet();
        put(f, k, -7000, 7000);
        twice(f);
    }

    // Bad controller time steps (direct path), a clock that stands still (loop), a big step.
    b.wall(1.0F, with_reset());
    b.wall(1.0F, with_dt(std::numeric_limits<float>::quiet_NaN()));
    b.wall(1.0F, with_dt(-0.030F));
    b.wall(1.0F, with_dt(std::numeric_limits<float>::infinity()));
    b.wall(1.0F, with_dt(0.0F, 0));
    b.wall(0.25F);
    b.wall(1.2F, Builder::base(), 40000.0F);   // the echo clips the ADC
    b.wall(0.0F, with_dt(10.5F, 10'500'000));  // free, with an exploration tick
    b.wall(3.5F);
    b.wall(0.0F, with_reset());
    b.wall(0.7F);
    b.wall(0.62F);

    GoldenRunner runner;
    for (std::size_t k = 0; k < seq.frames.size(); ++k) {
        const FrameResult r = runner.step(seq.frames[k].data(), seq.inputs[k]);
        seq.expected.push_back(r.outputs);
        seq.kernels_agree = seq.kernels_agree && r.portable_agrees && r.unaligned_agrees;
    }
    make_adaptive_sequence(seq);
    make_amplitude_sequence(seq);
    return seq;
}

namespace gen {

inline void append(std::string& s, const char* fmt, unsigned long long v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    s += buf;
}

// (snprintf rather than std::string operator+: GCC 12 at -O3 reports a bogus -Wrestrict there)
inline std::string render(const DetectionBits& d) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "{%u, %u, %u, 0x%08X, 0x%08X, 0x%08X}", unsigned{d.status},
                  unsigned{d.target}, unsigned{d.index}, unsigned{d.refined_index},
                  unsigned{d.distance_m}, unsigned{d.amplitude});
    return buf;
}

inline std::string render(const SetpointBits& p) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "{0x%08X, 0x%08X, 0x%08X, %u, %u}", unsigned{p.forward_mps},
                  unsigned{p.lateral_mps}, unsigned{p.yaw_rate_dps}, unsigned{p.hold_height},
                  unsigned{p.mode});
    return buf;
}

}  // namespace gen

/// The text of golden_vectors.hpp for `seq`.
inline std::string render_header(const GoldenSequence& seq) {
    using namespace gen;
    std::string s;
    s += "// SPDX-License-Identifier: Apache-2.0\n";
    s += "// Generated by tests/golden/generate_golden.cpp from batdeck's own code: do not edit.\n";
    s += "// Regenerate: cmake --build --preset dev --target batdeck_golden_regenerate\n";
    s += "// The host test Golden.CommittedFileIsCurrent fails when this file is stale.\n";
    s += "// clang-format off\n";
    s += "#pragma once\n\n#include <cstdint>\n\n#include \"golden_types.hpp\"\n\n";
    s += "namespace batdeck::golden {\n\n";
    append(s, "inline constexpr std::uint32_t frame_count = %llu;\n\n", seq.frames.size());
    s += "/// I/Q frames, q and i interleaved (SonicLib order), 340 pairs each.\n";
    s += "alignas(4) inline constexpr std::int16_t frames[frame_count][680] = {\n";
    for (std::size_t k = 0; k < seq.frames.size(); ++k) {
        append(s, "    // frame %llu\n    {", k);
        for (std::size_t j = 0; j < seq.frames[k].size(); ++j) {
            if (j % 24 == 0 && j != 0) { s += "\n     "; }
            s += std::to_string(seq.frames[k][j]);
            s += j + 1 < seq.frames[k].size() ? "," : "";
        }
        s += "},\n";
    }
    s += "};\n\n";
    s += "/// {length, reset, port_fault, kind, dt_bits, advance_us, wall_mm}\n";
    s += "inline constexpr FrameInput inputs[frame_count] = {\n";
    for (const FrameInput& in : seq.inputs) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "    {%u, %u, %u, %u, 0x%08X, %u, %u},\n",
                      unsigned{in.length}, unsigned{in.reset}, unsigned{in.port_fault},
                      unsigned{in.kind}, unsigned{in.dt_bits}, unsigned{in.advance_us},
                      unsigned{in.wall_mm});
        s += buf;
    }
    s += "};\n\n";
    s += "/// {detection, setpoint, loop step} per frame; floats as IEEE-754 bit patterns.\n";
    s += "inline constexpr Expected expected[frame_count] = {\n";
    for (std::size_t k = 0; k < seq.expected.size(); ++k) {
        const Expected& e = seq.expected[k];
        append(s, "    // frame %llu\n", k);
        char buf[128];
        std::snprintf(buf, sizeof buf, "%u, %u, ", unsigned{e.loop.port}, unsigned{e.loop.stale});
        s += "    {";
        s += render(e.detection);
        s += ",\n     ";
        s += render(e.setpoint);
        s += ",\n     {";
        s += buf;
        s += render(e.loop.detection);
        s += ", ";
        s += render(e.loop.setpoint);
        std::snprintf(buf, sizeof buf, ", 0x%08X, %u}},\n", unsigned{e.loop.dt_s},
                      unsigned{e.loop.timestamp_us});
        s += buf;
    }
    s += "};\n\n";

    append(s, "inline constexpr std::uint32_t adaptive_frame_count = %llu;\n\n",
           seq.adaptive_frames.size());
    s += "/// The adaptive pipeline's I/Q frames (tests/golden/adaptive_world.hpp), q and i "
         "interleaved.\n";
    s += "alignas(4) inline constexpr std::int16_t adaptive_frames[adaptive_frame_count][680] = "
         "{\n";
    for (std::size_t k = 0; k < seq.adaptive_frames.size(); ++k) {
        append(s, "    // adaptive frame %llu\n    {", k);
        for (std::size_t j = 0; j < seq.adaptive_frames[k].size(); ++j) {
            if (j % 24 == 0 && j != 0) { s += "\n     "; }
            s += std::to_string(seq.adaptive_frames[k][j]);
            s += j + 1 < seq.adaptive_frames[k].size() ? "," : "";
        }
        s += "},\n";
    }
    s += "};\n\n";
    s += "/// {length, reset, action, kind, echo_index, burst, dt_bits}\n";
    s += "inline constexpr AdaptiveInput adaptive_inputs[adaptive_frame_count] = {\n";
    for (const AdaptiveInput& in : seq.adaptive_inputs) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "    {%u, %u, %u, %u, %d, %u, 0x%08X},\n",
                      unsigned{in.length}, unsigned{in.reset}, unsigned{in.action},
                      unsigned{in.kind}, int{in.echo_index}, unsigned{in.burst},
                      unsigned{in.dt_bits});
        s += buf;
    }
    s += "};\n\n";
    s += "/// {detection, setpoint, state_hash, calibrated, mask, ringdown_end} per frame.\n";
    s += "inline constexpr AdaptiveExpected adaptive_expected[adaptive_frame_count] = {\n";
    for (std::size_t k = 0; k < seq.adaptive_expected.size(); ++k) {
        const AdaptiveExpected& e = seq.adaptive_expected[k];
        append(s, "    // adaptive frame %llu\n", k);
        s += "    {";
        s += render(e.detection);
        s += ",\n     ";
        s += render(e.setpoint);
        char buf[96];
        std::snprintf(buf, sizeof buf, ",\n     0x%08X, %u, %u, %u},\n", unsigned{e.state_hash},
                      unsigned{e.calibrated}, unsigned{e.mask}, unsigned{e.ringdown_end});
        s += buf;
    }
    s += "};\n\n";

    append(s, "inline constexpr std::uint32_t amplitude_frame_count = %llu;\n\n",
           seq.amplitude_frames.size());
    s += "/// On-sensor amplitude frames (tests/golden/amplitude_world.hpp), 340 samples each.\n";
    s += "alignas(4) inline constexpr std::uint16_t amplitude_frames[amplitude_frame_count][340] "
         "= {\n";
    for (std::size_t k = 0; k < seq.amplitude_frames.size(); ++k) {
        append(s, "    // amplitude frame %llu\n    {", k);
        for (std::size_t j = 0; j < seq.amplitude_frames[k].size(); ++j) {
            if (j % 20 == 0 && j != 0) { s += "\n     "; }
            s += std::to_string(seq.amplitude_frames[k][j]);
            s += j + 1 < seq.amplitude_frames[k].size() ? "," : "";
        }
        s += "},\n";
    }
    s += "};\n\n";
    s += "/// {length, reset, kind, floor_lsb, echo_index, dt_bits}\n";
    s += "inline constexpr AmplitudeInput amplitude_inputs[amplitude_frame_count] = {\n";
    for (const AmplitudeInput& in : seq.amplitude_inputs) {
        char buf[128];
        std::snprintf(buf, sizeof buf, "    {%u, %u, %u, %u, %d, 0x%08X},\n", unsigned{in.length},
                      unsigned{in.reset}, unsigned{in.kind}, unsigned{in.floor_lsb},
                      int{in.echo_index}, unsigned{in.dt_bits});
        s += buf;
    }
    s += "};\n\n";
    s += "/// {reference detection, setpoint, reference filter state hash, adaptive detection,\n";
    s += "/// adaptive state hash} per frame.\n";
    s += "inline constexpr AmplitudeExpected amplitude_expected[amplitude_frame_count] = {\n";
    for (std::size_t k = 0; k < seq.amplitude_expected.size(); ++k) {
        const AmplitudeExpected& e = seq.amplitude_expected[k];
        append(s, "    // amplitude frame %llu\n", k);
        s += "    {";
        s += render(e.reference);
        s += ",\n     ";
        s += render(e.setpoint);
        char buf[32];
        std::snprintf(buf, sizeof buf, ", 0x%08X,\n     ", unsigned{e.reference_state});
        s += buf;
        s += render(e.adaptive);
        std::snprintf(buf, sizeof buf, ", 0x%08X},\n", unsigned{e.adaptive_state});
        s += buf;
    }
    s += "};\n\n}  // namespace batdeck::golden\n// clang-format on\n";
    return s;
}

}  // namespace batdeck::golden
