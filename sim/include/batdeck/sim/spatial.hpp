// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: flights with several sensors (issue 13: spatial perception).
///
/// A SensorSetup mounts any number of ultrasound sensors (ICU-30201, the echo model) and
/// laser ToF rangers (VL53L1, the ToF model) at any yaw on the deck. The firmware's own
/// components fly it: `hal::SensorArray` fires the ultrasound sensors by their
/// `hal::FiringSchedule` (with the cross-talk gate), every range goes into a
/// `control::ObstaclePicture`, and `control::DirectionController` steers.
///
/// Cross-talk: every ultrasound sensor that transmits in a slot pings the scene; each
/// sensor of the slot receives its own echoes plus every other transmitter's reflected and
/// direct paths (EchoModel::crosstalk_echoes), shifted by the difference of their trigger
/// times. A pitch-catch listener receives the transmitter's paths only; its first detection is
/// fused as a bistatic range at the pair's bisector (hal::BistaticGeometry), a picture source of
/// its own (`:pc` configurations). Not modelled: the
/// previous slot's late echoes (beyond the frame's 4.7 m they are below ~1500 LSB).
///
/// Deck: the ultrasound sensors sit `deck_radius_m` from the centre along their axes; the
/// BatDeck weighs 3 g with one sensor (+0.25 g per extra sensor, < 1 mW each); the
/// Multi-ranger deck 2 g and ~0.25 W (five VL53L1x, the up sensor unused here); a ToF
/// without the Multi-ranger is the one-sensor deck of the paper's comparison (2 g, 50 mW).
///
/// With one ultrasound sensor (or one ToF) at the centre the flight is the one of
/// `sim::fly()`, bit for bit: the same random streams, and the direction-aware controller
/// is the paper's controller when no side is seen.

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "batdeck/control/direction_controller.hpp"
#include "batdeck/control/obstacle_picture.hpp"
#include "batdeck/dsp/adaptive_pipeline.hpp"
#include "batdeck/dsp/pipeline.hpp"
#include "batdeck/hal/schedule.hpp"
#include "batdeck/hal/sensor_array.hpp"
#include "batdeck/sim/echo_model.hpp"
#include "batdeck/sim/flight.hpp"
#include "batdeck/sim/rng.hpp"
#include "batdeck/sim/scene.hpp"
#include "batdeck/sim/sim_port.hpp"
#include "batdeck/sim/simulator.hpp"
#include "batdeck/sim/tof_model.hpp"

namespace batdeck::sim {

/// One sensor on the deck.
struct SensorMountSpec {
    /// Ultrasound (ICU-30201) or laser ToF (VL53L1).
    SensorKind kind = SensorKind::ultrasound;
    double yaw_deg = 0.0;  ///< counter-clockwise from forward
};

/// Most ultrasound sensors a setup may have (the Crazyflie app's chip selects).
inline constexpr std::size_t max_ultrasound_sensors = 4;
/// Most sources of a setup's obstacle picture (12 sensors and 4 pitch-catch pairs).
inline constexpr std::size_t max_picture_sources = 16;

/// A sensor configuration of `explore --sensors`: the mounts, the firing schedule and whether the
/// ToF sensors are the Multi-ranger deck's.
struct SensorSetup {
    /// Its name (e.g. "us-front", "us-front+multiranger", "us-x4", "us-x2+tof").
    std::string name = "us-front";
    /// Every sensor and where it looks.
    std::vector<SensorMountSpec> mounts{{SensorKind::ultrasound, 0.0}};
    /// How the ultrasound sensors take turns.
    hal::ScheduleMode schedule = hal::ScheduleMode::groups;
    bool multiranger = false;     ///< the ToF sensors are the Multi-ranger deck's
    double deck_radius_m = 0.02;  ///< ultrasound sensors' distance from the centre
    /// Between the transmitters of a shared slot (hal::ArraySettings::trigger_spacing_us). 0:
    /// in sync (SonicLib's hardware-triggered group), so the direct path across the deck falls
    /// inside the ringdown mask; 1000 us lets the gate see foreign echoes jump, but moves the
    /// direct path of back-to-back sensors past the mask.
    std::uint32_t trigger_spacing_us = 0;
    /// The obstacle picture's memory (control::ObstaclePicture::set_memory_hold), seconds; < 0:
    /// the default, `default_memory_hold_s` with several sensors, none with one (the paper's).
    double memory_hold_s = -1.0;
    /// control::DirectionSettings::side_stop_m; < 0: its default.
    double side_stop_m = -1.0;
    /// The memory's hold with several sensors.
    static constexpr double default_memory_hold_s = 1.5;

    /// The memory's hold this setup flies with.
    [[nodiscard]] double memory_hold() const {
        if (memory_hold_s >= 0.0) { return memory_hold_s; }
        return mounts.size() > 1 ? default_memory_hold_s : 0.0;
    }

    /// Number of sensors of kind `k`.
    [[nodiscard]] std::size_t count(SensorKind k) const {
        return static_cast<std::size_t>(std::count_if(
            mounts.begin(), mounts.end(), [k](const SensorMountSpec& m) { return m.kind == k; }));
    }
};

/// The named configurations, or a list "us@0,us@90,tof@-90"; an optional ":groups", ":rr",
/// ":pc" or ":all" picks the schedule (default: groups), "/N" after it the trigger spacing in
/// microseconds (":all/1000"; default 0). Empty on error, with `error` set.
[[nodiscard]] inline std::optional<SensorSetup> parse_sensor_setup(const std::string& spec,
                                                                   std::string& error) {
    SensorSetup s;
    s.name = spec;
    s.mounts.clear();
    std::string body = spec;
    if (const auto colon = spec.rfind(':'); colon != std::string::npos) {
        body = spec.substr(0, colon);
        std::string mode = spec.substr(colon + 1);
        if (const auto slash = mode.find('/'); slash != std::string::npos) {  // ":groups/1000"
            const std::string us = mode.substr(slash + 1);
            mode = mode.substr(0, slash);
            if (us.empty() || us.size() > 5 ||
                us.find_first_not_of("0123456789") != std::string::npos) {
                error = "'" + us + "': the trigger spacing after / must be 0..99999 us";
                return std::nullopt;
            }
            s.trigger_spacing_us = static_cast<std::uint32_t>(std::stoul(us));
        }
        if (mode == "groups") {
            s.schedule = hal::ScheduleMode::groups;
        } else if (mode == "rr") {
            s.schedule = hal::ScheduleMode::round_robin;
        } else if (mode == "pc") {
            s.schedule = hal::ScheduleMode::pitch_catch;
        } else if (mode == "all") {
            s.schedule = hal::ScheduleMode::all_together;
        } else {
            error = "unknown schedule '" + mode + "' (groups, rr, pc or all)";
            return std::nullopt;
        }
    }
    const auto us = [&s](double yaw) { s.mounts.push_back({SensorKind::ultrasound, yaw}); };
    const auto tof = [&s](double yaw) { s.mounts.push_back({SensorKind::tof, yaw}); };
    const auto multiranger = [&]() {
        for (const double y : {0.0, 90.0, 180.0, -90.0}) { tof(y); }
        s.multiranger = true;
    };
    if (body == "us-front") {
        us(0.0);
    } else if (body == "tof-front") {
        tof(0.0);
    } else if (body == "multiranger") {
        multiranger();
    } else if (body == "us-front+multiranger") {
        us(0.0);
        multiranger();
    } else if (body == "us-x4") {
        for (const double y : {0.0, 90.0, 180.0, -90.0}) { us(y); }
    } else if (body == "us-x2") {
        us(30.0);
        us(-30.0);
    } else if (body == "us-x2+tof") {
        us(30.0);
        us(-30.0);
        tof(0.0);
    } else {
        std::stringstream in(body);
        std::string item;
        while (std::getline(in, item, ',')) {
            const auto at = item.find('@');
            const std::string kind = item.substr(0, at);
            double yaw = 0.0;
            if (at != std::string::npos) {
                try {
                    std::size_t used = 0;
                    yaw = std::stod(item.substr(at + 1), &used);
                    if (used != item.size() - at - 1 || !std::isfinite(yaw)) {
                        throw std::invalid_argument("trailing");
                    }
                } catch (const std::exception&) {
                    error = "'" + item + "': the yaw after @ must be a number of degrees";
                    return std::nullopt;
                }
                if (!(yaw >= -360.0 && yaw <= 360.0)) {  // the array refuses absurd mounts
                    error = "'" + item + "': the yaw after @ must be within -360 .. 360 degrees";
                    return std::nullopt;
                }
            }
            if (kind == "us") {
                us(yaw);
            } else if (kind == "tof") {
                tof(yaw);
            } else {
                error = "unknown sensor configuration '" + spec +
                        "' (us-front, tof-front, multiranger, us-front+multiranger, us-x4, "
                        "us-x2, us-x2+tof, or a list such as us@0,us@90,tof@-90)";
                return std::nullopt;
            }
        }
    }
    if (s.mounts.empty()) {
        error = "a sensor configuration needs at least one sensor";
        return std::nullopt;
    }
    if (s.count(SensorKind::ultrasound) > max_ultrasound_sensors) {
        error = "at most 4 ultrasound sensors (the deck's chip selects)";
        return std::nullopt;
    }
    if (s.mounts.size() > max_picture_sources) {
        error = "at most 12 sensors";
        return std::nullopt;
    }
    return s;
}

/// The pings of the slot being measured, shared by the ultrasound ports of one deck.
struct DeckWorld {
    /// The room.
    const Scene* scene = nullptr;
    std::vector<SensorPose> poses;  ///< per ultrasound sensor
    /// Simulation time, seconds: the ports' clock.
    double time_s = 0.0;
    bool crosstalk = true;  ///< false: each sensor hears only itself (the ideal schedule)

    /// One transmission of the slot.
    struct Ping {
        /// The sensor that transmitted.
        std::size_t sensor = 0;
        /// When, seconds.
        double t_s = 0.0;
    };
    /// The transmissions of the slot being measured.
    std::vector<Ping> pings;
};

/// Cross-talk statistics of a flight's ultrasound measurements (after the hover).
struct CrosstalkTruth {
    std::size_t measurements = 0;      ///< own-ping measurements scored
    std::size_t exposed = 0;           ///< ... in a slot with another transmitter
    std::size_t phantoms = 0;          ///< pipeline detections closer than every own echo,
                                       ///< explained by a foreign echo arriving earlier
    std::size_t trusted_phantoms = 0;  ///< ... that the gate let through as trusted
    std::size_t unconfirmed = 0;       ///< readings the gate held back

    /// Adds another flight's counts.
    CrosstalkTruth& operator+=(const CrosstalkTruth& o) {
        using T = CrosstalkTruth;
        add_members(*this, o, &T::measurements, &T::exposed, &T::phantoms, &T::trusted_phantoms,
                    &T::unconfirmed);
        return *this;
    }
};

/// What the pitch-catch listeners of a flight heard (after the hover), against the truth of the
/// transmitter's paths to them.
struct BistaticTruth {
    std::size_t listens = 0;     ///< listener frames of fusable pairs
    std::size_t fused = 0;       ///< ... converted to a range (BistaticGeometry said ok)
    std::size_t obstacles = 0;   ///< ... of which an obstacle
    std::size_t phantoms = 0;    ///< obstacles closer than every path of the transmitter's ping
    std::size_t refused = 0;     ///< listener frames the geometry refused
    double abs_error_sum = 0.0;  ///< |half path - the nearest path's half| of matched obstacles
    std::size_t matched = 0;     ///< obstacles within the truth tolerance of the nearest path

    /// Adds another flight's counts.
    BistaticTruth& operator+=(const BistaticTruth& o) {
        using T = BistaticTruth;
        add_members(*this, o, &T::listens, &T::fused, &T::obstacles, &T::phantoms, &T::refused,
                    &T::abs_error_sum, &T::matched);
        return *this;
    }
};

/// One ultrasound sensor's port on the shared deck: the firmware's SensorArray triggers,
/// listens and reads it.
class DeckPort : public RenderedPort {
public:
    /// Sensor `index` of the deck in `world`, rendered by `model` with `noise`, with its own random
    /// stream.
    DeckPort(DeckWorld& world, std::size_t index, EchoModel& model, MotorNoise& noise,
             std::uint64_t seed)
        : RenderedPort(model, noise, seed), world_(&world), index_(index) {}

    /// Accepts I/Q measurements the echo model can render (else bad_config).
    hal::PortStatus configure(const hal::MeasurementConfig& c) {
        return configure_for(world_->scene, c);
    }
    /// Transmits now and measures.
    hal::PortStatus trigger() { return trigger_after(0); }
    /// Transmits `delay_us` microseconds into the slot and measures (a shared slot's later
    /// transmitter).
    hal::PortStatus trigger_after(std::uint32_t delay_us) { return arm(delay_us, true); }
    /// Measures without transmitting, `delay_us` into the slot (a pitch-catch listener).
    hal::PortStatus listen_after(std::uint32_t delay_us) { return arm(delay_us, false); }

    /// Renders the frame now: every ping of the slot has been registered by then.
    hal::ReadResult read(std::span<IqSample> out) {
        if (!triggered_) { return {hal::PortStatus::timeout, 0, 0}; }
        triggered_ = false;
        const Scene& scene = *world_->scene;
        const SensorPose& me = world_->poses[index_];
        if (transmitting_) {
            model_->echoes(scene, me, echoes_);
        } else {
            echoes_.clear();
        }
        foreign_.clear();
        if (world_->crosstalk) {
            for (const DeckWorld::Ping& p : world_->pings) {
                if (p.sensor == index_) { continue; }
                model_->crosstalk_echoes(scene, world_->poses[p.sensor], me, p.t_s - t_s_,
                                         foreign_);
            }
        }
        if (foreign_.empty()) {
            render(echoes_, transmitting_);
        } else {
            all_ = echoes_;
            all_.insert(all_.end(), foreign_.begin(), foreign_.end());
            render(all_, transmitting_);
        }
        return copy_out(out, us_of(t_s_));
    }

    /// The world's time in microseconds.
    [[nodiscard]] std::uint64_t now_us() const { return us_of(world_->time_s); }
    /// Echoes of other sensors' pings in the latest frame (cross-talk).
    [[nodiscard]] const std::vector<Echo>& foreign() const { return foreign_; }

private:
    hal::PortStatus arm(std::uint32_t delay_us, bool transmit) {
        if (!configured_) { return hal::PortStatus::not_configured; }
        // a new slot: the previous slot's pings are gone (their echoes have died out)
        std::erase_if(world_->pings,
                      [&](const DeckWorld::Ping& p) { return p.t_s < world_->time_s - 1e-4; });
        t_s_ = world_->time_s + static_cast<double>(delay_us) * 1e-6;
        if (transmit) { world_->pings.push_back({index_, t_s_}); }
        transmitting_ = transmit;
        triggered_ = true;
        return hal::PortStatus::ok;
    }

    DeckWorld* world_;
    std::size_t index_;
    std::vector<Echo> foreign_;
    std::vector<Echo> all_;
    double t_s_ = 0.0;
    bool transmitting_ = true;
};

static_assert(hal::IqPort<DeckPort>);

/// The outcome of one flight of a sensor setup.
struct SpatialResult {
    /// The flight itself (as for one sensor).
    FlightResult flight;
    /// Its cross-talk statistics.
    CrosstalkTruth crosstalk;
    /// Its pitch-catch listeners' statistics (zero unless the schedule is pitch-catch).
    BistaticTruth bistatic;
    std::size_t slots = 0;  ///< the schedule's slot count
};

namespace detail {

template <class Pipeline>
[[nodiscard]] SpatialResult fly_setup_with(const Scene& scene, const FlightOptions& opt,
                                           const SensorSetup& setup, const MeasurementSink& sink) {
    SpatialResult out;
    FlightResult& res = out.flight;
    const std::size_t n_us = setup.count(SensorKind::ultrasound);
    const std::size_t n_tof = setup.count(SensorKind::tof);
    res.sensor = n_us > 0 ? SensorKind::ultrasound : SensorKind::tof;
    res.detector = opt.detector;
    res.seed = opt.seed;
    Rng start_rng(mix_seed(opt.seed, 11));
    Rng battery_rng(mix_seed(opt.seed, 12));
    const Eigen::Vector3d start = opt.start ? *opt.start
                                            : random_start(scene, scene.flight_height_m,
                                                           opt.min_start_clearance_m, start_rng);
    res.start = start;

    DroneParams dp = opt.drone;
    if (n_us == 0) {
        dp.deck_mass_g = 2.0;  // the Multi-ranger, or the paper's one-VL53L1 deck
        dp.sensor_power_w = setup.multiranger ? 5.0 * opt.tof.power_w
                                              : static_cast<double>(n_tof) * opt.tof.power_w;
    } else {
        dp.deck_mass_g += 0.25 * static_cast<double>(n_us - 1) + (n_tof > 0 ? 2.0 : 0.0);
        dp.sensor_power_w = static_cast<double>(n_us) * dp.sensor_power_w +
                            (setup.multiranger ? 5.0 * opt.tof.power_w
                                               : static_cast<double>(n_tof) * opt.tof.power_w);
    }
    const double usable = battery_rng.uniform(dp.usable_min, dp.usable_max);
    const double budget_j = dp.battery_j() * usable;
    res.endurance_s = budget_j / dp.power_w();

    FlightModel drone(dp, scene.flight_height_m, Rng(mix_seed(opt.seed, 13)));
    drone.place(start.head<2>(), start.z());
    const double period_s = static_cast<double>(opt.measurement.period_ms) * 1e-3;

    // the sensors: ultrasound ports on one deck, ToF models
    std::vector<SensorMountSpec> us_mounts;
    std::vector<SensorMountSpec> tof_mounts;
    for (const SensorMountSpec& m : setup.mounts) {
        (m.kind == SensorKind::ultrasound ? us_mounts : tof_mounts).push_back(m);
    }
    const Scene free_space = free_space_of(scene);
    DeckWorld deck;
    deck.scene = &scene;
    deck.poses.resize(n_us);
    SensorPose centre;
    const auto sensor_pose = [&](const SensorMountSpec& m, double radius) {
        const DroneState& s = drone.state();
        const double a = m.yaw_deg * std::numbers::pi / 180.0;
        SensorPose p;
        const double yaw = s.yaw + a;
        p.position = s.position + radius * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
        p.yaw = std::remainder(yaw, 2.0 * std::numbers::pi);
        // nose-up pitch tilts a forward sensor up, a backward one down, a side one not
        p.pitch = opt.model_pitch ? s.pitch * std::cos(a) : 0.0;
        p.velocity = Eigen::Vector3d(s.velocity.x(), s.velocity.y(), 0.0);
        return p;
    };
    const auto sync_world = [&]() {
        const DroneState& s = drone.state();
        for (std::size_t i = 0; i < n_us; ++i) {
            deck.poses[i] = sensor_pose(us_mounts[i], setup.deck_radius_m);
        }
        centre.position = s.position;
        centre.yaw = s.yaw;
        centre.pitch = opt.model_pitch ? s.pitch : 0.0;
        centre.velocity = Eigen::Vector3d(s.velocity.x(), s.velocity.y(), 0.0);
        deck.time_s = s.time_s;
    };
    sync_world();

    // the same random streams as fly() for the first sensor of each kind
    std::vector<EchoModel> models;
    std::vector<MotorNoise> noises;
    std::vector<DeckPort> ports;
    std::vector<Pipeline> pipelines(std::max<std::size_t>(n_us, 1));
    std::vector<Pipeline> listen_pipelines(std::max<std::size_t>(n_us, 1));
    models.reserve(n_us);
    noises.reserve(n_us);
    ports.reserve(n_us);
    for (std::size_t i = 0; i < n_us; ++i) {
        models.emplace_back(opt.ultrasound, scene.air);
        noises.emplace_back(opt.ultrasound.noise);
    }
    for (std::size_t i = 0; i < n_us; ++i) {
        ports.emplace_back(deck, i, models[i], noises[i],
                           i == 0 ? mix_seed(opt.seed, 14) : mix_seed(opt.seed, 100 + i));
    }
    // the listen pipelines too: they run the same detector as the sensors' own
    for (std::vector<Pipeline>* group : {&pipelines, &listen_pipelines}) {
        for (Pipeline& p : *group) {
            if constexpr (requires { p.configure(opt.adaptive); }) {
                if (p.configure(opt.adaptive) != ConfigStatus::ok) {
                    res.cause = "invalid adaptive settings";
                    return out;
                }
            }
        }
    }
    std::vector<IqSample> buffer(opt.measurement.samples);
    using Array = hal::SensorArray<DeckPort, Pipeline, max_ultrasound_sensors>;
    DeckPort* port_ptrs[max_ultrasound_sensors]{};
    Pipeline* pipe_ptrs[max_ultrasound_sensors]{};
    Pipeline* listen_ptrs[max_ultrasound_sensors]{};
    hal::SensorMount hal_mounts[max_ultrasound_sensors]{};
    for (std::size_t i = 0; i < n_us; ++i) {
        port_ptrs[i] = &ports[i];
        pipe_ptrs[i] = &pipelines[i];
        listen_ptrs[i] = &listen_pipelines[i];
        const double a = us_mounts[i].yaw_deg * std::numbers::pi / 180.0;
        hal_mounts[i].yaw_deg = static_cast<float>(us_mounts[i].yaw_deg);
        hal_mounts[i].x_m = static_cast<float>(setup.deck_radius_m * std::cos(a));
        hal_mounts[i].y_m = static_cast<float>(setup.deck_radius_m * std::sin(a));
    }
    Array array(port_ptrs, pipe_ptrs, std::span<IqSample>(buffer), listen_ptrs);
    hal::ArraySettings array_settings;
    array_settings.schedule.mode = setup.schedule;
    array_settings.trigger_spacing_us = setup.trigger_spacing_us;
    if (n_us > 0) {
        // A flight whose sensors never started is no flight: it must not count as one without
        // a crash.
        if (const hal::ArrayStartResult st =
                array.start(hal_mounts, n_us, opt.measurement, array_settings);
            !st.ok()) {
            throw std::runtime_error(std::string("configuration ") + setup.name +
                                     ": the sensor array did not start: " + hal::to_string(st));
        }
        out.slots = array.schedule().slot_count();
    }
    hal::BistaticGeometry<max_ultrasound_sensors> geometry;
    const bool pitch_catch = setup.schedule == hal::ScheduleMode::pitch_catch && n_us > 1;
    if (pitch_catch && geometry.configure(hal_mounts, n_us) != hal::BistaticStatus::ok) {
        res.cause = "invalid sensor setup";
        return out;
    }

    // the picture: ultrasound sources 0..n_us-1 (own pings), then their pitch-catch
    // listening, then the ToF sensors
    control::RangeSource sources[max_picture_sources]{};
    std::size_t n_src = 0;
    std::uint8_t own_src[max_ultrasound_sensors]{0xFF, 0xFF, 0xFF, 0xFF};
    std::uint8_t listen_src[max_ultrasound_sensors]{0xFF, 0xFF, 0xFF, 0xFF};
    for (std::size_t i = 0; i < n_us; ++i) {
        const double revisit_s =
            static_cast<double>(std::max<std::size_t>(array.schedule().revisit_slots(i), 1)) *
            period_s;
        own_src[i] = static_cast<std::uint8_t>(n_src);
        sources[n_src++] = {static_cast<float>(us_mounts[i].yaw_deg),
                            control::RangeSensorKind::ultrasound,
                            static_cast<float>(revisit_s + 0.04)};
    }
    for (std::size_t i = 0; pitch_catch && i < n_us; ++i) {
        const std::uint8_t tx = array.schedule().listens_to(i);
        if (tx == hal::FiringSchedule<max_ultrasound_sensors>::no_partner ||
            !geometry.fusable(tx, i)) {
            continue;
        }
        const double revisit_s = static_cast<double>(std::max<std::size_t>(
                                     array.schedule().listen_revisit_slots(i), 1)) *
                                 period_s;
        listen_src[i] = static_cast<std::uint8_t>(n_src);
        sources[n_src++] = {geometry.bearing_deg(tx, i), control::RangeSensorKind::bistatic,
                            static_cast<float>(revisit_s + 0.04)};
    }
    const std::size_t first_tof = n_src;
    for (const SensorMountSpec& m : tof_mounts) {
        sources[n_src++] = {static_cast<float>(m.yaw_deg), control::RangeSensorKind::tof,
                            static_cast<float>(period_s + 0.04)};
    }
    control::ObstaclePicture<max_picture_sources> picture;
    if (picture.configure(sources, n_src) != control::PictureStatus::ok ||
        picture.set_memory_hold(static_cast<float>(setup.memory_hold())) !=
            control::PictureStatus::ok) {
        res.cause = "invalid sensor setup";
        return out;
    }
    // the state estimate the memory is kept in: the velocity the loop believes it flies
    // (the Flow deck's, without the drift it cannot see) and the gyro's yaw
    Eigen::Vector2d odometry = start.head<2>();
    control::DirectionController controller(mix_seed(opt.seed, 15));
    if (setup.side_stop_m >= 0.0) {
        control::DirectionSettings ds;
        ds.side_stop_m = static_cast<float>(setup.side_stop_m);
        if (controller.configure(ds) != ConfigStatus::ok) {
            res.cause = "invalid controller settings";
            return out;
        }
    }
    std::vector<TofModel> tofs(n_tof, TofModel(opt.tof));
    std::vector<Rng> tof_rngs;
    for (std::size_t k = 0; k < n_tof; ++k) {
        tof_rngs.emplace_back(k == 0 ? mix_seed(opt.seed, 16) : mix_seed(opt.seed, 200 + k));
    }

    const double truth_level =
        opt.truth_level_lsb >= 0.0 ? opt.truth_level_lsb : 2.0 * opt.ultrasound.noise.mean_lsb;
    const double noise_level = opt.ultrasound.noise.mean_lsb;
    const std::size_t hover_n = opt.hover_count();

    control::Setpoint active{};
    double next_path_t = 0.0;
    const auto substeps = static_cast<int>(std::lround(period_s / opt.substep_s));
    const double dt = period_s / substeps;
    for (std::size_t m = 0;; ++m) {
        const bool hover = m < hover_n;
        const DroneState& s = drone.state();
        MeasurementRecord rec;
        rec.t_s = s.time_s;
        rec.hover = hover;
        control::Setpoint sp{};
        float step_dt = static_cast<float>(period_s);
        picture.set_pose(static_cast<float>(odometry.x()), static_cast<float>(odometry.y()),
                         static_cast<float>(s.yaw * 180.0 / std::numbers::pi));
        if (n_us > 0) {
            deck.scene = hover && opt.hover_view == HoverView::free_space ? &free_space : &scene;
            const hal::ArrayStep<max_ultrasound_sensors> st = array.step();
            step_dt = st.dt_s;
            if (pitch_catch) {
                Array::publish(st, picture, own_src, listen_src, geometry);
            } else {
                Array::publish(st, picture, own_src, listen_src);
            }
            for (std::size_t k = 0; k < st.count; ++k) {
                const hal::ArrayReading& r = st.readings[k];
                if (r.listening && !hover && listen_src[r.sensor] != 0xFF) {
                    // the truth: the nearest reflected path of the transmitter's ping
                    BistaticTruth& b = out.bistatic;
                    ++b.listens;
                    const hal::BistaticRange br = Array::bistatic(st, r, geometry);
                    if (!br.ok()) {
                        ++b.refused;
                        continue;
                    }
                    ++b.fused;
                    if (br.range.kind != control::RangeMeasurement::Kind::obstacle) { continue; }
                    ++b.obstacles;
                    const double half = static_cast<double>(r.detection.distance_m);
                    // (not the direct path across the deck: it lies inside the mask)
                    double truth = std::numeric_limits<double>::infinity();
                    for (const Echo& e : ports[r.sensor].foreign()) {
                        if (e.obstacle != EchoModel::direct_path &&
                            std::abs(e.amplitude) >= truth_level && e.distance_m < truth) {
                            truth = e.distance_m;
                        }
                    }
                    if (half < truth - opt.truth_tolerance_m) { ++b.phantoms; }
                    if (std::abs(half - truth) <= opt.truth_tolerance_m) {
                        ++b.matched;
                        b.abs_error_sum += std::abs(half - truth);
                    }
                    continue;
                }
                if (r.listening || hover) { continue; }
                const DeckPort& port = ports[r.sensor];
                const bool target = r.fresh() && r.detection.has_target();
                const double d = target ? static_cast<double>(r.detection.distance_m) : 0.0;
                // the truth: the nearest echo of the sensor's own ping
                DetectionTruth& t = res.truth;
                const double truth = nearest_echo_m(port.echoes(), truth_level);
                ++t.measurements;
                if (!std::isfinite(truth)) {
                    ++t.free;
                    if (target) { ++t.free_alarms; }
                }
                const bool phantom = target && d < truth - opt.truth_tolerance_m;
                if (phantom) { ++t.phantoms; }
                if (target &&
                    d < nearest_echo_m(port.echoes(), noise_level) - opt.truth_tolerance_m) {
                    ++t.noise_alarms;
                }
                if (target && std::abs(d - truth) <= opt.truth_tolerance_m) {
                    ++t.matched;
                    t.abs_error_sum += std::abs(d - truth);
                }
                if (truth < opt.near_m) {
                    ++t.near;
                    if (!target || d > truth + opt.truth_tolerance_m) { ++t.near_missed; }
                }
                CrosstalkTruth& x = out.crosstalk;
                ++x.measurements;
                if (r.exposed) { ++x.exposed; }
                if (r.verdict == hal::CrosstalkVerdict::unconfirmed) { ++x.unconfirmed; }
                const double foreign = nearest_echo_m(port.foreign(), truth_level);
                if (phantom && foreign < truth - opt.truth_tolerance_m &&
                    foreign <= d + opt.truth_tolerance_m) {
                    ++x.phantoms;
                    if (r.trust() == control::Trust::trusted) { ++x.trusted_phantoms; }
                }
            }
            if (n_us == 1 && st.count == 1) {
                rec.iq = ports[0].frame();
                rec.target = st.readings[0].fresh() && st.readings[0].detection.has_target();
                rec.distance_m = st.readings[0].detection.distance_m;
                for (const Echo& e : ports[0].echoes()) {
                    if (std::abs(e.amplitude) >= truth_level &&
                        e.distance_m < rec.truth_distance_m) {
                        rec.truth_distance_m = e.distance_m;
                        rec.truth_obstacle = e.obstacle;
                    }
                }
            }
        }
        const std::uint64_t t_us =
            static_cast<std::uint64_t>(std::max(0.0, std::round(s.time_s * 1e6)));
        if (!hover) {
            for (std::size_t k = 0; k < n_tof; ++k) {
                SensorPose p = centre;
                const double a = tof_mounts[k].yaw_deg * std::numbers::pi / 180.0;
                p.yaw = std::remainder(centre.yaw + a, 2.0 * std::numbers::pi);
                p.pitch = opt.model_pitch ? s.pitch * std::cos(a) : 0.0;
                const TofReading r = tofs[k].measure(scene, p, tof_rngs[k]);
                picture.update(first_tof + k,
                               r.target ? control::RangeMeasurement::obstacle_at(
                                              static_cast<float>(r.distance_m))
                                        : control::RangeMeasurement::free_range(),
                               t_us);
                if (n_us == 0 && k == 0) {
                    rec.target = r.target;
                    rec.distance_m = r.distance_m;
                }
            }
            sp = controller(picture, t_us, step_dt);
            const control::SectorRange& f = controller.view().forward;
            if (n_us + n_tof > 1) {
                rec.target = f.range.kind == control::RangeMeasurement::Kind::obstacle;
                rec.distance_m = f.range.distance_m;
            }
        }
        rec.forward_mps = sp.forward_mps;
        rec.yaw_rate_dps = sp.yaw_rate_dps;
        if (hover) {
            ++res.hover_measurements;
        } else {
            ++res.measurements;
            if (rec.target) { ++res.detections; }
        }
        if (sink) { sink(rec); }
        if (s.time_s >= next_path_t) {
            PathPoint p;
            p.t_s = s.time_s;
            p.x = s.position.x();
            p.y = s.position.y();
            p.yaw = s.yaw;
            if (rec.target) { p.detected_m = rec.distance_m; }
            res.path.push_back(p);
            next_path_t += opt.path_interval_s;
        }

        bool ended = false;
        for (int k = 0; k < substeps; ++k) {
            drone.advance(active, dt);
            const DroneState& now = drone.state();
            odometry += now.tracked * dt;
            if (now.energy_j >= budget_j) {
                res.cause = "battery";
                ended = true;
                break;
            }
            if (const auto hit = find_collision(scene, now.position, dp)) {
                if (opt.stop_on_crash || hit->out_of_area) {
                    res.crashed = true;
                    res.cause = crash_cause(scene, *hit);
                    res.category = crash_category(scene, *hit);
                    res.material = scene.material_of(hit->obstacle).name;
                    ended = true;
                    break;
                }
                ++res.contacts;
            }
        }
        active = sp;
        sync_world();
        if (ended || drone.state().time_s >= opt.max_time_s) { break; }
    }
    if (res.cause.empty()) { res.cause = "time limit"; }
    const DroneState& s = drone.state();
    res.time_s = s.time_s;
    res.distance_m = s.distance_m;
    PathPoint last;
    last.t_s = s.time_s;
    last.x = s.position.x();
    last.y = s.position.y();
    last.yaw = s.yaw;
    res.path.push_back(last);
    return out;
}

}  // namespace detail

/// Flies one flight with the sensors of `setup` (FlightOptions::sensor is ignored; the
/// detector applies to every ultrasound sensor).
[[nodiscard]] inline SpatialResult fly_setup(const Scene& scene, const FlightOptions& opt,
                                             const SensorSetup& setup,
                                             const MeasurementSink& sink = {}) {
    if (opt.detector == Detector::adaptive && setup.count(SensorKind::ultrasound) > 0) {
        return detail::fly_setup_with<batdeck::adaptive_pipeline>(scene, opt, setup, sink);
    }
    return detail::fly_setup_with<batdeck::reference_pipeline>(scene, opt, setup, sink);
}

/// Flies one flight of the paper's one-sensor drone (FlightOptions::sensor at the deck's
/// centre, looking forward): the start-up hover (FlightOptions::hover_measurements), then
/// random exploration until a crash, the battery or max_time_s ends it. With one sensor the
/// array has one slot, the picture one source, and the direction-aware controller is the
/// paper's OaController, so this is the SensingLoop's flight (tests/sim/spatial_test.cpp).
[[nodiscard]] inline FlightResult fly(const Scene& scene, const FlightOptions& opt,
                                      const MeasurementSink& sink = {}) {
    SensorSetup one;
    one.name = opt.sensor == SensorKind::tof ? "tof-front" : "us-front";
    one.mounts = {{opt.sensor, 0.0}};
    one.deck_radius_m = 0.0;
    return fly_setup(scene, opt, one, sink).flight;
}

}  // namespace batdeck::sim
