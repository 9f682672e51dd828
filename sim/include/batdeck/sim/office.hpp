// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the built-in office, like the one of the paper's flights ("several desks,
/// chairs, cupboards, glass doors, and other obstacles (a cloth rack, a bicycle)").
///
/// A 10 m x 7 m room (x east, y north). Plastered concrete walls; to the south a window band
/// above a 0.9 m parapet; to the north a glazed front with two glass doors onto the corridor
/// (whose far wall is 2 m beyond); in the north-east corner a glass-walled meeting room with
/// a glass door, a meeting table and four chairs. In the open office: two islands of two desks
/// (standard 0.74 m desks: 25 mm tops, underside at 0.715 m, round 60 mm legs), a monitor on
/// every desk, drawer pedestals under two desks, five armless task chairs (dark fabric; a seat
/// at 0.44..0.52 m and a curved backrest up to 1.02 m, rounded edges), two upholstered
/// armchairs with a coffee table, three tall cupboards and a sideboard, a garment rack hung
/// with coats, and a bicycle (tubes, spoked wheels, tyres). Standard furniture sizes; the
/// inventory follows the paper's list.

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <string>

#include "batdeck/sim/scene.hpp"

namespace batdeck::sim {

namespace detail {

inline Eigen::Vector2d dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

/// An armless task chair whose sitter faces `facing` (radians).
inline void add_task_chair(Scene& s, Eigen::Vector2d c, double facing) {
    const std::string n = "soft chair";
    s.add_box(n, "dark fabric", c, {0.48, 0.48}, 0.44, 0.52, facing, 0.0, 0.03);
    const Eigen::Vector2d back = c - 0.25 * dir(facing);
    s.add_box(n, "dark fabric", back, {0.08, 0.46}, 0.56, 1.02, facing, 0.40, 0.03);
    s.add_cylinder(n, "metal", c, 0.03, 0.08, 0.44);
    s.add_cylinder(n, "plastic", c, 0.33, 0.0, 0.08);  // five-star base
}

/// A desk (top at 0.715..0.74 m, four round steel legs of 60 mm) with a monitor at its back
/// edge; `facing`
/// is the direction its user looks.
inline void add_desk(Scene& s, std::string name, Eigen::Vector2d c, Eigen::Vector2d size,
                     double facing, bool pedestal, bool monitor) {
    const double yaw = facing - 0.5 * std::numbers::pi;  // the desk's x along its width
    s.add_box(name, "wood", c, size, 0.715, 0.74, yaw);
    const Eigen::Vector2d ax = dir(yaw);
    const Eigen::Vector2d ay = dir(yaw + 0.5 * std::numbers::pi);
    const double lx = 0.5 * size.x() - 0.05;
    const double ly = 0.5 * size.y() - 0.05;
    for (const double sx : {-1.0, 1.0}) {
        for (const double sy : {-1.0, 1.0}) {
            s.add_cylinder(name + " leg", "metal", c + sx * lx * ax + sy * ly * ay, 0.03, 0.0,
                           0.715);
        }
    }
    if (pedestal) {
        s.add_box("drawer pedestal", "white laminate", c + (0.5 * size.x() - 0.28) * ax - 0.02 * ay,
                  {0.42, 0.56}, 0.0, 0.60, yaw);
    }
    if (monitor) {
        const Eigen::Vector2d m = c + (0.5 * size.y() - 0.12) * dir(facing);
        s.add_box("monitor", "plastic", m, {0.55, 0.05}, 0.86, 1.20, yaw);
        s.add_cylinder("monitor", "plastic", m - 0.05 * dir(facing), 0.03, 0.74, 0.86);
    }
}

inline void add_bicycle(Scene& s, Eigen::Vector2d at, double yaw) {
    const std::string n = "bicycle";
    const Eigen::Vector2d f = dir(yaw);
    const auto p = [&](double along, double z) {
        const Eigen::Vector2d q = at + along * f;
        return Eigen::Vector3d(q.x(), q.y(), z);
    };
    const Eigen::Vector2d side = dir(yaw + 0.5 * std::numbers::pi);
    // wheels: 28" (0.68 m) discs of spokes, each with its tyre (a rubber ring of 36 mm)
    for (const double a : {-0.42, 0.62}) {
        s.add_box(n, "spokes", at + a * f, {0.64, 0.03}, 0.02, 0.66, yaw);
        const int segments = 12;
        for (int k = 0; k < segments; ++k) {
            const auto ring = [&](int j) {
                const double t = 2.0 * std::numbers::pi * j / segments;
                return p(a + 0.32 * std::cos(t), 0.34 + 0.32 * std::sin(t));
            };
            s.add_tube(n, "rubber", ring(k), ring(k + 1), 0.018);
        }
    }
    const double r = 0.017;
    const Eigen::Vector3d bb = p(0.0, 0.28);
    const Eigen::Vector3d rear = p(-0.42, 0.34);
    const Eigen::Vector3d front = p(0.62, 0.34);
    const Eigen::Vector3d seat_top = p(-0.12, 0.80);
    const Eigen::Vector3d head_top = p(0.50, 0.82);
    const Eigen::Vector3d head_bottom = p(0.53, 0.66);
    s.add_tube(n, "metal", seat_top, head_top, r);            // top tube
    s.add_tube(n, "metal", bb, head_bottom, r);               // down tube
    s.add_tube(n, "metal", bb, seat_top, r);                  // seat tube
    s.add_tube(n, "metal", bb, rear, 0.012);                  // chain stay
    s.add_tube(n, "metal", seat_top, rear, 0.010);            // seat stay
    s.add_tube(n, "metal", head_bottom, head_top, r);         // head tube
    s.add_tube(n, "metal", head_bottom, front, 0.014);        // fork
    s.add_tube(n, "metal", seat_top, p(-0.16, 0.88), 0.014);  // seat post
    s.add_tube(n, "metal", head_top, p(0.45, 1.0), 0.014);    // stem
    const Eigen::Vector2d hb = at + 0.45 * f;
    s.add_tube(n, "metal", Eigen::Vector3d(hb.x() - 0.3 * side.x(), hb.y() - 0.3 * side.y(), 1.0),
               Eigen::Vector3d(hb.x() + 0.3 * side.x(), hb.y() + 0.3 * side.y(), 1.0), 0.012);
    s.add_box(n, "plastic", at - 0.18 * f, {0.26, 0.14}, 0.88, 0.94, yaw);  // saddle
}

}  // namespace detail

/// The paper-like office (see the file comment).
[[nodiscard]] inline Scene office_scene() {
    using detail::add_desk;
    using detail::add_task_chair;
    const double pi = std::numbers::pi;
    Scene s;
    s.name = "office";
    s.area_min = {0.1, 0.1};
    s.area_max = {9.9, 6.9};
    s.flight_height_m = 0.70;
    s.floor_material = *s.find_material("carpet");

    // walls: 0.15 m, ceiling height 2.8 m
    const double h = 2.8;
    s.add_box("wall", "concrete", {-0.075, 3.5}, {0.15, 7.3}, 0.0, h);     // west
    s.add_box("wall", "concrete", {10.075, 3.5}, {0.15, 7.3}, 0.0, h);     // east
    s.add_box("wall", "concrete", {5.0, -0.075}, {10.0, 0.15}, 0.0, 0.9);  // south parapet
    s.add_box("window", "glass", {5.0, -0.03}, {10.0, 0.01}, 0.9, 2.6);
    s.add_box("wall", "concrete", {5.0, -0.075}, {10.0, 0.15}, 2.6, h);
    // north: concrete ends, a glazed front with two glass doors, the corridor beyond
    s.add_box("wall", "concrete", {0.75, 7.075}, {1.5, 0.15}, 0.0, h);
    s.add_box("wall", "concrete", {9.25, 7.075}, {1.5, 0.15}, 0.0, h);
    s.add_box("glass front", "glass", {2.25, 7.006}, {1.5, 0.012}, 0.0, h);
    s.add_box("glass door", "glass", {3.5, 7.006}, {1.0, 0.012}, 0.0, h);
    s.add_box("glass front", "glass", {5.0, 7.006}, {2.0, 0.012}, 0.0, h);
    s.add_box("glass door", "glass", {6.5, 7.006}, {1.0, 0.012}, 0.0, h);
    s.add_box("glass front", "glass", {7.75, 7.006}, {1.5, 0.012}, 0.0, h);
    s.add_box("corridor wall", "concrete", {5.0, 9.075}, {14.0, 0.15}, 0.0, h);

    // desk islands (two desks facing each other), chairs on the outer sides
    for (const double cx : {3.2, 6.8}) {
        add_desk(s, "desk", {cx, 3.1}, {1.6, 0.8}, pi / 2.0, cx < 5.0, true);
        add_desk(s, "desk", {cx, 3.9}, {1.6, 0.8}, -pi / 2.0, cx > 5.0, true);
        add_task_chair(s, {cx - 0.25, 2.35}, pi / 2.0 + 0.3);
        add_task_chair(s, {cx + 0.3, 4.68}, -pi / 2.0 - 0.2);
    }
    // a spare chair
    add_task_chair(s, {4.6, 5.9}, -pi / 2.0 + 0.4);

    // glass-walled meeting room in the north-east corner (x 7.0..10, y 4.3..7)
    s.add_box("glass wall", "glass", {7.006, 4.85}, {0.012, 1.1}, 0.0, h);  // 4.3 .. 5.4
    s.add_box("glass door", "glass", {7.006, 5.85}, {0.012, 0.9}, 0.0, h);  // 5.4 .. 6.3
    s.add_box("glass wall", "glass", {7.006, 6.65}, {0.012, 0.7}, 0.0, h);  // 6.3 .. 7.0
    s.add_box("glass wall", "glass", {8.5, 4.294}, {3.0, 0.012}, 0.0, h);
    add_desk(s, "meeting table", {8.6, 5.65}, {1.6, 0.9}, pi / 2.0, false, false);
    add_task_chair(s, {8.2, 4.9}, pi / 2.0 + 0.1);
    add_task_chair(s, {9.05, 4.95}, pi / 2.0);
    add_task_chair(s, {8.15, 6.45}, -pi / 2.0);
    add_task_chair(s, {9.1, 6.4}, -pi / 2.0 - 0.2);

    // lounge corner: two upholstered armchairs and a coffee table
    for (const double cy : {1.1, 2.5}) {
        const std::string n = "soft chair";
        s.add_box(n, "soft fabric", {8.75, cy}, {0.80, 0.80}, 0.0, 0.45, 0.0, 0.0, 0.06);
        s.add_box(n, "soft fabric", {9.05, cy}, {0.20, 0.80}, 0.45, 0.80, 0.0, 0.0, 0.06);
        s.add_box(n, "soft fabric", {8.70, cy - 0.33}, {0.70, 0.14}, 0.45, 0.62, 0.0, 0.0, 0.06);
        s.add_box(n, "soft fabric", {8.70, cy + 0.33}, {0.70, 0.14}, 0.45, 0.62, 0.0, 0.0, 0.06);
    }
    s.add_cylinder("coffee table", "wood", {7.9, 1.8}, 0.30, 0.40, 0.44);
    s.add_cylinder("coffee table", "metal", {7.9, 1.8}, 0.03, 0.0, 0.40);

    // storage: three tall cupboards on the west wall, a sideboard under the windows
    for (const double cy : {1.2, 2.0, 2.8}) {
        s.add_box("cupboard", "white laminate", {0.225, cy}, {0.45, 0.80}, 0.0, 2.0);
    }
    s.add_box("sideboard", "white laminate", {6.6, 0.225}, {1.6, 0.45}, 0.0, 0.75);

    // garment rack with coats, by the west wall
    {
        const std::string n = "cloth rack";
        const Eigen::Vector2d c{0.35, 4.6};
        s.add_box(n, "soft fabric", c, {0.50, 1.0}, 0.55, 1.55);
        for (const double dy : {-0.52, 0.52}) {
            s.add_cylinder(n, "metal", c + Eigen::Vector2d(0.0, dy), 0.015, 0.0, 1.65);
        }
        s.add_tube(n, "metal", {c.x(), c.y() - 0.52, 1.62}, {c.x(), c.y() + 0.52, 1.62}, 0.012);
        for (const double dy : {-0.52, 0.52}) {
            s.add_tube(n, "metal", {c.x() - 0.25, c.y() + dy, 0.03},
                       {c.x() + 0.25, c.y() + dy, 0.03}, 0.015);
        }
    }

    // a bicycle parked by the north-west wall
    detail::add_bicycle(s, {1.2, 6.45}, 0.05);

    s.finalize();
    return s;
}

}  // namespace batdeck::sim
