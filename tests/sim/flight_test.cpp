// SPDX-License-Identifier: Apache-2.0
// Flights: repeatability, collisions (under a table), battery, obstacle avoidance.

#include <batdeck/sim/office.hpp>
#include <batdeck/sim/simulator.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {

using batdeck::sim::DroneParams;
using batdeck::sim::FlightOptions;
using batdeck::sim::FlightResult;
using batdeck::sim::Scene;
using batdeck::sim::SensorKind;

void expect_same(const FlightResult& a, const FlightResult& b) {
    EXPECT_EQ(a.time_s, b.time_s);
    EXPECT_EQ(a.distance_m, b.distance_m);
    EXPECT_EQ(a.cause, b.cause);
    EXPECT_EQ(a.measurements, b.measurements);
    EXPECT_EQ(a.detections, b.detections);
    ASSERT_EQ(a.path.size(), b.path.size());
    for (std::size_t i = 0; i < a.path.size(); ++i) {
        EXPECT_EQ(a.path[i].x, b.path[i].x);
        EXPECT_EQ(a.path[i].y, b.path[i].y);
        EXPECT_EQ(a.path[i].yaw, b.path[i].yaw);
    }
}

TEST(Flight, ASeedRepeatsARunExactly) {
    const Scene office = batdeck::sim::office_scene();
    for (const SensorKind k : {SensorKind::ultrasound, SensorKind::tof}) {
        FlightOptions o;
        o.sensor = k;
        o.seed = 77;
        o.max_time_s = 12.0;
        const FlightResult a = batdeck::sim::fly(office, o);
        const FlightResult b = batdeck::sim::fly(office, o);
        expect_same(a, b);
        o.seed = 78;
        const FlightResult c = batdeck::sim::fly(office, o);
        EXPECT_NE(a.start.x(), c.start.x());
    }
}

TEST(Flight, BothSensorsOfOneSeedStartAlikeWithTheSameBattery) {
    const Scene office = batdeck::sim::office_scene();
    FlightOptions o;
    o.seed = 5;
    o.max_time_s = 1.0;
    const FlightResult us = batdeck::sim::fly(office, o);
    o.sensor = SensorKind::tof;
    const FlightResult tof = batdeck::sim::fly(office, o);
    EXPECT_EQ(us.start, tof.start);
    EXPECT_GT(us.endurance_s, tof.endurance_s * 0.9);  // the ToF deck is lighter: ~4 % more
    EXPECT_LT(us.endurance_s, tof.endurance_s);
}

// A scene whose start area has no free point started every flight at the area's centre,
// inside the obstacle: a "crash" at 0 s, counted in the tables. The tools and Python refuse it.
TEST(Flight, AStartAreaWithoutAFreePointIsNamed) {
    const double clear = FlightOptions{}.min_start_clearance_m;
    const Scene office = batdeck::sim::office_scene();
    EXPECT_EQ(batdeck::sim::start_area_problem(office, office.flight_height_m, clear), "");
    Scene blocked;
    blocked.name = "blocked";
    blocked.area_min = {0.1, 0.1};
    blocked.area_max = {9.9, 6.9};
    blocked.add_box("block", "concrete", {5.0, 3.5}, {12.0, 9.0}, 0.0, 2.8);
    blocked.finalize();
    EXPECT_EQ(batdeck::sim::start_area_problem(blocked, 0.7, clear),
              "scene 'blocked': no point of its area is 0.50 m clear of every obstacle at the "
              "flight height (every flight would start inside one and crash at 0 s)");
    // under a table that covers the area the drone is free at 0.3 m, not at 0.7 m
    Scene table;
    table.area_min = {0.1, 0.1};
    table.area_max = {9.9, 6.9};
    table.add_box("table", "wood", {5.0, 3.5}, {12.0, 9.0}, 0.715, 0.74);
    table.finalize();
    EXPECT_EQ(batdeck::sim::start_area_problem(table, 0.2, clear), "");
    EXPECT_NE(batdeck::sim::start_area_problem(table, 0.7, clear), "");
}

TEST(Flight, ATenCentimetreDroneHitsATableTopFromBelow) {
    Scene s;
    s.add_box("desk", "wood", {0.0, 0.0}, {1.6, 0.8}, 0.715, 0.74);
    s.finalize();
    const DroneParams d;
    const auto hit = batdeck::sim::find_collision(s, {0.0, 0.0, 0.70}, d);
    ASSERT_TRUE(hit.has_value());
    EXPECT_TRUE(hit->from_below);
    EXPECT_EQ(batdeck::sim::crash_cause(s, *hit), "under desk");
    EXPECT_EQ(batdeck::sim::crash_category(s, *hit), "under table");
    // lower, it flies under the table; beside it (more than its radius away), it is clear
    EXPECT_FALSE(batdeck::sim::find_collision(s, {0.0, 0.0, 0.60}, d).has_value());
    // (the desk's edge is at x = 0.8; the propeller envelope reaches 0.065 m)
    EXPECT_DOUBLE_EQ(d.radius_m, 0.065);
    EXPECT_FALSE(
        batdeck::sim::find_collision(s, {0.8 + d.radius_m + 0.005, 0.0, 0.70}, d).has_value());
    EXPECT_TRUE(
        batdeck::sim::find_collision(s, {0.8 + d.radius_m - 0.005, 0.0, 0.70}, d).has_value());
}

TEST(Flight, BatteryLastsAsThePapersFlights) {
    const DroneParams d;
    // 350 mAh x 3.7 V at ~11 W: 287 .. 430 s in the paper's battery-limited flights
    const double lo = d.battery_j() * d.usable_min / d.power_w();
    const double hi = d.battery_j() * d.usable_max / d.power_w();
    EXPECT_GT(lo, 270.0);
    EXPECT_LT(lo, 300.0);
    EXPECT_GT(hi, 410.0);
    EXPECT_LT(hi, 440.0);
}

TEST(Flight, TheVelocityIsTrackedWithALag) {
    batdeck::sim::FlightModel m(DroneParams{}, 0.7, batdeck::sim::Rng(1));
    m.place({0.0, 0.0}, 0.0);
    batdeck::control::Setpoint sp;
    sp.forward_mps = 1.0F;
    for (int i = 0; i < 40; ++i) { m.advance(sp, 0.005); }  // 0.2 s = one time constant
    EXPECT_NEAR(m.state().tracked.x(), 1.0 - std::exp(-1.0), 0.02);
    sp.forward_mps = 0.0F;
    sp.yaw_rate_dps = 90.0F;
    for (int i = 0; i < 400; ++i) { m.advance(sp, 0.005); }  // 2 s at 90 °/s
    EXPECT_NEAR(std::remainder(m.state().yaw, 2.0 * M_PI), std::remainder(M_PI - 0.16, 2 * M_PI),
                0.3);
}

// A 6 m x 6 m room around the origin; its east wall of `east` material.
Scene room(const char* east) {
    Scene s;
    s.area_min = {-2.9, -2.9};
    s.area_max = {2.9, 2.9};
    s.add_box("wall", "concrete", {-3.1, 0.0}, {0.2, 6.4}, 0.0, 2.8);
    s.add_box("wall", "concrete", {0.0, 3.1}, {6.4, 0.2}, 0.0, 2.8);
    s.add_box("wall", "concrete", {0.0, -3.1}, {6.4, 0.2}, 0.0, 2.8);
    s.add_box(std::string(east) == "glass" ? "glass door" : "wall", east, {3.006, 0.0},
              {0.012, 6.0}, 0.0, 2.8);
    s.finalize();
    return s;
}

TEST(Flight, TheUltrasoundDroneTurnsAwayFromAWall) {
    const Scene s = room("concrete");
    FlightOptions o;
    o.seed = 3;
    o.max_time_s = 15.0;
    o.start = Eigen::Vector3d(0.0, 0.0, 0.0);  // 3 m from the east wall, facing it
    const FlightResult r = batdeck::sim::fly(s, o);
    EXPECT_FALSE(r.crashed) << r.cause;
    EXPECT_GT(r.detections, 50U);
}

TEST(Flight, TheToFDroneFliesIntoGlass) {
    const Scene s = room("glass");
    FlightOptions o;
    o.sensor = SensorKind::tof;
    o.seed = 3;
    o.max_time_s = 15.0;
    o.start = Eigen::Vector3d(0.0, 0.0, 0.0);
    const FlightResult r = batdeck::sim::fly(s, o);
    EXPECT_TRUE(r.crashed);
    EXPECT_EQ(r.cause, "glass door");
    EXPECT_EQ(r.category, "glass");
    // the ultrasound drone does not
    o.sensor = SensorKind::ultrasound;
    const FlightResult us = batdeck::sim::fly(s, o);
    EXPECT_FALSE(us.crashed) << us.cause;
}

}  // namespace
