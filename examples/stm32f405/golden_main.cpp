// SPDX-License-Identifier: Apache-2.0
// batdeck_m4_golden: the golden vectors on an (emulated) STM32F405. Runs the reference pipeline
// (the Cortex-M4 kernel and the portable loop), the OaController (fixed seed) and the SensingLoop
// over a replay port through every committed frame, the adaptive pipeline (its M4 kernels and
// its portable loops) with a controller through the adaptive sequence, and the reference pipeline
// (its amplitude kernel and its portable loop) with a controller through the amplitude sequence,
// and compares every output
// bit for bit with what the host computed (tests/golden/golden_vectors.hpp). Exit code 0 only if
// all match.
//
//   qemu-system-arm -M netduinoplus2 -nographic -semihosting-config enable=on,target=native
//       -kernel build/m4/examples/stm32f405/batdeck_m4_golden.elf

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "batdeck/batdeck.hpp"
#include "batdeck/profile/profile.hpp"
#include "golden/adaptive_stress.hpp"
#include "golden/amplitude_stress.hpp"
#include "golden/golden_run.hpp"
#include "golden/golden_vectors.hpp"
#include "semihosting.hpp"
#include "startup.hpp"

namespace {

using batdeck::image::Line;
namespace golden = batdeck::golden;

unsigned assert_calls = 0;
void count_assert(const char*, const char*, unsigned) noexcept { ++assert_calls; }

void report(const char* what, std::uint32_t frame, std::uint32_t got, std::uint32_t want) {
    Line()
        .str("MISMATCH frame ")
        .u32(frame)
        .str(" ")
        .str(what)
        .str(": got ")
        .hex(got)
        .str(" expected ")
        .hex(want)
        .print();
}

unsigned compare(std::uint32_t k, const golden::DetectionBits& got,
                 const golden::DetectionBits& want, const char* where) {
    unsigned bad = 0;
    const auto check = [&](const char* field, std::uint32_t g, std::uint32_t w) {
        if (g != w) {
            Line().str(where).str(" ").str(field).print();
            report("detection", k, g, w);
            ++bad;
        }
    };
    check("status", got.status, want.status);
    check("target", got.target, want.target);
    check("index", got.index, want.index);
    check("refined_index", got.refined_index, want.refined_index);
    check("distance_m", got.distance_m, want.distance_m);
    check("amplitude", got.amplitude, want.amplitude);
    return bad;
}

unsigned compare(std::uint32_t k, const golden::SetpointBits& got, const golden::SetpointBits& want,
                 const char* where) {
    unsigned bad = 0;
    const auto check = [&](const char* field, std::uint32_t g, std::uint32_t w) {
        if (g != w) {
            Line().str(where).str(" ").str(field).print();
            report("setpoint", k, g, w);
            ++bad;
        }
    };
    check("forward_mps", got.forward_mps, want.forward_mps);
    check("lateral_mps", got.lateral_mps, want.lateral_mps);
    check("yaw_rate_dps", got.yaw_rate_dps, want.yaw_rate_dps);
    check("hold_height", got.hold_height, want.hold_height);
    check("mode", got.mode, want.mode);
    return bad;
}

// The runners' own checks: the portable loop and a 2-byte aligned frame agree with process().
unsigned agreement(const char* sequence, std::uint32_t k, bool portable, bool unaligned) {
    unsigned bad = 0;
    const auto check = [&](bool ok, const char* what) {
        if (ok) { return; }
        Line().str("MISMATCH ").str(sequence).str("frame ").u32(k).str(": ").str(what).print();
        ++bad;
    };
    check(portable, "process_portable() differs");
    check(unaligned, "2-byte aligned frame differs");
    return bad;
}

// A stress run's mismatching frames (the kernels against the portable loops), reported.
unsigned stress_failures(const char* what, std::uint32_t id, const golden::StressCounts& r) {
    if (r.mismatches != 0) {
        Line()
            .str("MISMATCH ")
            .str(what)
            .u32(id)
            .str(": ")
            .u32(r.mismatches)
            .str(" frames differ, the first at frame ")
            .u32(r.first_mismatch)
            .print();
    }
    return r.mismatches;
}

// The reference pipeline's amplitude kernel against its portable loop for one K_s. Not inlined:
// one run at a time holds two pipelines and two frames (~2.8 kB of stack).
template <std::size_t Ks>
[[gnu::noinline]] unsigned amplitude_stress(std::uint32_t& frames) {
    golden::AmplitudeStress<Ks> stress(Ks);
    const golden::AmplitudeStressResult r = stress.run(600);
    frames += r.frames;
    return stress_failures("amplitude stress K_s ", Ks, r);
}

template <std::size_t... Ks>
unsigned amplitude_stress_all(std::uint32_t& frames) {
    unsigned failures = 0;
    ((failures += amplitude_stress<Ks>(frames)), ...);  // in order, one after the other
    return failures;
}

}  // namespace

extern "C" int batdeck_image_main() {
    Line()
        .str("batdeck_m4_golden: profile ")
        .str(batdeck::active_profile::name)
        .str(", ")
        .u32(golden::frame_count)
        .str(" frames")
        .print();
    unsigned failures = 0;
    if (!std::is_same_v<batdeck::active_profile, batdeck::profile_cortex_m4> ||
        !batdeck::m4::uses_dsp_instructions || !batdeck::m4::uses_vfp_instructions) {
        Line().str("FAIL: the Cortex-M4 profile (DSP + VFP instructions) is not active").print();
        ++failures;
    }

    batdeck::image::paint_stack();
    const std::uint32_t* const sp_before = batdeck::image::current_sp();
    unsigned frames_ok = 0;
    {
        golden::GoldenRunner runner;  // ~7 kB: on the stack, constructed here (no global ctors)
        if (!runner.started()) {
            Line().str("FAIL: the sensing loop did not start").print();
            ++failures;
        }
        for (std::uint32_t k = 0; k < golden::frame_count; ++k) {
            const golden::FrameResult r = runner.step(golden::frames[k], golden::inputs[k]);
            const golden::Expected& e = golden::expected[k];
            unsigned bad = compare(k, r.outputs.detection, e.detection, "pipeline");
            bad += compare(k, r.outputs.setpoint, e.setpoint, "controller");
            bad += compare(k, r.outputs.loop.detection, e.loop.detection, "loop");
            bad += compare(k, r.outputs.loop.setpoint, e.loop.setpoint, "loop");
            if (r.outputs.loop.port != e.loop.port || r.outputs.loop.stale != e.loop.stale ||
                r.outputs.loop.dt_s != e.loop.dt_s ||
                r.outputs.loop.timestamp_us != e.loop.timestamp_us) {
                report("loop port/stale/dt/timestamp", k, r.outputs.loop.dt_s, e.loop.dt_s);
                ++bad;
            }
            bad += agreement("", k, r.portable_agrees, r.unaligned_agrees);
            failures += bad;
            frames_ok += bad == 0 ? 1U : 0U;
        }
    }
    unsigned adaptive_ok = 0;
    {
        golden::AdaptiveGoldenRunner runner;  // ~7 kB: on the stack as well
        for (std::uint32_t k = 0; k < golden::adaptive_frame_count; ++k) {
            const golden::AdaptiveFrameResult r =
                runner.step(golden::adaptive_frames[k], golden::adaptive_inputs[k]);
            const golden::AdaptiveExpected& e = golden::adaptive_expected[k];
            unsigned bad = compare(k, r.outputs.detection, e.detection, "adaptive");
            bad += compare(k, r.outputs.setpoint, e.setpoint, "adaptive controller");
            if (r.outputs.state_hash != e.state_hash) {
                report("adaptive state hash", k, r.outputs.state_hash, e.state_hash);
                ++bad;
            }
            if (r.outputs.calibrated != e.calibrated || r.outputs.mask != e.mask ||
                r.outputs.ringdown_end != e.ringdown_end) {
                report("adaptive calibrated/mask/ringdown_end", k, r.outputs.ringdown_end,
                       e.ringdown_end);
                ++bad;
            }
            bad += agreement("adaptive ", k, r.portable_agrees, r.unaligned_agrees);
            failures += bad;
            adaptive_ok += bad == 0 ? 1U : 0U;
        }
    }
    // The adaptive kernels (hand-written assembly here) against the portable loops on generated
    // measurements, beyond the committed frames: random scenes, extreme samples, resets,
    // settings changes, amplitude frames (tests/golden/adaptive_stress.hpp; the host test suite
    // runs the same sequence).
    unsigned stress_frames = 0;
    for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL}) {
        golden::AdaptiveStress stress(seed);  // ~4 kB: on the stack
        const golden::StressResult r = stress.run(700);
        stress_frames += r.frames;
        failures += stress_failures("adaptive stress seed ", static_cast<std::uint32_t>(seed), r);
    }
    unsigned amplitude_ok = 0;
    {
        golden::AmplitudeGoldenRunner runner;  // ~2 kB: on the stack as well
        for (std::uint32_t k = 0; k < golden::amplitude_frame_count; ++k) {
            const golden::AmplitudeFrameResult r =
                runner.step(golden::amplitude_frames[k], golden::amplitude_inputs[k]);
            const golden::AmplitudeExpected& e = golden::amplitude_expected[k];
            unsigned bad = compare(k, r.outputs.reference, e.reference, "amplitude reference");
            bad += compare(k, r.outputs.setpoint, e.setpoint, "amplitude controller");
            if (r.outputs.reference_state != e.reference_state) {
                report("amplitude reference state hash", k, r.outputs.reference_state,
                       e.reference_state);
                ++bad;
            }
            bad += compare(k, r.outputs.adaptive, e.adaptive, "amplitude adaptive");
            if (r.outputs.adaptive_state != e.adaptive_state) {
                report("amplitude adaptive state hash", k, r.outputs.adaptive_state,
                       e.adaptive_state);
                ++bad;
            }
            bad += agreement("amplitude ", k, r.portable_agrees, r.unaligned_agrees);
            failures += bad;
            amplitude_ok += bad == 0 ? 1U : 0U;
        }
    }
    // The reference pipeline's amplitude kernel (assembly for odd K_s, packed C++ otherwise)
    // against its portable loop on generated frames, for several K_s
    // (tests/golden/amplitude_stress.hpp; the host test suite runs the same frames).
    std::uint32_t amplitude_stress_frames = 0;
    failures += amplitude_stress_all<3, 5, 7, 1, 2, 8>(amplitude_stress_frames);
    const std::uint32_t* const low = batdeck::image::stack_low_water();
    Line()
        .str("stack used by the golden run: ")
        .u32(static_cast<std::uint32_t>(reinterpret_cast<const char*>(sp_before) -
                                        reinterpret_cast<const char*>(low)))
        .str(" bytes")
        .print();

    // The firmware assertion policy: the handler hook is called (and may return).
    const batdeck::assert_handler previous = batdeck::set_assert_handler(count_assert);
    volatile int two = 2;
    BATDECK_ASSERT(two == 3);
    (void)batdeck::set_assert_handler(previous);
    if (assert_calls != 1) {
        Line().str("FAIL: BATDECK_ASSERT did not call the handler hook").print();
        ++failures;
    }

    Line()
        .str("batdeck_m4_golden: ")
        .u32(frames_ok)
        .str("/")
        .u32(golden::frame_count)
        .str(" frames bit-identical to the host; ")
        .u32(failures)
        .str(" mismatches")
        .print();
    Line()
        .str("batdeck_m4_golden: ")
        .u32(adaptive_ok)
        .str("/")
        .u32(golden::adaptive_frame_count)
        .str(" adaptive frames bit-identical to the host; ")
        .u32(stress_frames)
        .str(" generated frames compared with the portable loops")
        .print();
    Line()
        .str("batdeck_m4_golden: ")
        .u32(amplitude_ok)
        .str("/")
        .u32(golden::amplitude_frame_count)
        .str(" amplitude frames bit-identical to the host; ")
        .u32(amplitude_stress_frames)
        .str(" generated amplitude frames compared with the portable loop (K_s 1, 2, 3, 5, 7, 8)")
        .print();
    Line().str(failures == 0 ? "PASS" : "FAIL").print();
    return failures == 0 ? 0 : 1;
}
