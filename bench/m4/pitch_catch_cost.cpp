// SPDX-License-Identifier: Apache-2.0
// batdeck_m4_cost, second translation unit: the pitch-catch period of issue 13 (a transmitter and
// its partner listening, the listener's echo fused as a bistatic range, the Multi-ranger's four
// ToF ranges, the obstacle picture with the four pairs' sources and the direction controller).
// In a translation unit of its own because a second deck of another picture size next to the
// others changes which shared functions the compiler inlines in the other spatial rows (by up to
// 2 %): here it cannot touch their code.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "batdeck/batdeck.hpp"
#include "batdeck/control/direction_controller.hpp"
#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/hal/bistatic.hpp"
#include "batdeck/hal/sensor_array.hpp"
#include "golden/golden_vectors.hpp"
#include "pitch_catch_cost.hpp"
#include "spatial_port.hpp"

extern "C" void batdeck_cost_mark(std::uint32_t id);

namespace {

using batdeck::IqSample;
constexpr std::size_t N = 340;

// spatial::Port (spatial_port.hpp) that can also listen (pitch-catch), time-stamped in sync.
struct PitchCatchPort : spatial::Port {
    batdeck::hal::PortStatus listen_after(std::uint32_t delay_us) {
        return trigger_after(delay_us);
    }
};

struct PitchCatchDeck {
    using Pipeline = batdeck::reference_pipeline;
    using Array = batdeck::hal::SensorArray<PitchCatchPort, Pipeline, 4>;
    std::uint64_t clock = 1'000'000;
    PitchCatchPort ports[4];
    Pipeline pipelines[4];
    Pipeline listen[4];
    alignas(4) std::array<IqSample, N> buffer{};  // the DMA target, shared by the sensors
    alignas(4) std::array<IqSample, N> frames[4]{};
    Array array;
    batdeck::hal::BistaticGeometry<4> geometry;
    batdeck::control::ObstaclePicture<12> picture;
    batdeck::control::DirectionController controller{1};
    std::uint8_t listen_src[4] = {0xFF, 0xFF, 0xFF, 0xFF};

    PitchCatchDeck()
        : array({&ports[0], &ports[1], &ports[2], &ports[3]},
                {&pipelines[0], &pipelines[1], &pipelines[2], &pipelines[3]},
                std::span<IqSample>(buffer), {&listen[0], &listen[1], &listen[2], &listen[3]}) {
        for (std::size_t i = 0; i < 4; ++i) {
            ports[i].next = frames[i].data();
            ports[i].clock = &clock;
        }
    }
    // us-x4 under pitch-catch: 9 slots, each sensor listening to its clockwise neighbour
    bool start() {
        constexpr batdeck::hal::SensorMount x4[4] = {{0.0F, 0.02F, 0.0F, 50000.0F},
                                                     {90.0F, 0.0F, 0.02F, 50000.0F},
                                                     {180.0F, -0.02F, 0.0F, 50000.0F},
                                                     {-90.0F, 0.0F, -0.02F, 50000.0F}};
        batdeck::hal::ArraySettings a;
        a.schedule.mode = batdeck::hal::ScheduleMode::pitch_catch;
        if (array.start(x4, 4, batdeck::hal::MeasurementConfig{}, a) !=
                batdeck::hal::PortStatus::ok ||
            geometry.configure(x4, 4) != batdeck::hal::BistaticStatus::ok) {
            return false;
        }
        using K = batdeck::control::RangeSensorKind;
        batdeck::control::RangeSource src[12] = {
            {0.0F, K::ultrasound, 0.16F},   {90.0F, K::ultrasound, 0.16F},
            {180.0F, K::ultrasound, 0.16F}, {-90.0F, K::ultrasound, 0.16F},
            {0.0F, K::tof, 0.07F},          {90.0F, K::tof, 0.07F},
            {180.0F, K::tof, 0.07F},        {-90.0F, K::tof, 0.07F}};
        std::size_t n = 8;
        for (std::size_t i = 0; i < 4; ++i) {
            const std::uint8_t tx = array.schedule().listens_to(i);
            if (!geometry.fusable(tx, i)) { return false; }
            listen_src[i] = static_cast<std::uint8_t>(n);
            src[n++] = {geometry.bearing_deg(tx, i), K::bistatic, 0.31F};
        }
        return array.schedule().slot_count() == 9 &&
               picture.configure(src, n) == batdeck::control::PictureStatus::ok;
    }
    void period(const float (&tof_m)[4]) {
        clock += 30'000;
        const batdeck::hal::ArrayStep<4> st = array.step();
        constexpr std::uint8_t own[4] = {0, 1, 2, 3};
        Array::publish(st, picture, own, listen_src, geometry);
        // the ToF loop as SpatialDeck::fuse's, written out (a shared helper changes its code)
        for (std::size_t k = 0; k < 4; ++k) {
            picture.update(4 + k,
                           tof_m[k] > 0.0F
                               ? batdeck::control::RangeMeasurement::obstacle_at(tof_m[k])
                               : batdeck::control::RangeMeasurement::free_range(),
                           clock);
        }
        (void)controller(picture, clock, st.dt_s);
    }
};

}  // namespace

namespace batdeck_cost {

std::uint32_t pitch_catch_state_bytes() {
    return static_cast<std::uint32_t>(
        sizeof(PitchCatchDeck::Array) + sizeof(PitchCatchDeck::pipelines) +
        sizeof(PitchCatchDeck::listen) + sizeof(PitchCatchDeck::geometry) +
        sizeof(PitchCatchDeck::picture) + sizeof(PitchCatchDeck::controller) +
        sizeof(PitchCatchDeck::buffer));
}

unsigned pitch_catch_costs(std::uint32_t region) {
    PitchCatchDeck deck;  // on the stack: no global constructors, no guard variables
    if (!deck.start()) { return 1; }
    std::uint32_t realistic[batdeck::golden::frame_count] = {};
    const std::uint32_t count = spatial::realistic_frames(realistic);
    // the same frames and ToF ranges as the other spatial rows
    batdeck::control::Pcg32 rng{0x5A7ULL, 0x13ULL};
    float tof_m[4] = {};
    for (std::uint32_t p = 0; p < 120; ++p) {
        for (std::size_t i = 0; i < 4; ++i) {
            const std::uint32_t k = realistic[(4 * p + i) % count];
            std::memcpy(deck.frames[i].data(), batdeck::golden::frames[k], sizeof deck.frames[i]);
        }
        spatial::tof_ranges(rng, tof_m);
        if (p < 2) {
            deck.period(tof_m);
            continue;
        }
        batdeck_cost_mark(region);
        deck.period(tof_m);
        batdeck_cost_mark(0);
    }
    return 0;
}

}  // namespace batdeck_cost
