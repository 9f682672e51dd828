// SPDX-License-Identifier: Apache-2.0
#pragma once
/// \file
/// Host only: the simulated world. A floor plan of obstacles, each with a height range (a
/// drone at 0.70 m flies under a desk top at 0.715 m only if it clears it), a material with
/// its acoustic and optical behaviour, the floor, and the air.
///
/// Coordinates: x east, y north, z up, metres; yaw counter-clockwise from +x (the Crazyflie's
/// convention: positive yaw rate turns left).
///
/// Shapes (all that an office needs, and cheap to intersect):
///   box       an upright box: footprint rectangle (centre, size, yaw) x [z0, z1]
///   cylinder  an upright cylinder (table leg, coat-rack pole, chair column) x [z0, z1]
///   tube      a cylinder between two 3D points (bicycle frame, handlebar)
///
/// Materials. Acoustic: the pressure reflection coefficient at ~50 kHz, normal incidence.
/// Every hard surface reflects almost all of it (the impedance of concrete, glass, metal or
/// wood is 10^4 times that of air: R > 0.99; the paper: "the US sensor performs similarly on
/// glass as on concrete"); porous soft furnishing absorbs most: a sound-absorption
/// coefficient of ~0.88 at 50 kHz for thick upholstery foam and fabric (armchairs, coats)
/// gives |R| = sqrt(1 - a) ~ 0.35 (-9 dB). A task chair's thin padding on its hard shell
/// absorbs less: a ~ 0.75, |R| = 0.5 (-6 dB). That value is calibrated to the paper's
/// comparison flight (`batdeck-sim compare`, its row's chair back 1.3 m ahead): "the ICU-30201
/// successfully detects the soft chair" with "a much weaker reflection than from solid
/// obstacles", and the VL53L1 "fails to see ... the first part of the chair". With 0.35 and a
/// black 5 % fabric the model's ultrasound hardly ever saw that chair back; with 0.5 and a dark
/// grey 12 % fabric it sees it in most measurements in front of it, with peaks just above the
/// threshold where the cupboard beside it saturates the receive chain, and the ToF in fewer
/// (tests/sim/comparison_test.cpp pins both).
/// Optical (940 nm, the VL53L1's VCSEL): diffuse reflectance (white paint ~0.8, the
/// datasheet's white target 0.88, grey 0.17, dark grey fabric ~0.12, black rubber ~0.04) and
/// transmission (float glass passes ~90 % of the near infrared: the ToF ranges through it,
/// "blind to glass").

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace batdeck::sim {

/// How a surface returns ultrasound and 940 nm light (the echo and the ToF models read it).
struct Material {
    /// The name scene files use ("concrete", "glass", ...).
    std::string name;
    double acoustic_reflection = 0.98;  ///< |pressure reflection coefficient| at ~50 kHz
    double optical_reflectance = 0.5;   ///< diffuse reflectance at 940 nm
    double optical_transmission = 0.0;  ///< fraction of 940 nm light passing through
    bool soft = false;                  ///< soft furnishing (for the crash statistics)
};

/// The built-in materials (a scene file may add its own or override these by name).
[[nodiscard]] inline std::vector<Material> builtin_materials() {
    return {
        // name, acoustic R, optical reflectance, optical transmission, soft
        {"concrete", 0.98, 0.75, 0.0, false},    // painted plaster/concrete: white-ish wall paint
        {"glass", 0.99, 0.0, 0.90, false},       // float glass: hard acoustically, clear at 940 nm
        {"soft fabric", 0.35, 0.30, 0.0, true},  // thick upholstery, coats: a ~ 0.88 at 50 kHz
        {"dark fabric", 0.50, 0.12, 0.0, true},  // task chairs: thin padding, dark grey (see above)
        {"metal", 0.99, 0.35, 0.0, false},       // painted or brushed metal
        {"wood", 0.95, 0.50, 0.0, false},        // laminate, oak-look desk tops
        {"white laminate", 0.95, 0.80, 0.0, false},  // cupboard fronts
        {"plastic", 0.95, 0.10, 0.0, false},         // dark plastic (monitor backs, bins)
        {"rubber", 0.90, 0.04, 0.0, false},          // tyres
        // a spoked wheel seen as a disc: spokes cover ~10 % of it (sound and light mostly pass)
        {"spokes", 0.15, 0.30, 0.85, false},
        {"carpet", 0.60, 0.15, 0.0, false},  // office carpet tiles: a ~ 0.6 at 50 kHz
        {"tiles", 0.95, 0.40, 0.0, false},
    };
}

/// The shape of an obstacle: an upright box, an upright cylinder, or a tube between two points
/// (bicycle frames, chair legs).
enum class Shape : unsigned char { box, cylinder, tube };

/// `names[e]`: the spelling of an enum whose values count from 0; `fallback` for a value
/// outside the table (an integer cast to the enum).
template <class Enum, std::size_t N>
[[nodiscard]] constexpr const char* enum_name(Enum e, const std::array<const char*, N>& names,
                                              const char* fallback) noexcept {
    const auto i = static_cast<std::size_t>(e);
    return i < N ? names[i] : fallback;
}

/// The scene-file spelling: "box", "cylinder", "tube".
[[nodiscard]] constexpr const char* to_string(Shape s) noexcept {
    return enum_name(s, std::array{"box", "cylinder", "tube"}, "box");
}

/// One obstacle of a scene: its shape, place, height range and material.
struct Obstacle {
    std::string name;  ///< what a crash report names ("glass door", "soft chair", ...)
    /// Which of the fields below describe it.
    Shape shape = Shape::box;
    std::size_t material = 0;  ///< index into Scene::materials
    // box and cylinder
    /// Box and cylinder: centre of the footprint, metres.
    Eigen::Vector2d center{0.0, 0.0};
    Eigen::Vector2d half{0.5, 0.5};  ///< box: half the size along its own x and y
    double yaw = 0.0;                ///< box: rotation of its own x axis from east, radians
    double radius = 0.05;            ///< cylinder and tube
    /// Box and cylinder: bottom height, metres.
    double z0 = 0.0;
    /// Box and cylinder: top height, metres.
    double z1 = 1.0;
    // tube
    /// Tube: one end of its axis, metres.
    Eigen::Vector3d p0{0.0, 0.0, 0.0};
    /// Tube: the other end.
    Eigen::Vector3d p1{0.0, 0.0, 1.0};
    /// Box: the vertical faces are convex with this horizontal radius of curvature (0: flat),
    /// e.g. an upholstered backrest.
    double curvature_m = 0.0;
    /// Box: its edges are rounded with this radius (upholstery, cushions): a rounded edge
    /// returns an echo like a tube of that radius from every direction between its two faces.
    double edge_radius_m = 0.0;

    // Derived (call Scene::finalize after editing): box axes, bounding circle.
    /// Derived: the box's own x axis (unit vector).
    Eigen::Vector2d ax{1.0, 0.0};
    /// Derived: the box's own y axis.
    Eigen::Vector2d ay{0.0, 1.0};
    /// Derived: centre of a circle around the footprint (quick rejection in ray tests).
    Eigen::Vector2d bound_center{0.0, 0.0};
    /// Derived: its radius, metres.
    double bound_radius = 0.0;

    /// Computes the derived fields after the shape fields changed.
    void finalize() {
        ax = Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
        ay = Eigen::Vector2d(-ax.y(), ax.x());
        switch (shape) {
            case Shape::box:
                bound_center = center;
                bound_radius = half.norm();
                break;
            case Shape::cylinder:
                bound_center = center;
                bound_radius = radius;
                break;
            case Shape::tube:
                bound_center = 0.5 * (p0.head<2>() + p1.head<2>());
                bound_radius = 0.5 * (p1.head<2>() - p0.head<2>()).norm() + radius;
                z0 = std::min(p0.z(), p1.z()) - radius;
                z1 = std::max(p0.z(), p1.z()) + radius;
                break;
        }
    }

    /// Point in the box's own frame (x along ax, y along ay).
    [[nodiscard]] Eigen::Vector2d to_local(const Eigen::Vector2d& p) const {
        const Eigen::Vector2d d = p - center;
        return {d.dot(ax), d.dot(ay)};
    }

    /// Horizontal distance from a point to the footprint (0 inside), for box and cylinder.
    [[nodiscard]] double footprint_distance(const Eigen::Vector2d& p) const {
        if (shape == Shape::cylinder) { return std::max(0.0, (p - center).norm() - radius); }
        const Eigen::Vector2d l = to_local(p);
        const double dx = std::max(0.0, std::abs(l.x()) - half.x());
        const double dy = std::max(0.0, std::abs(l.y()) - half.y());
        return std::hypot(dx, dy);
    }
};

/// Air at the flight: speed of sound and absorption depend on it.
struct Air {
    /// Air temperature, degrees Celsius.
    double temperature_c = 22.0;
    double relative_humidity = 0.45;  ///< 0..1
    /// Air pressure, kPa.
    double pressure_kpa = 101.325;

    /// Speed of sound in air: 331.3 m/s * sqrt(1 + T / 273.15 K) (dry air; humidity adds
    /// < 0.3 % at room temperature).
    [[nodiscard]] double speed_of_sound_mps() const {
        return 331.3 * std::sqrt(1.0 + temperature_c / 273.15);
    }
};

/// A concave vertical corner where two upright faces meet at a right angle (a room corner, a
/// cupboard against a wall, an armchair's back and arm): a dihedral retro-reflector. Found by
/// Scene::finalize().
struct Corner {
    Eigen::Vector2d at{0.0, 0.0};  ///< the vertical edge
    Eigen::Vector2d n1{1.0, 0.0};  ///< outward normals of the two faces
    /// Outward normal of the second face.
    Eigen::Vector2d n2{0.0, 1.0};
    Eigen::Vector2d s1{0.0, 1.0};  ///< directions along the faces, away from the edge
    /// Direction along the second face, away from the edge.
    Eigen::Vector2d s2{1.0, 0.0};
    double l1 = 0.0;  ///< lengths of the faces from the edge
    /// Length of the second face from the edge, metres.
    double l2 = 0.0;
    double z0 = 0.0;  ///< height range both faces cover
    /// Top of the height range, metres.
    double z1 = 0.0;
    std::size_t a = 0;  ///< the two obstacles
    /// The second obstacle.
    std::size_t b = 0;
};

/// One hit of a ray with the scene.
struct RayHit {
    double t = std::numeric_limits<double>::infinity();  ///< distance along the ray
    std::size_t obstacle = 0;  ///< index, or Scene::floor_index for the floor
    /// Cosine of the angle between the ray and the surface normal.
    double cos_incidence = 1.0;
};

/// How a ground truth names what returned an echo: the obstacle and its material.
struct ReflectorNames {
    std::string obstacle;  ///< empty: none
    std::string material;  ///< empty: none
};

/// A room: materials, obstacles, the floor, the air and where flights may start. Load one from JSON
/// with scene_json.hpp, or build one with add_box() and friends, then finalize().
struct Scene {
    /// Its name, for reports.
    std::string name = "scene";
    /// The materials obstacles refer to by index (the built-in ones, plus a scene file's).
    std::vector<Material> materials = builtin_materials();
    /// The obstacles.
    std::vector<Obstacle> obstacles;
    std::vector<Corner> corners;      ///< derived by finalize()
    std::size_t floor_material = 10;  ///< carpet
    /// Where a flight may start (the room's interior), min and max corners.
    Eigen::Vector2d area_min{0.0, 0.0};
    /// The max corner of that area.
    Eigen::Vector2d area_max{10.0, 10.0};
    double flight_height_m = 0.70;  ///< the paper's flights and characterisation: 0.7 m
    /// The air at the flight (speed of sound, absorption).
    Air air{};

    /// The obstacle index that stands for the floor in RayHit, Collision and the sensor readings.
    static constexpr std::size_t floor_index = static_cast<std::size_t>(-1);

    /// Index of the material named `n`, or empty.
    [[nodiscard]] std::optional<std::size_t> find_material(std::string_view n) const {
        for (std::size_t i = 0; i < materials.size(); ++i) {
            if (materials[i].name == n) { return i; }
        }
        return std::nullopt;
    }
    /// The material of an obstacle (or of the floor, for floor_index).
    [[nodiscard]] const Material& material_of(std::size_t obstacle) const {
        return obstacle == floor_index ? materials[floor_material]
                                       : materials[obstacles[obstacle].material];
    }
    /// The floor's material.
    [[nodiscard]] const Material& floor() const { return materials[floor_material]; }
    /// The names of obstacle `obstacle` ("floor" for floor_index; empty for no obstacle), as
    /// recordings write them into their ground truth.
    [[nodiscard]] ReflectorNames names_of(std::size_t obstacle) const {
        if (obstacle == floor_index) { return {"floor", floor().name}; }
        if (obstacle < obstacles.size()) {
            return {obstacles[obstacle].name, material_of(obstacle).name};
        }
        return {};
    }

    /// Computes every obstacle's derived fields and the corners; call after editing.
    void finalize() {
        for (auto& o : obstacles) { o.finalize(); }
        find_corners();
    }

    /// Adds an obstacle by material name (the material must exist); returns its index.
    std::size_t add(Obstacle o, std::string_view material) {
        const auto m = find_material(material);
        o.material = m ? *m : 0;
        o.finalize();
        obstacles.push_back(std::move(o));
        return obstacles.size() - 1;
    }
    /// Adds an upright box (footprint `size` centred at `center`, from z0 to z1, rotated by
    /// `yaw_rad`); returns its index.
    std::size_t add_box(std::string obstacle_name, std::string_view material,
                        Eigen::Vector2d center, Eigen::Vector2d size, double z0, double z1,
                        double yaw_rad = 0.0, double curvature_m = 0.0,
                        double edge_radius_m = 0.0) {
        return add(Obstacle{.name = std::move(obstacle_name),
                            .shape = Shape::box,
                            .center = center,
                            .half = 0.5 * size,
                            .yaw = yaw_rad,
                            .z0 = z0,
                            .z1 = z1,
                            .curvature_m = curvature_m,
                            .edge_radius_m = edge_radius_m},
                   material);
    }
    /// Adds an upright cylinder; returns its index.
    std::size_t add_cylinder(std::string obstacle_name, std::string_view material,
                             Eigen::Vector2d center, double radius, double z0, double z1) {
        return add(Obstacle{.name = std::move(obstacle_name),
                            .shape = Shape::cylinder,
                            .center = center,
                            .radius = radius,
                            .z0 = z0,
                            .z1 = z1},
                   material);
    }
    /// Adds a tube of radius `radius` from p0 to p1; returns its index.
    std::size_t add_tube(std::string obstacle_name, std::string_view material, Eigen::Vector3d p0,
                         Eigen::Vector3d p1, double radius) {
        return add(Obstacle{.name = std::move(obstacle_name),
                            .shape = Shape::tube,
                            .radius = radius,
                            .p0 = p0,
                            .p1 = p1},
                   material);
    }

    /// Nearest hit along a ray (origin p, unit direction d) beyond `t_min`, including the
    /// floor; obstacles listed in `skip` up to `t_min` are not re-hit (see ToF model).
    [[nodiscard]] RayHit ray_cast(const Eigen::Vector3d& p, const Eigen::Vector3d& d, double t_min,
                                  double t_max) const {
        RayHit best;
        best.t = t_max;
        bool found = false;
        for (std::size_t i = 0; i < obstacles.size(); ++i) {
            double t = 0.0;
            double c = 1.0;
            if (intersect(obstacles[i], p, d, t_min, best.t, t, c)) {
                best.t = t;
                best.obstacle = i;
                best.cos_incidence = c;
                found = true;
            }
        }
        if (d.z() < -1e-9) {
            const double t = -p.z() / d.z();
            if (t > t_min && t < best.t) {
                best.t = t;
                best.obstacle = floor_index;
                best.cos_incidence = -d.z();
                found = true;
            }
        }
        if (!found) { best.t = std::numeric_limits<double>::infinity(); }
        return best;
    }

    /// Ray against one obstacle: entry distance in (t_min, t_max) and |cos| of the incidence.
    [[nodiscard]] static bool intersect(const Obstacle& o, const Eigen::Vector3d& p,
                                        const Eigen::Vector3d& d, double t_min, double t_max,
                                        double& t_hit, double& cos_inc) {
        // quick reject by the bounding circle
        {
            const Eigen::Vector2d q = p.head<2>() - o.bound_center;
            const Eigen::Vector2d dh = d.head<2>();
            const double a = dh.squaredNorm();
            const double r2 = o.bound_radius * o.bound_radius;
            if (a > 1e-12) {
                const double tc = std::clamp(-q.dot(dh) / a, t_min, t_max);
                if ((q + tc * dh).squaredNorm() > r2 + 1e-9) {
                    // the closest approach within [t_min, t_max] is outside the circle
                    return false;
                }
            } else if (q.squaredNorm() > r2) {
                return false;
            }
        }
        switch (o.shape) {
            case Shape::box: return intersect_box(o, p, d, t_min, t_max, t_hit, cos_inc);
            case Shape::cylinder: return intersect_cylinder(o, p, d, t_min, t_max, t_hit, cos_inc);
            case Shape::tube: return intersect_tube(o, p, d, t_min, t_max, t_hit, cos_inc);
        }
        return false;
    }

private:
    struct Face {
        Eigen::Vector2d c;  // centre of the face's footprint segment
        Eigen::Vector2d t;  // along the face
        Eigen::Vector2d n;  // outward normal
        double half = 0.0;
    };

    static void box_faces(const Obstacle& o, Face (&f)[4]) {
        f[0] = {o.center + o.half.x() * o.ax, o.ay, o.ax, o.half.y()};
        f[1] = {o.center - o.half.x() * o.ax, o.ay, -o.ax, o.half.y()};
        f[2] = {o.center + o.half.y() * o.ay, o.ax, o.ay, o.half.x()};
        f[3] = {o.center - o.half.y() * o.ay, o.ax, -o.ay, o.half.x()};
    }

    // Concave right-angle corners between upright faces of boxes that meet (within 3 cm).
    void find_corners() {
        corners.clear();
        const double tol = 0.03;
        for (std::size_t i = 0; i < obstacles.size(); ++i) {
            const Obstacle& a = obstacles[i];
            if (a.shape != Shape::box) { continue; }
            for (std::size_t j = i + 1; j < obstacles.size(); ++j) {
                const Obstacle& b = obstacles[j];
                if (b.shape != Shape::box) { continue; }
                const double z0 = std::max(a.z0, b.z0);
                const double z1 = std::min(a.z1, b.z1);
                if (z1 - z0 < 0.05) { continue; }
                if ((a.bound_center - b.bound_center).norm() >
                    a.bound_radius + b.bound_radius + tol) {
                    continue;
                }
                Face fa[4];
                Face fb[4];
                box_faces(a, fa);
                box_faces(b, fb);
                for (const Face& p : fa) {
                    for (const Face& q : fb) {
                        if (std::abs(p.n.dot(q.n)) > 0.05) { continue; }
                        // the edge: the point of p's line on q's plane
                        const double denom = p.t.dot(q.n);
                        if (std::abs(denom) < 1e-9) { continue; }
                        const double u = (q.c - p.c).dot(q.n) / denom;
                        const Eigen::Vector2d c = p.c + u * p.t;
                        const double uq = (c - q.c).dot(q.t);
                        if (std::abs(u) > p.half + tol || std::abs(uq) > q.half + tol) { continue; }
                        // each face's part in front of the other face
                        const Eigen::Vector2d sp = p.t.dot(q.n) > 0.0 ? p.t : Eigen::Vector2d(-p.t);
                        const Eigen::Vector2d sq = q.t.dot(p.n) > 0.0 ? q.t : Eigen::Vector2d(-q.t);
                        const double lp = p.half - (sp.dot(p.t) > 0.0 ? u : -u);
                        const double lq = q.half - (sq.dot(q.t) > 0.0 ? uq : -uq);
                        if (lp < 0.05 || lq < 0.05) { continue; }
                        Corner k;
                        k.at = c;
                        k.n1 = p.n;
                        k.n2 = q.n;
                        k.s1 = sp;
                        k.s2 = sq;
                        k.l1 = lp;
                        k.l2 = lq;
                        k.z0 = z0;
                        k.z1 = z1;
                        k.a = i;
                        k.b = j;
                        corners.push_back(k);
                    }
                }
            }
        }
    }

    static bool intersect_box(const Obstacle& o, const Eigen::Vector3d& p, const Eigen::Vector3d& d,
                              double t_min, double t_max, double& t_hit, double& cos_inc) {
        const Eigen::Vector2d lp = o.to_local(p.head<2>());
        const Eigen::Vector3d lo(lp.x(), lp.y(), p.z());
        const Eigen::Vector3d ld(d.head<2>().dot(o.ax), d.head<2>().dot(o.ay), d.z());
        const Eigen::Vector3d lo_b(-o.half.x(), -o.half.y(), o.z0);
        const Eigen::Vector3d hi_b(o.half.x(), o.half.y(), o.z1);
        double t0 = t_min;
        double t1 = t_max;
        int axis = -1;
        for (int k = 0; k < 3; ++k) {
            if (std::abs(ld[k]) < 1e-12) {
                if (lo[k] < lo_b[k] || lo[k] > hi_b[k]) { return false; }
                continue;
            }
            double ta = (lo_b[k] - lo[k]) / ld[k];
            double tb = (hi_b[k] - lo[k]) / ld[k];
            if (ta > tb) { std::swap(ta, tb); }
            if (ta > t0) {
                t0 = ta;
                axis = k;
            }
            t1 = std::min(t1, tb);
            if (t0 > t1) { return false; }
        }
        if (axis < 0) { return false; }  // origin inside the box (or entry before t_min)
        t_hit = t0;
        cos_inc = std::abs(ld[axis]);
        return true;
    }

    static bool intersect_cylinder(const Obstacle& o, const Eigen::Vector3d& p,
                                   const Eigen::Vector3d& d, double t_min, double t_max,
                                   double& t_hit, double& cos_inc) {
        const Eigen::Vector2d q = p.head<2>() - o.center;
        const Eigen::Vector2d dh = d.head<2>();
        const double a = dh.squaredNorm();
        // vertical slab
        double tz0 = t_min;
        double tz1 = t_max;
        if (std::abs(d.z()) > 1e-12) {
            double ta = (o.z0 - p.z()) / d.z();
            double tb = (o.z1 - p.z()) / d.z();
            if (ta > tb) { std::swap(ta, tb); }
            tz0 = std::max(tz0, ta);
            tz1 = std::min(tz1, tb);
        } else if (p.z() < o.z0 || p.z() > o.z1) {
            return false;
        }
        if (tz0 > tz1) { return false; }
        const double c = q.squaredNorm() - o.radius * o.radius;
        if (a < 1e-12) { return false; }  // vertical ray: ignore caps
        const double b = q.dot(dh);
        const double disc = b * b - a * c;
        if (disc < 0.0) { return false; }
        const double s = std::sqrt(disc);
        const double ta = (-b - s) / a;
        const double tb = (-b + s) / a;
        const double t0 = std::max(ta, tz0);
        const double t1 = std::min(tb, tz1);
        if (t0 > t1 || t0 <= t_min || c < 0.0) { return false; }
        t_hit = t0;
        if (ta >= tz0) {  // through the mantle
            const Eigen::Vector2d n = (q + ta * dh) / o.radius;
            cos_inc = std::abs(n.dot(dh));
        } else {  // through a cap
            cos_inc = std::abs(d.z());
        }
        return true;
    }

    static bool intersect_tube(const Obstacle& o, const Eigen::Vector3d& p,
                               const Eigen::Vector3d& d, double t_min, double t_max, double& t_hit,
                               double& cos_inc) {
        const Eigen::Vector3d axis = o.p1 - o.p0;
        const double len = axis.norm();
        if (len < 1e-9) { return false; }
        const Eigen::Vector3d u = axis / len;
        const Eigen::Vector3d w = p - o.p0;
        const Eigen::Vector3d dp = d - d.dot(u) * u;
        const Eigen::Vector3d wp = w - w.dot(u) * u;
        const double a = dp.squaredNorm();
        if (a < 1e-12) { return false; }
        const double b = wp.dot(dp);
        const double c = wp.squaredNorm() - o.radius * o.radius;
        const double disc = b * b - a * c;
        if (disc < 0.0 || c < 0.0) { return false; }
        const double t = (-b - std::sqrt(disc)) / a;
        if (t <= t_min || t >= t_max) { return false; }
        const double s = (w + t * d).dot(u);
        if (s < 0.0 || s > len) { return false; }
        const Eigen::Vector3d n = (wp + t * dp) / o.radius;
        t_hit = t;
        cos_inc = std::abs(n.dot(d));
        return true;
    }
};

}  // namespace batdeck::sim
