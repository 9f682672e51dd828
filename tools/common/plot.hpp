// SPDX-License-Identifier: Apache-2.0
// The host tools' plotting layer over cairo (PNG output), shared by batdeck-sim and
// batdeck-replay: axes with ticks and labels, lines, shaded bands, markers, bars, raster images,
// colour bars and legends.
#pragma once

#include <cairo.h>
#include <fontconfig/fontconfig.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace plot {

struct Color {
    double r = 0.0;
    double g = 0.0;
    double b = 0.0;
    double a = 1.0;
    [[nodiscard]] Color alpha(double x) const { return {r, g, b, x}; }
};

inline Color rgb(unsigned hex, double a = 1.0) {
    return {static_cast<double>((hex >> 16U) & 0xFFU) / 255.0,
            static_cast<double>((hex >> 8U) & 0xFFU) / 255.0,
            static_cast<double>(hex & 0xFFU) / 255.0, a};
}

/// A categorical palette (Tableau 10).
inline Color palette(std::size_t i) {
    static const unsigned c[] = {0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd,
                                 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22, 0x17becf};
    return rgb(c[i % 10]);
}

/// Viridis-like colour map, t in [0, 1].
inline Color colormap(double t) {
    static const double k[][3] = {
        {0.267, 0.005, 0.329}, {0.283, 0.141, 0.458}, {0.254, 0.265, 0.530}, {0.207, 0.372, 0.553},
        {0.164, 0.471, 0.558}, {0.128, 0.567, 0.551}, {0.135, 0.659, 0.518}, {0.267, 0.749, 0.441},
        {0.478, 0.821, 0.318}, {0.741, 0.873, 0.150}, {0.993, 0.906, 0.144}};
    t = std::clamp(t, 0.0, 1.0) * 10.0;
    const auto i = std::min<std::size_t>(static_cast<std::size_t>(t), 9);
    const double f = t - static_cast<double>(i);
    return {k[i][0] + f * (k[i + 1][0] - k[i][0]), k[i][1] + f * (k[i + 1][1] - k[i][1]),
            k[i][2] + f * (k[i + 1][2] - k[i][2]), 1.0};
}

class Canvas {
public:
    Canvas(int w, int h)
        : surface_(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h)),
          cr_(cairo_create(surface_)), w_(w), h_(h) {
        cairo_set_source_rgb(cr_, 1, 1, 1);
        cairo_paint(cr_);
        cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                               CAIRO_FONT_WEIGHT_NORMAL);
    }
    ~Canvas() {
        cairo_destroy(cr_);
        cairo_surface_destroy(surface_);
    }
    Canvas(const Canvas&) = delete;
    Canvas& operator=(const Canvas&) = delete;

    [[nodiscard]] cairo_t* cr() const { return cr_; }
    [[nodiscard]] int width() const { return w_; }
    [[nodiscard]] int height() const { return h_; }
    /// Writes the PNG; false on failure.
    bool save(const std::string& path) const {
        cairo_surface_flush(surface_);
        return cairo_surface_write_to_png(surface_, path.c_str()) == CAIRO_STATUS_SUCCESS;
    }

    void set(const Color& c) const { cairo_set_source_rgba(cr_, c.r, c.g, c.b, c.a); }
    void text(double x, double y, const std::string& s, double size = 12.0, double align = 0.0,
              bool bold = false, const Color& c = {0.1, 0.1, 0.1, 1.0}) const {
        cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                               bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
        cairo_set_font_size(cr_, size);
        cairo_text_extents_t e;
        cairo_text_extents(cr_, s.c_str(), &e);
        set(c);
        cairo_move_to(cr_, x - align * e.x_advance, y);
        cairo_show_text(cr_, s.c_str());
    }
    void vtext(double x, double y, const std::string& s, double size = 12.0) const {
        cairo_save(cr_);
        cairo_translate(cr_, x, y);
        cairo_rotate(cr_, -M_PI / 2.0);
        text(0, 0, s, size, 0.5);
        cairo_restore(cr_);
    }

private:
    cairo_surface_t* surface_;
    cairo_t* cr_;
    int w_;
    int h_;
};

/// "Nice" tick positions covering [lo, hi].
inline std::vector<double> ticks(double lo, double hi, int target = 6) {
    std::vector<double> out;
    const double span = hi - lo;
    if (!(span > 0.0)) { return {lo}; }
    const double raw = span / target;
    const double mag = std::pow(10.0, std::floor(std::log10(raw)));
    double step = mag;
    for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
        step = m * mag;
        if (raw <= step) { break; }
    }
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) {
        out.push_back(std::abs(v) < 1e-12 * span ? 0.0 : v);
    }
    return out;
}

inline std::string fmt_tick(double v) {
    char buf[32];
    if (std::abs(v) >= 10000.0) {
        std::snprintf(buf, sizeof buf, "%.0fk", v / 1000.0);
    } else if (std::abs(v - std::round(v)) < 1e-9) {
        std::snprintf(buf, sizeof buf, "%.0f", v);
    } else {
        std::snprintf(buf, sizeof buf, "%.2g", v);
    }
    return buf;
}

/// A plot area mapping data to pixels.
class Axes {
public:
    Axes(const Canvas& c, double left, double top, double width, double height)
        : c_(c), x0_(left), y0_(top), w_(width), h_(height) {}

    void range(double xmin, double xmax, double ymin, double ymax) {
        xmin_ = xmin;
        xmax_ = xmax;
        ymin_ = ymin;
        ymax_ = ymax;
    }
    [[nodiscard]] double px(double x) const { return x0_ + (x - xmin_) / (xmax_ - xmin_) * w_; }
    [[nodiscard]] double py(double y) const {
        return y0_ + h_ - (y - ymin_) / (ymax_ - ymin_) * h_;
    }
    [[nodiscard]] double left() const { return x0_; }
    [[nodiscard]] double top() const { return y0_; }
    [[nodiscard]] double width() const { return w_; }
    [[nodiscard]] double height() const { return h_; }

    /// Frame, grid, ticks, labels and title.
    void frame(const std::string& title, const std::string& xlabel, const std::string& ylabel,
               bool grid = true, bool xticks = true) const {
        cairo_t* cr = c_.cr();
        cairo_set_line_width(cr, 1.0);
        for (const double t : xticks ? ticks(xmin_, xmax_) : std::vector<double>{}) {
            if (grid) {
                c_.set({0.88, 0.88, 0.88, 1.0});
                cairo_move_to(cr, px(t), y0_);
                cairo_line_to(cr, px(t), y0_ + h_);
                cairo_stroke(cr);
            }
            c_.text(px(t), y0_ + h_ + 15, fmt_tick(t), 11, 0.5);
        }
        for (const double t : ticks(ymin_, ymax_)) {
            if (grid) {
                c_.set({0.88, 0.88, 0.88, 1.0});
                cairo_move_to(cr, x0_, py(t));
                cairo_line_to(cr, x0_ + w_, py(t));
                cairo_stroke(cr);
            }
            c_.text(x0_ - 6, py(t) + 4, fmt_tick(t), 11, 1.0);
        }
        c_.set({0.2, 0.2, 0.2, 1.0});
        cairo_rectangle(cr, x0_, y0_, w_, h_);
        cairo_stroke(cr);
        c_.text(x0_ + w_ / 2, y0_ - 10, title, 14, 0.5, true);
        c_.text(x0_ + w_ / 2, y0_ + h_ + 34, xlabel, 12, 0.5);
        c_.vtext(x0_ - 48, y0_ + h_ / 2, ylabel, 12);
    }

    void clip() const {
        cairo_save(c_.cr());
        cairo_rectangle(c_.cr(), x0_, y0_, w_, h_);
        cairo_clip(c_.cr());
    }
    void unclip() const { cairo_restore(c_.cr()); }

    void line(const std::vector<double>& xs, const std::vector<double>& ys, const Color& col,
              double width = 1.5, bool dashed = false) const {
        cairo_t* cr = c_.cr();
        clip();
        c_.set(col);
        cairo_set_line_width(cr, width);
        if (dashed) {
            const double d[] = {6.0, 4.0};
            cairo_set_dash(cr, d, 2, 0);
        }
        bool pen = false;
        for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
            if (!std::isfinite(ys[i]) || !std::isfinite(xs[i])) {
                pen = false;
                continue;
            }
            if (pen) {
                cairo_line_to(cr, px(xs[i]), py(ys[i]));
            } else {
                cairo_move_to(cr, px(xs[i]), py(ys[i]));
                pen = true;
            }
        }
        cairo_stroke(cr);
        cairo_set_dash(cr, nullptr, 0, 0);
        unclip();
    }

    void band(const std::vector<double>& xs, const std::vector<double>& lo,
              const std::vector<double>& hi, const Color& col) const {
        if (xs.empty()) { return; }
        cairo_t* cr = c_.cr();
        clip();
        c_.set(col);
        cairo_move_to(cr, px(xs[0]), py(hi[0]));
        for (std::size_t i = 1; i < xs.size(); ++i) { cairo_line_to(cr, px(xs[i]), py(hi[i])); }
        for (std::size_t i = xs.size(); i-- > 0;) { cairo_line_to(cr, px(xs[i]), py(lo[i])); }
        cairo_close_path(cr);
        cairo_fill(cr);
        unclip();
    }

    void dots(const std::vector<double>& xs, const std::vector<double>& ys, const Color& col,
              double r = 2.0) const {
        cairo_t* cr = c_.cr();
        clip();
        c_.set(col);
        for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
            if (!std::isfinite(ys[i])) { continue; }
            cairo_arc(cr, px(xs[i]), py(ys[i]), r, 0, 2 * M_PI);
            cairo_fill(cr);
        }
        unclip();
    }

    void hline(double y, const Color& col, double width = 1.0, bool dashed = true) const {
        line({xmin_, xmax_}, {y, y}, col, width, dashed);
    }

    void bar(double x, double w, double y, const Color& col) const {
        cairo_t* cr = c_.cr();
        c_.set(col);
        const double top = py(std::max(y, ymin_));
        cairo_rectangle(cr, px(x - w / 2), top, px(x + w / 2) - px(x - w / 2), py(ymin_) - top);
        cairo_fill(cr);
    }

    /// Legend entries (colour, label) in the top-right corner.
    /// A raster image over the whole plot area: `colour_at(column, row)` gives the colour of
    /// each pixel (row 0 at the top).
    template <class ColourAt>
    void raster(ColourAt&& colour_at) const {
        const int cols = static_cast<int>(w_);
        const int rows = static_cast<int>(h_);
        if (cols <= 0 || rows <= 0) { return; }
        cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, cols, rows);
        unsigned char* data = cairo_image_surface_get_data(img);
        const int stride = cairo_image_surface_get_stride(img);
        for (int cx = 0; cx < cols; ++cx) {
            for (int ry = 0; ry < rows; ++ry) {
                const Color col = colour_at(cx, ry);
                unsigned char* px = data + ry * stride + cx * 4;
                px[0] = static_cast<unsigned char>(col.b * 255);
                px[1] = static_cast<unsigned char>(col.g * 255);
                px[2] = static_cast<unsigned char>(col.r * 255);
            }
        }
        cairo_surface_mark_dirty(img);
        cairo_set_source_surface(c_.cr(), img, x0_, y0_);
        cairo_paint(c_.cr());
        cairo_surface_destroy(img);
    }

    /// A vertical colour bar right of the plot area for `colormap` over lo_db .. hi_db
    /// (20 log10 of the value), labelled with the values of `labels_db`.
    void colorbar(double lo_db, double hi_db, const std::vector<double>& labels_db,
                  const std::string& unit) const {
        const double bx = x0_ + w_ + 20;
        for (int i = 0; i < 200; ++i) {
            c_.set(colormap(1.0 - i / 200.0));
            cairo_rectangle(c_.cr(), bx, y0_ + i * h_ / 200, 16, h_ / 200 + 1);
            cairo_fill(c_.cr());
        }
        for (const double db : labels_db) {
            const double y = y0_ + (hi_db - db) / (hi_db - lo_db) * h_;
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.0f", std::pow(10.0, db / 20.0));
            c_.text(bx + 20, y + 4, buf, 10);
        }
        c_.text(bx, y0_ - 8, unit, 11);
    }

    void legend(const std::vector<std::pair<Color, std::string>>& entries,
                bool right = true) const {
        double y = y0_ + 16;
        const double x = right ? x0_ + w_ - 190 : x0_ + 10;
        c_.set({1, 1, 1, 0.85});
        cairo_rectangle(c_.cr(), x - 6, y0_ + 4, 190,
                        6 + 16.0 * static_cast<double>(entries.size()));
        cairo_fill(c_.cr());
        for (const auto& [col, label] : entries) {
            c_.set(col);
            cairo_rectangle(c_.cr(), x, y - 9, 16, 10);
            cairo_fill(c_.cr());
            c_.text(x + 22, y, label, 11);
            y += 16;
        }
    }

private:
    const Canvas& c_;
    double x0_;
    double y0_;
    double w_;
    double h_;
    double xmin_ = 0.0;
    double xmax_ = 1.0;
    double ymin_ = 0.0;
    double ymax_ = 1.0;
};

/// Frees cairo's and fontconfig's process-wide caches (call once, at exit, after every picture:
/// keeps leak checkers quiet).
inline void release_caches() {
    cairo_debug_reset_static_data();
    FcFini();
}

}  // namespace plot
