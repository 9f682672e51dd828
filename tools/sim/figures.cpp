// SPDX-License-Identifier: Apache-2.0
// batdeck-sim: the pictures, drawn with cairo.

#include "figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "common/plot.hpp"

namespace batdeck_sim {

namespace {

using batdeck::sim::Obstacle;
using batdeck::sim::Scene;
using batdeck::sim::Shape;

plot::Color material_color(const batdeck::sim::Material& m) {
    if (m.name == "glass") { return plot::rgb(0x6baed6); }
    if (m.soft) { return plot::rgb(0xc51b7d); }
    if (m.name == "concrete") { return plot::rgb(0x8c8c8c); }
    if (m.name == "metal") { return plot::rgb(0x404040); }
    if (m.name == "wood") { return plot::rgb(0xb7895a); }
    if (m.name == "white laminate") { return plot::rgb(0xcfcfcf); }
    if (m.name == "plastic" || m.name == "rubber") { return plot::rgb(0x303030); }
    if (m.name == "spokes") { return plot::rgb(0x9a9a9a); }
    return plot::rgb(0xa0a0a0);
}

struct Plan {
    double xmin;
    double xmax;
    double ymin;
    double ymax;
    double scale;
    double ox;
    double oy;
    [[nodiscard]] double px(double x) const { return ox + (x - xmin) * scale; }
    [[nodiscard]] double py(double y) const { return oy + (ymax - y) * scale; }
};

void draw_scene(const plot::Canvas& c, const Scene& s, const Plan& p) {
    cairo_t* cr = c.cr();
    const double h = s.flight_height_m;
    // floor
    c.set({0.97, 0.96, 0.93, 1.0});
    cairo_rectangle(cr, p.px(s.area_min.x()), p.py(s.area_max.y()),
                    (s.area_max.x() - s.area_min.x()) * p.scale,
                    (s.area_max.y() - s.area_min.y()) * p.scale);
    cairo_fill(cr);
    // obstacles: the ones the drone can touch at flight height solid, the others faint
    for (int pass = 0; pass < 2; ++pass) {
        for (const Obstacle& o : s.obstacles) {
            const bool blocking = o.z0 < h + 0.02 && o.z1 > h - 0.02;
            if (blocking != (pass == 1)) { continue; }
            const plot::Color col =
                material_color(s.materials[o.material]).alpha(blocking ? 0.9 : 0.3);
            c.set(col);
            switch (o.shape) {
                case Shape::box: {
                    const Eigen::Vector2d hx = o.half.x() * o.ax;
                    const Eigen::Vector2d hy = o.half.y() * o.ay;
                    const Eigen::Vector2d q[4] = {o.center + hx + hy, o.center - hx + hy,
                                                  o.center - hx - hy, o.center + hx - hy};
                    cairo_move_to(cr, p.px(q[0].x()), p.py(q[0].y()));
                    for (int k = 1; k < 4; ++k) {
                        cairo_line_to(cr, p.px(q[k].x()), p.py(q[k].y()));
                    }
                    cairo_close_path(cr);
                    if (s.materials[o.material].name == "glass") {
                        cairo_set_line_width(cr, 3.0);
                        cairo_stroke_preserve(cr);
                    }
                    cairo_fill(cr);
                    break;
                }
                case Shape::cylinder:
                    cairo_arc(cr, p.px(o.center.x()), p.py(o.center.y()),
                              std::max(1.5, o.radius * p.scale), 0, 2 * M_PI);
                    cairo_fill(cr);
                    break;
                case Shape::tube:
                    cairo_set_line_width(cr, std::max(1.5, 2.0 * o.radius * p.scale));
                    cairo_move_to(cr, p.px(o.p0.x()), p.py(o.p0.y()));
                    cairo_line_to(cr, p.px(o.p1.x()), p.py(o.p1.y()));
                    cairo_stroke(cr);
                    break;
            }
        }
    }
}

// Metre ticks along the plan's bottom and left edges and a 1 m scale bar in its lower right
// corner, so distances can be read off the floor plan.
void draw_metre_axes(const plot::Canvas& c, const Plan& p) {
    cairo_t* cr = c.cr();
    const double left = p.px(p.xmin);
    const double right = p.px(p.xmax);
    const double top = p.py(p.ymax);
    const double bottom = p.py(p.ymin);
    const double span = std::max(p.xmax - p.xmin, p.ymax - p.ymin);
    const double step = span > 24.0 ? 5.0 : span > 12.0 ? 2.0 : 1.0;
    c.set({0.35, 0.35, 0.35, 1.0});
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, left, top, right - left, bottom - top);
    cairo_stroke(cr);
    for (double x = std::ceil(p.xmin / step) * step; x <= p.xmax + 1e-9; x += step) {
        cairo_move_to(cr, p.px(x), bottom);
        cairo_line_to(cr, p.px(x), bottom + 5);
        cairo_stroke(cr);
        c.text(p.px(x), bottom + 17, plot::fmt_tick(x == 0.0 ? 0.0 : x), 10, 0.5);  // no "-0"
    }
    for (double y = std::ceil(p.ymin / step) * step; y <= p.ymax + 1e-9; y += step) {
        cairo_move_to(cr, left - 5, p.py(y));
        cairo_line_to(cr, left, p.py(y));
        cairo_stroke(cr);
        c.text(left - 7, p.py(y) + 4, plot::fmt_tick(y == 0.0 ? 0.0 : y), 10, 1.0);
    }
    c.text(right, bottom + 31, "x [m]", 10, 1.0);
    c.text(left - 7, top - 6, "y [m]", 10, 1.0);
    // the scale bar: 1 m, black on a white box
    const double x1 = p.px(p.xmax) - 14;
    const double x0 = x1 - p.scale;
    const double y = p.py(p.ymin) - 16;
    c.set({1, 1, 1, 0.85});
    cairo_rectangle(cr, x0 - 6, y - 20, x1 - x0 + 12, 28);
    cairo_fill(cr);
    c.set({0.05, 0.05, 0.05, 1.0});
    cairo_rectangle(cr, x0, y - 3, x1 - x0, 5);
    cairo_fill(cr);
    c.text(0.5 * (x0 + x1), y - 7, "1 m", 10, 0.5, true);
}

Plan plan_for(const Scene& s, double width_px, double height_px, double margin) {
    Plan p{};
    p.xmin = s.area_min.x() - 0.4;
    p.xmax = s.area_max.x() + 0.4;
    p.ymin = s.area_min.y() - 0.4;
    p.ymax = s.area_max.y() + 0.4;
    p.scale = std::min((width_px - 2 * margin) / (p.xmax - p.xmin),
                       (height_px - 2 * margin) / (p.ymax - p.ymin));
    p.ox = margin;
    p.oy = margin;
    return p;
}

}  // namespace

bool draw_paths(const Scene& scene, const std::vector<const batdeck::sim::FlightResult*>& flights,
                const std::string& title, const std::string& png) {
    const double margin = 46.0;
    Plan p = plan_for(scene, 1100.0, 900.0, margin);
    const int w = static_cast<int>((p.xmax - p.xmin) * p.scale + 2 * margin);
    const int h = static_cast<int>((p.ymax - p.ymin) * p.scale + 2 * margin + 110);
    plot::Canvas c(w, h);
    p.oy = margin + 10;
    cairo_t* cr = c.cr();
    draw_scene(c, scene, p);
    draw_metre_axes(c, p);
    for (std::size_t i = 0; i < flights.size(); ++i) {
        const auto& f = *flights[i];
        const plot::Color col = plot::palette(i);
        c.set(col.alpha(0.85));
        cairo_set_line_width(cr, 1.4);
        for (std::size_t k = 0; k < f.path.size(); ++k) {
            const double x = p.px(f.path[k].x);
            const double y = p.py(f.path[k].y);
            if (k == 0) {
                cairo_move_to(cr, x, y);
            } else {
                cairo_line_to(cr, x, y);
            }
        }
        cairo_stroke(cr);
        if (!f.path.empty()) {
            c.set(col);
            cairo_arc(cr, p.px(f.path.front().x), p.py(f.path.front().y), 5, 0, 2 * M_PI);
            cairo_set_line_width(cr, 2.0);
            cairo_stroke(cr);
            const double ex = p.px(f.path.back().x);
            const double ey = p.py(f.path.back().y);
            if (f.crashed) {
                cairo_move_to(cr, ex - 6, ey - 6);
                cairo_line_to(cr, ex + 6, ey + 6);
                cairo_move_to(cr, ex - 6, ey + 6);
                cairo_line_to(cr, ex + 6, ey - 6);
                cairo_set_line_width(cr, 3.0);
                cairo_stroke(cr);
            } else if (f.cause == "battery") {
                cairo_rectangle(cr, ex - 5, ey - 5, 10, 10);
                cairo_fill(cr);
            } else {  // the time limit (or a flight that could not start): an open square
                cairo_rectangle(cr, ex - 5, ey - 5, 10, 10);
                cairo_set_line_width(cr, 2.0);
                cairo_stroke(cr);
            }
        }
    }
    c.text(margin, 28, title, 15, 0.0, true);
    // legend: materials and markers
    double lx = margin;
    const double ly = h - 80.0;
    std::set<std::string> seen;
    for (const Obstacle& o : scene.obstacles) {
        const auto& m = scene.materials[o.material];
        if (!seen.insert(m.name).second) { continue; }
        c.set(material_color(m).alpha(0.9));
        cairo_rectangle(cr, lx, ly - 10, 14, 12);
        cairo_fill(cr);
        c.text(lx + 18, ly, m.name, 11);
        lx += 30 + 7.0 * static_cast<double>(m.name.size());
        if (lx > w - 120) { break; }
    }
    c.text(margin, ly + 22,
           "o start   x crash   \u25A0 battery low   \u25A1 time limit   faint: not at flight "
           "height (the drone passes over or under)",
           11);
    if (!flights.empty()) {
        std::string line;
        for (std::size_t i = 0; i < flights.size() && i < 12; ++i) {
            const auto& f = *flights[i];
            line += fmt::format("{}{}: {}  ", i == 0 ? "" : "", i + 1, f.cause);
        }
        c.text(margin, ly + 42, line, 10);
    }
    return c.save(png);
}

bool draw_rti(const std::vector<batdeck::sim::SweepFrame>& frames, const Scene& scene,
              double max_range_m, double mps, double delay, const std::string& png) {
    if (frames.empty()) { return false; }
    const int w = 1400;
    const int h = 620;
    plot::Canvas c(w, h);
    plot::Axes ax(c, 70, 60, w - 170, h - 150);
    const double x0 = frames.front().x;
    const double x1 = frames.back().x;
    ax.range(x0, x1, 0.0, max_range_m);
    // the intensity image, one column per pixel (max over the frames it covers)
    const auto cols = static_cast<std::size_t>(ax.width());
    const double rows = static_cast<double>(static_cast<int>(ax.height()));
    const std::size_t samples = frames.front().filtered.size();
    ax.raster([&](int cx, int ry) {
        const std::size_t f0 = static_cast<std::size_t>(cx) * frames.size() / cols;
        const std::size_t f1 =
            std::max(f0 + 1, static_cast<std::size_t>(cx + 1) * frames.size() / cols);
        const double d = max_range_m * (1.0 - (ry + 0.5) / rows);
        const double k = d / mps + delay;
        const auto ki = static_cast<std::size_t>(std::max(0.0, std::round(k)));
        double v = 0.0;
        if (ki < samples) {
            for (std::size_t f = f0; f < f1 && f < frames.size(); ++f) {
                v = std::max(v, static_cast<double>(frames[f].filtered[ki]));
            }
        }
        const double db = 20.0 * std::log10(std::max(v, 1.0));
        return plot::colormap((db - 60.0) / 30.0);  // 1000 .. 31600 LSB
    });
    std::vector<double> xs;
    std::vector<double> us;
    std::vector<double> tof;
    for (const auto& f : frames) {
        xs.push_back(f.x);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        us.push_back(f.us_m >= 0.0 ? f.us_m : nan);
        tof.push_back(f.tof_m >= 0.0 ? f.tof_m : nan);
    }
    ax.dots(xs, us, {1.0, 1.0, 1.0, 0.9}, 1.6);
    ax.dots(xs, tof, {1.0, 0.15, 0.1, 0.9}, 1.6);
    ax.frame("Flying sideways at 0.1 m/s along a row of objects 1 m ahead: ultrasound echoes "
             "(filtered, K_s = 3) and both sensors' distances",
             "position along the row [m]", "range [m]", false);
    ax.legend({{{1, 1, 1, 1}, "ICU-30201 first peak"}, {{1.0, 0.15, 0.1, 1}, "VL53L1 distance"}});
    // object labels under the axis
    std::map<std::string, std::pair<double, double>> spans;
    for (const Obstacle& o : scene.obstacles) {
        if (o.name == "back wall") { continue; }
        const double cx = o.bound_center.x();
        auto [it, fresh] = spans.try_emplace(o.name, cx, cx);
        it->second.first = std::min(it->second.first, cx - o.bound_radius * 0.5);
        it->second.second = std::max(it->second.second, cx + o.bound_radius * 0.5);
        (void)fresh;
    }
    for (const auto& [name, sp] : spans) {
        const double cx = 0.5 * (sp.first + sp.second);
        if (cx < x0 || cx > x1) { continue; }
        c.text(ax.px(cx), ax.top() + ax.height() + 52, name, 11, 0.5, true);
    }
    ax.colorbar(60.0, 90.0, {60.0, 70.0, 80.0, 90.0}, "LSB");
    return c.save(png);
}

bool draw_characterization(const batdeck::sim::CharacterizationSeries& s, double mps, double delay,
                           const std::string& png) {
    const int w = 1100;
    const int h = 560;
    plot::Canvas c(w, h);
    plot::Axes ax(c, 80, 50, w - 120, h - 120);
    ax.range(0.0, 4.6, 0.0, 34000.0);
    // ringdown mask
    c.set({0.9, 0.9, 0.9, 1.0});
    cairo_rectangle(c.cr(), ax.px(0.0), ax.top(), ax.px((20.0 - delay) * mps) - ax.px(0.0),
                    ax.height());
    cairo_fill(c.cr());
    std::vector<std::pair<plot::Color, std::string>> legend;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        const auto& p = s.points[i];
        std::vector<double> xs;
        for (std::size_t k = 0; k < p.mean.size(); ++k) {
            xs.push_back((static_cast<double>(k) - delay) * mps);
        }
        const plot::Color col = plot::palette(i);
        ax.band(xs, p.min, p.max, col.alpha(0.15));
        ax.line(xs, p.mean, col, 1.6);
        legend.emplace_back(col, fmt::format("{:.1f} m: {}/{} at the wall", p.distance_m,
                                             p.detected, p.measurements));
    }
    ax.hline(6000.0, {0.8, 0.0, 0.0, 1.0}, 1.2);
    ax.frame(fmt::format("{:.0f}\u00B0 to a {} wall: mean and min/max (shaded) of {} "
                         "measurements per distance, K_s = 3",
                         s.angle_deg, s.material,
                         s.points.empty() ? 0 : s.points.front().measurements),
             "distance [m] (sample index x c N / 2 f_op, CIC delay removed)", "magnitude [LSB]");
    ax.legend(legend);
    c.text(ax.px(0.02), ax.top() + 14, "ringdown", 10);
    c.text(ax.px(4.55), ax.py(6000.0) - 4, "threshold 6000", 10, 1.0, false, {0.8, 0, 0, 1});
    return c.save(png);
}

void release_picture_caches() { plot::release_caches(); }

bool draw_noise(const std::vector<batdeck::sim::NoiseStats>& stats, const std::string& png) {
    const int w = 900;
    const int h = 500;
    plot::Canvas c(w, h);
    plot::Axes ax(c, 80, 50, w - 120, h - 130);
    double top = 0.0;
    for (const auto& s : stats) { top = std::max(top, s.p99); }
    ax.range(-0.5, static_cast<double>(stats.size()) - 0.5, 0.0, top * 1.15);
    ax.frame("Motor noise while hovering, receive only: standard deviation, median and 99th "
             "percentile per filter",
             "", "magnitude [LSB]", true, false);
    for (std::size_t i = 0; i < stats.size(); ++i) {
        const auto& s = stats[i];
        const auto x = static_cast<double>(i);
        ax.bar(x - 0.18, 0.32, s.std, plot::palette(0));
        ax.bar(x + 0.18, 0.32, s.median, plot::palette(1));
        ax.dots({x}, {s.p99}, plot::palette(3), 4.0);
        c.text(ax.px(x - 0.18), ax.py(s.std) - 4, fmt::format("{:.0f}", s.std), 10, 0.5);
        c.text(ax.px(x), ax.top() + ax.height() + 18, fmt::format("K_s={} K_f={}", s.ks, s.kf), 11,
               0.5);
    }
    ax.legend({{plot::palette(0), "standard deviation"},
               {plot::palette(1), "median"},
               {plot::palette(3), "99th percentile"}});
    return c.save(png);
}

}  // namespace batdeck_sim
