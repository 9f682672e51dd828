// SPDX-License-Identifier: Apache-2.0
// batdeck-replay --plot, drawn with the tools' shared plotting layer.

#include "replay/picture.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/plot.hpp"

namespace replay_picture {

namespace {

bool draw_picture(const Recording& r, const std::string& title, const std::string& png) {
    if (r.steps.empty() || r.samples == 0 || r.filtered.size() != r.steps.size() * r.samples) {
        return false;
    }
    const int w = 1300;
    const int h = 1000;
    plot::Canvas c(w, h);
    const double left = 80;
    const double width = w - 190;
    plot::Axes rti(c, left, 60, width, 470);
    plot::Axes range(c, left, 600, width, 200);
    plot::Axes speed(c, left, 860, width, 90);
    const double t0 = r.steps.front().t_s;
    const double t1 = std::max(r.steps.back().t_s, t0 + 1e-3);
    const double mps = static_cast<double>(r.geometry.metres_per_sample());
    const double delay = static_cast<double>(r.geometry.delay_samples());
    const double max_range = std::max(0.1, static_cast<double>(r.geometry.range_m(r.samples)));
    rti.range(t0, t1, 0.0, max_range);

    // one column per pixel: the largest value of the frames within its time span, or the frame
    // that holds at its time when frames are sparser than pixels; grey where nothing was processed
    std::vector<double> times;
    times.reserve(r.steps.size());
    for (const Step& s : r.steps) { times.push_back(s.t_s); }
    const double cols = static_cast<double>(static_cast<int>(rti.width()));
    const double rows = static_cast<double>(static_cast<int>(rti.height()));
    const double lo_db = 60.0;
    const double hi_db = 90.0;  // 1000 .. 31600 LSB
    rti.raster([&](int cx, int ry) {
        const double ta = t0 + (t1 - t0) * cx / cols;
        const double tb = t0 + (t1 - t0) * (cx + 1) / cols;
        auto f0 = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), ta) -
                                           times.begin());
        auto f1 = static_cast<std::size_t>(std::lower_bound(times.begin(), times.end(), tb) -
                                           times.begin());
        if (f0 == f1) {
            f0 = f0 > 0 ? f0 - 1 : 0;
            f1 = f0 + 1;
        }
        const double d = max_range * (1.0 - (ry + 0.5) / rows);
        const double k = std::round(d / mps + delay);
        if (k < 0.0 || k >= static_cast<double>(r.samples)) { return plot::Color{0, 0, 0, 1}; }
        const auto ki = static_cast<std::size_t>(k);
        double v = -1.0;
        for (std::size_t f = f0; f < f1 && f < r.steps.size(); ++f) {
            v = std::max(v, static_cast<double>(r.filtered[f * r.samples + ki]));
        }
        if (v < 0.0) { return plot::Color{0.55, 0.55, 0.55, 1.0}; }
        const double db = 20.0 * std::log10(std::max(v, 1.0));
        return plot::colormap((db - lo_db) / (hi_db - lo_db));
    });

    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<double> det;
    std::vector<double> rejected_t;
    std::vector<double> forward;
    std::size_t detections = 0;
    for (const Step& s : r.steps) {
        det.push_back(s.target ? s.distance_m : nan);
        detections += s.target ? 1U : 0U;
        forward.push_back(s.forward_mps);
        if (!s.processed) { rejected_t.push_back(s.t_s); }
    }
    rti.dots(times, det, {1.0, 1.0, 1.0, 0.95}, 2.2);
    rti.frame(title, "", "range [m]", false);
    rti.legend({{{1, 1, 1, 1}, "first peak (detection)"},
                {{0.55, 0.55, 0.55, 1}, "frame rejected or stale"}});
    rti.colorbar(lo_db, hi_db, {60.0, 70.0, 80.0, 90.0}, "LSB");
    // the threshold on the colour bar (the fixed one, or the adaptive one at the frame's end)
    double threshold = 0.0;
    for (const Step& s : r.steps) { threshold = s.processed ? s.threshold_lsb : threshold; }
    if (threshold > 0.0) {
        const double db = 20.0 * std::log10(threshold);
        const double y = rti.top() + (hi_db - db) / (hi_db - lo_db) * rti.height();
        if (y >= rti.top() && y <= rti.top() + rti.height()) {
            c.set({0.85, 0.0, 0.0, 1.0});
            cairo_set_line_width(c.cr(), 2.0);
            cairo_move_to(c.cr(), rti.left() + rti.width() + 16, y);
            cairo_line_to(c.cr(), rti.left() + rti.width() + 40, y);
            cairo_stroke(c.cr());
            c.text(rti.left() + rti.width() + 20, y - 4, "threshold", 9, 0.0, false,
                   {0.85, 0.0, 0.0, 1.0});
        }
    }

    range.range(t0, t1, 0.0, max_range);
    range.frame(fmt::format("distance of the first peak: {} detections in {} measurements, {} "
                            "rejected or stale",
                            detections, r.steps.size(), rejected_t.size()),
                "", "distance [m]");
    range.dots(times, det, plot::palette(0), 2.2);
    range.dots(rejected_t, std::vector<double>(rejected_t.size(), 0.03 * max_range),
               plot::palette(3), 3.0);
    range.legend({{plot::palette(0), "detection"}, {plot::palette(3), "rejected or stale frame"}});

    double vmax = 0.1;
    for (const double v : forward) { vmax = std::max(vmax, v); }
    speed.range(t0, t1, 0.0, vmax * 1.1);
    speed.line(times, forward, plot::palette(2), 1.6);
    speed.frame("forward velocity commanded by the controller", "time [s]", "v [m/s]");
    return c.save(png);
}

}  // namespace

bool draw(const Recording& r, const std::string& title, const std::string& png) {
    const bool ok = draw_picture(r, title, png);
    plot::release_caches();  // one picture per run: free cairo's and fontconfig's caches
    return ok;
}

}  // namespace replay_picture
