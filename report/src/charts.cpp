// Charts drawn with cairo's toy text API (DejaVu Sans through fontconfig), once to a PNG image surface and
// once to an SVG surface, from the same drawing code.
#include "debrislab/report/charts.hpp"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <numbers>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "vector_drawing.hpp"

namespace debrislab::report {

namespace {

namespace fs = std::filesystem;
// A chart's drawing; it owns copies of what it draws, since the PDF draws it again later (VectorDrawing).
using Draw = std::function<void(cairo_t*, double width, double height)>;
using Colour = std::array<double, 3>;

constexpr std::array<Colour, 6> kPalette = {{{0.12, 0.47, 0.71},
                                             {0.84, 0.15, 0.16},
                                             {0.17, 0.63, 0.17},
                                             {1.00, 0.50, 0.05},
                                             {0.58, 0.40, 0.74},
                                             {0.55, 0.34, 0.29}}};

Figure render(const Draw& draw, const std::string& stem, int width, int height, double dpi,
              const std::string& caption) {
  if (!(dpi >= 24.0 && dpi <= 1200.0)) {
    throw InputError(fmt::format("chart {}: {} dpi; expected 24 to 1200", stem, dpi));
  }
  fs::create_directories(fs::path(stem).parent_path());
  const std::string png = stem + ".png";
  const std::string svg = stem + ".svg";
  // cairo reports a failed write as a status; errno, as the write left it, names the cause.
  const auto check = [](const OutputFile& file, cairo_status_t status) {
    if (status == CAIRO_STATUS_SUCCESS) return;
    if (status == CAIRO_STATUS_WRITE_ERROR) file.fail_with_errno();
    file.fail(cairo_status_to_string(status));
  };
  OutputFile png_file(png, "chart");
  const double scale = dpi / kScreenDpi;
  cairo_surface_t* image =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, static_cast<int>(std::lround(width * scale)),
                                 static_cast<int>(std::lround(height * scale)));
  cairo_t* cr = cairo_create(image);
  cairo_scale(cr, scale, scale);
  draw(cr, width, height);
  cairo_destroy(cr);
  errno = 0;
  const cairo_status_t written = cairo_surface_write_to_png(image, png_file.temporary().c_str());
  cairo_surface_destroy(image);
  check(png_file, written);
  OutputFile svg_file(svg, "chart");
  cairo_surface_t* vector = cairo_svg_surface_create(svg_file.temporary().c_str(), width, height);
  cr = cairo_create(vector);
  draw(cr, width, height);
  cairo_destroy(cr);
  errno = 0;
  cairo_surface_finish(vector);
  const cairo_status_t finished = cairo_surface_status(vector);
  cairo_surface_destroy(vector);
  check(svg_file, finished);
  png_file.commit();
  svg_file.commit();
  return Figure{caption, png, svg,
                std::make_shared<const VectorDrawing>(
                    VectorDrawing{draw, static_cast<double>(width), static_cast<double>(height)})};
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size, double align_x = 0.0,
          double align_y = 0.0, bool bold = false, double angle = 0.0) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, s.c_str(), &extents);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -align_x * extents.x_advance, align_y * size * 0.75);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over `range`.
double tick_step(double range, int count) {
  const double raw = range / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * power >= raw) return m * power;
  }
  return 10.0 * power;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
  void pad(double share) {
    if (empty()) lo = 0.0, hi = 1.0;
    if (hi - lo < 1e-12) lo -= 0.5, hi += 0.5;
    const double margin = (hi - lo) * share;
    lo -= margin;
    hi += margin;
  }
};

// Plot area with axes: maps data to pixels and draws frame, ticks, labels and title.
struct Axes {
  double left = 0, top = 0, right = 0, bottom = 0;
  Range x, y;
  bool log_x = false;
  bool reverse_x = false;               // x.hi on the left
  std::vector<std::string> categories;  // when given: x ticks at 0, 1, ... with these names

  double px(double v) const {
    const double t = log_x ? (std::log10(v) - std::log10(x.lo)) / (std::log10(x.hi) - std::log10(x.lo))
                           : (v - x.lo) / (x.hi - x.lo);
    return left + (reverse_x ? 1.0 - t : t) * (right - left);
  }
  double py(double v) const { return bottom - (v - y.lo) / (y.hi - y.lo) * (bottom - top); }

  void draw(cairo_t* cr, const std::string& title, const std::string& x_label,
            const std::string& y_label) const {
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, left, top, right - left, bottom - top);
    cairo_stroke(cr);
    std::vector<double> x_ticks;
    if (!categories.empty()) {
      for (std::size_t k = 0; k < categories.size(); ++k) x_ticks.push_back(static_cast<double>(k));
    } else if (log_x) {
      for (double decade = std::pow(10.0, std::floor(std::log10(x.lo))); decade <= x.hi; decade *= 10.0) {
        for (const double m : {1.0, 2.0, 5.0}) {
          if (m * decade >= x.lo && m * decade <= x.hi) x_ticks.push_back(m * decade);
        }
      }
    } else {
      const double step = tick_step(x.hi - x.lo, 6);
      for (double v = std::ceil(x.lo / step) * step; v <= x.hi + 1e-9 * step; v += step) x_ticks.push_back(v);
    }
    for (const double v : x_ticks) {
      cairo_move_to(cr, px(v), bottom);
      cairo_line_to(cr, px(v), bottom + 4);
      cairo_stroke(cr);
      const std::string label = categories.empty() ? fmt::format("{:g}", std::abs(v) < 1e-12 ? 0.0 : v)
                                                   : categories[static_cast<std::size_t>(std::lround(v))];
      text(cr, px(v), bottom + 16, label, 11, 0.5);
    }
    const double step = tick_step(y.hi - y.lo, 5);
    for (double v = std::ceil(y.lo / step) * step; v <= y.hi + 1e-9 * step; v += step) {
      cairo_move_to(cr, left - 4, py(v));
      cairo_line_to(cr, left, py(v));
      cairo_stroke(cr);
      text(cr, left - 7, py(v), fmt::format("{:g}", std::abs(v) < 1e-12 ? 0.0 : v), 11, 1.0, 0.5);
    }
    text(cr, (left + right) / 2, top - 12, title, 14, 0.5, 0.0, true);
    text(cr, (left + right) / 2, bottom + 36, x_label, 12, 0.5);
    text(cr, left - 52, (top + bottom) / 2, y_label, 12, 0.5, 0.0, false, -M_PI / 2);
  }
};

void background(cairo_t* cr) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
}

void legend(cairo_t* cr, double x, double y, const std::vector<std::pair<std::string, Colour>>& entries) {
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Colour& c = entries[k].second;
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_rectangle(cr, x, y + 18.0 * k - 5, 14, 10);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, x + 20, y + 18.0 * k, entries[k].first, 11, 0.0, 0.5);
  }
}

// The palette's colours in order, for charts whose series are their place in it.
std::vector<std::pair<std::string, Colour>> in_order(const std::vector<std::string>& labels) {
  std::vector<std::pair<std::string, Colour>> entries;
  for (std::size_t k = 0; k < labels.size(); ++k)
    entries.emplace_back(labels[k], kPalette[k % kPalette.size()]);
  return entries;
}

// The colour of series `s`, the `k`-th of its chart.
const Colour& colour_of(const Series& s, std::size_t k) {
  return kPalette[(s.colour >= 0 ? static_cast<std::size_t>(s.colour) : k) % kPalette.size()];
}

// A small dot at each point of a series.
void dots(cairo_t* cr, const Axes& axes, const Series& s) {
  for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
    if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
    cairo_arc(cr, axes.px(s.x[k]), axes.py(s.y[k]), 2.0, 0.0, 2.0 * std::numbers::pi);
    cairo_fill(cr);
  }
}

void stroke_series(cairo_t* cr, const Axes& axes, const Series& s) {
  bool drawing = false;
  for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
    const bool valid = std::isfinite(s.x[k]) && std::isfinite(s.y[k]) && (!axes.log_x || s.x[k] > 0.0);
    if (!valid) {
      if (drawing && s.closed) cairo_close_path(cr);
      drawing = false;
      continue;
    }
    if (drawing) {
      cairo_line_to(cr, axes.px(s.x[k]), axes.py(s.y[k]));
    } else {
      cairo_move_to(cr, axes.px(s.x[k]), axes.py(s.y[k]));
      drawing = true;
    }
  }
  if (drawing && s.closed) cairo_close_path(cr);
  cairo_stroke(cr);
}

// A dot at each point of a series with errors, and its bar from y - error to y + error with caps.
void error_bars(cairo_t* cr, const Axes& axes, const Series& s) {
  if (s.error.empty()) return;
  for (std::size_t k = 0; k < s.x.size() && k < s.y.size() && k < s.error.size(); ++k) {
    if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
    const double x = axes.px(s.x[k]);
    cairo_arc(cr, x, axes.py(s.y[k]), 3.5, 0.0, 2.0 * std::numbers::pi);
    cairo_fill(cr);
    if (!std::isfinite(s.error[k]) || s.error[k] <= 0.0) continue;
    const double low = axes.py(s.y[k] - s.error[k]), high = axes.py(s.y[k] + s.error[k]);
    cairo_move_to(cr, x, low);
    cairo_line_to(cr, x, high);
    for (const double y : {low, high}) {
      cairo_move_to(cr, x - 5.0, y);
      cairo_line_to(cr, x + 5.0, y);
    }
    cairo_stroke(cr);
  }
}

// Colour of a share t in [0, 1]: a blue-green-yellow ramp like viridis (five anchors, linear between).
Colour ramp(double t) {
  static constexpr std::array<Colour, 5> anchors = {
      {{0.27, 0.00, 0.33}, {0.23, 0.32, 0.55}, {0.13, 0.57, 0.55}, {0.37, 0.79, 0.38}, {0.99, 0.91, 0.14}}};
  t = std::clamp(t, 0.0, 1.0) * (anchors.size() - 1);
  const auto k = std::min(static_cast<std::size_t>(t), anchors.size() - 2);
  const double f = t - static_cast<double>(k);
  return {anchors[k][0] + f * (anchors[k + 1][0] - anchors[k][0]),
          anchors[k][1] + f * (anchors[k + 1][1] - anchors[k][1]),
          anchors[k][2] + f * (anchors[k + 1][2] - anchors[k][2])};
}

}  // namespace

Figure draw_line_chart(const LineChart& chart, const std::string& stem, int width, int height, double dpi) {
  const Draw draw = [=](cairo_t* cr, double w, double h) {
    background(cr);
    Axes axes;
    axes.log_x = chart.log_x;
    axes.left = 80;
    axes.top = 40;
    axes.right = w - 170;
    axes.bottom = h - 56;
    for (const auto* list : {&chart.series, &chart.guides}) {
      for (const Series& s : *list) {
        for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
          if (!std::isfinite(s.y[k]) || (chart.log_x && !(s.x[k] > 0.0))) continue;
          axes.x.add(s.x[k]);
          axes.y.add(s.y[k]);
          if (k < s.error.size() && std::isfinite(s.error[k])) {
            axes.y.add(s.y[k] - s.error[k]);
            axes.y.add(s.y[k] + s.error[k]);
          }
        }
      }
    }
    if (!chart.x_categories.empty()) {
      axes.categories = chart.x_categories;
      axes.x = {-0.5, static_cast<double>(chart.x_categories.size()) - 0.5};
    } else if (chart.log_x) {
      if (axes.x.empty()) axes.x = {1.0, 10.0};
    } else {
      axes.x.pad(0.03);
    }
    axes.y.pad(0.05);
    if (chart.equal_aspect) {  // widen the range that is short for its pixel extent
      const double sx = (axes.x.hi - axes.x.lo) / (axes.right - axes.left);
      const double sy = (axes.y.hi - axes.y.lo) / (axes.bottom - axes.top);
      if (sx > sy) {
        const double grow = (sx * (axes.bottom - axes.top) - (axes.y.hi - axes.y.lo)) / 2;
        axes.y.lo -= grow, axes.y.hi += grow;
      } else {
        const double grow = (sy * (axes.right - axes.left) - (axes.x.hi - axes.x.lo)) / 2;
        axes.x.lo -= grow, axes.x.hi += grow;
      }
    }
    cairo_save(cr);
    cairo_rectangle(cr, axes.left, axes.top, axes.right - axes.left, axes.bottom - axes.top);
    cairo_clip(cr);
    cairo_set_line_width(cr, 1.0);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    for (const Series& s : chart.guides) stroke_series(cr, axes, s);
    cairo_set_line_width(cr, 2.0);
    std::vector<std::pair<std::string, Colour>> entries;
    for (std::size_t k = 0; k < chart.series.size(); ++k) {
      const Series& s = chart.series[k];
      const Colour& c = colour_of(s, k);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      if (s.dots) {
        dots(cr, axes, s);
      } else {
        stroke_series(cr, axes, s);
      }
      error_bars(cr, axes, s);
      if (!s.label.empty()) entries.emplace_back(s.label, c);
    }
    cairo_restore(cr);
    axes.draw(cr, chart.title, chart.x_label, chart.y_label);
    legend(cr, axes.right + 16, axes.top + 10, entries);
  };
  return render(draw, stem, width, height, dpi, chart.title);
}

Figure draw_bar_chart(const BarChart& chart, const std::string& stem, int width, int height, double dpi) {
  const Draw draw = [=](cairo_t* cr, double w, double h) {
    background(cr);
    Axes axes;
    axes.left = 80;
    axes.top = 40;
    axes.right = w - 190;
    axes.bottom = h - 56;
    axes.x = {0.0, static_cast<double>(std::max<std::size_t>(1, chart.categories.size()))};
    axes.y.add(0.0);
    for (const auto& values : chart.values) {
      for (const double v : values) axes.y.add(v);
    }
    axes.y.pad(0.0);
    axes.y.lo = 0.0;
    axes.y.hi *= 1.1;
    const double slots = static_cast<double>(std::max<std::size_t>(1, chart.series_labels.size()));
    for (std::size_t s = 0; s < chart.values.size(); ++s) {
      const Colour& c = kPalette[s % kPalette.size()];
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      for (std::size_t k = 0; k < chart.values[s].size(); ++k) {
        const double v = chart.values[s][k];
        if (!std::isfinite(v)) continue;
        const double x0 = axes.px(k + 0.15 + 0.7 * s / slots);
        const double x1 = axes.px(k + 0.15 + 0.7 * (s + 1) / slots);
        cairo_rectangle(cr, x0, axes.py(v), x1 - x0 - 2, axes.py(0.0) - axes.py(v));
        cairo_fill(cr);
      }
    }
    // Category names under the groups of bars instead of numeric x ticks.
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    cairo_rectangle(cr, axes.left, axes.top, axes.right - axes.left, axes.bottom - axes.top);
    cairo_stroke(cr);
    const double step = tick_step(axes.y.hi - axes.y.lo, 5);
    for (double v = 0.0; v <= axes.y.hi + 1e-9 * step; v += step) {
      cairo_move_to(cr, axes.left - 4, axes.py(v));
      cairo_line_to(cr, axes.left, axes.py(v));
      cairo_stroke(cr);
      text(cr, axes.left - 7, axes.py(v), fmt::format("{:g}", v), 11, 1.0, 0.5);
    }
    for (std::size_t k = 0; k < chart.categories.size(); ++k) {
      text(cr, axes.px(k + 0.5), axes.bottom + 16, chart.categories[k], 11, 0.5);
    }
    text(cr, (axes.left + axes.right) / 2, axes.top - 12, chart.title, 14, 0.5, 0.0, true);
    text(cr, axes.left - 52, (axes.top + axes.bottom) / 2, chart.y_label, 12, 0.5, 0.0, false, -M_PI / 2);
    legend(cr, axes.right + 16, axes.top + 10, in_order(chart.series_labels));
  };
  return render(draw, stem, width, height, dpi, chart.title);
}

Figure draw_thickness_map(const ThicknessGrid& grid, const LabGeometry& geometry, const std::string& title,
                          const std::string& stem, int width, int height, double dpi) {
  if (grid.nx < 2 || grid.ny < 2 || !(grid.cell > 0.0) ||
      grid.thickness.size() != static_cast<std::size_t>(grid.nx) * grid.ny) {
    throw InputError(
        fmt::format("thickness map {}: a grid of {} x {} cells of {} m holds {} values; expected "
                    "at least 2 x 2 cells of positive size and nx * ny values",
                    stem, grid.nx, grid.ny, grid.cell, grid.thickness.size()));
  }
  double peak = 0.0;  // [m]
  for (const double t : grid.thickness) {
    if (std::isfinite(t)) peak = std::max(peak, t);
  }
  // Contours at a round step in mm (1, 2 or 5 times a power of ten), six to twelve over the thickest point.
  const double step_mm = peak > 0.0 ? tick_step(1e3 * peak, 12) : 10.0;
  const double step = 1e-3 * step_mm;
  // The plan as the top view and the paper's Fig. 7: flow (x) upwards, y along the valley to the left, one
  // scale on both axes. The plot fills the width; the figure is as high as that needs, at most `height`.
  Axes axes;
  axes.x = {grid.y0, grid.y0 + grid.ny * grid.cell};
  axes.y = {grid.x0, grid.x0 + grid.nx * grid.cell};
  axes.reverse_x = true;
  axes.left = 80;
  axes.top = 40;
  axes.right = width - 140;
  const double span_x = axes.x.hi - axes.x.lo, span_y = axes.y.hi - axes.y.lo;
  const double points_per_metre = std::min((axes.right - axes.left) / span_x, (height - 96.0) / span_y);
  const double plot_w = span_x * points_per_metre;
  axes.left += (axes.right - axes.left - plot_w) / 2;
  axes.right = axes.left + plot_w;
  axes.bottom = axes.top + span_y * points_per_metre;
  const int figure_height = static_cast<int>(std::ceil(axes.bottom + 56));
  const Draw draw = [=](cairo_t* cr, double /*width*/, double /*height*/) {
    background(cr);
    const auto thickness = [&](int ix, int iy) {  // no deposit (NaN) and zero alike
      const double t = grid.at(ix, iy);
      return std::isfinite(t) && t > 0.0 ? t : 0.0;
    };
    for (int iy = 0; iy < grid.ny; ++iy) {
      for (int ix = 0; ix < grid.nx; ++ix) {
        const double t = thickness(ix, iy);
        if (t <= 0.0) continue;
        const Colour c = ramp(t / peak);
        cairo_set_source_rgb(cr, c[0], c[1], c[2]);
        const auto [x0, x1] =
            std::minmax({axes.px(grid.y0 + iy * grid.cell), axes.px(grid.y0 + (iy + 1) * grid.cell)});
        const double y0 = axes.py(grid.x0 + (ix + 1) * grid.cell);
        cairo_rectangle(cr, x0, y0, x1 - x0 + 0.5, axes.py(grid.x0 + ix * grid.cell) - y0 + 0.5);
        cairo_fill(cr);
      }
    }
    // The valley bottom (x = 0) and the chute's axis, thin and dashed under the contours.
    const sim::FlumeGeometry& flume = geometry.flume;
    const double dashes[] = {6.0, 4.0};
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
    cairo_set_line_width(cr, 0.8);
    cairo_set_dash(cr, dashes, 2, 0.0);
    cairo_move_to(cr, axes.left, axes.py(0.0));
    cairo_line_to(cr, axes.right, axes.py(0.0));
    cairo_move_to(cr, axes.px(flume.chute_centre_y), axes.top);
    cairo_line_to(cr, axes.px(flume.chute_centre_y), axes.bottom);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    // The chute outlet: the chute's width along the landslide crest.
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, 3.0);
    cairo_move_to(cr, axes.px(flume.chute_centre_y - flume.chute_width / 2), axes.py(flume.outlet[0]));
    cairo_line_to(cr, axes.px(flume.chute_centre_y + flume.chute_width / 2), axes.py(flume.outlet[0]));
    cairo_stroke(cr);
    // Contour lines by marching squares over the cell centres, their pieces kept for the labels.
    std::vector<std::vector<std::array<double, 2>>> pieces;  // [level][midpoint of each piece, in points]
    cairo_set_line_width(cr, 0.8);
    for (int k = 1; k * step < peak; ++k) {
      const double level = k * step;
      pieces.emplace_back();
      for (int iy = 0; iy + 1 < grid.ny; ++iy) {
        for (int ix = 0; ix + 1 < grid.nx; ++ix) {
          const std::array<std::array<double, 3>, 4> corners = {{
              {grid.y_centre(iy), grid.x_centre(ix), thickness(ix, iy)},
              {grid.y_centre(iy + 1), grid.x_centre(ix), thickness(ix, iy + 1)},
              {grid.y_centre(iy + 1), grid.x_centre(ix + 1), thickness(ix + 1, iy + 1)},
              {grid.y_centre(iy), grid.x_centre(ix + 1), thickness(ix + 1, iy)},
          }};
          std::vector<std::array<double, 2>> crossings;
          for (int e = 0; e < 4; ++e) {
            const auto& a = corners[e];
            const auto& b = corners[(e + 1) % 4];
            if ((a[2] < level) == (b[2] < level)) continue;
            const double f = (level - a[2]) / (b[2] - a[2]);
            crossings.push_back({axes.px(a[0] + f * (b[0] - a[0])), axes.py(a[1] + f * (b[1] - a[1]))});
          }
          for (std::size_t c = 0; c + 1 < crossings.size(); c += 2) {
            cairo_move_to(cr, crossings[c][0], crossings[c][1]);
            cairo_line_to(cr, crossings[c + 1][0], crossings[c + 1][1]);
            pieces.back().push_back(
                {(crossings[c][0] + crossings[c + 1][0]) / 2, (crossings[c][1] + crossings[c + 1][1]) / 2});
          }
        }
      }
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      cairo_stroke(cr);
    }
    // Labels on a white box, each placed only where it overlaps no other label and lies inside the plot:
    // first the marks, then at most two per contour (the second well away from the first).
    struct Box {
      double x0, y0, x1, y1;
      bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
    };
    std::vector<Box> placed;
    constexpr double kLabelSize = 10.0;
    const auto label_box = [&](const std::string& s, double cx, double cy) {
      cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
      cairo_set_font_size(cr, kLabelSize);
      cairo_text_extents_t extents;
      cairo_text_extents(cr, s.c_str(), &extents);
      const double half_w = extents.x_advance / 2 + 2, half_h = kLabelSize * 0.6;
      return Box{cx - half_w, cy - half_h, cx + half_w, cy + half_h};
    };
    const auto try_label = [&](const std::string& s, double cx, double cy) {
      const Box box = label_box(s, cx, cy);
      if (box.x0 < axes.left || box.x1 > axes.right || box.y0 < axes.top || box.y1 > axes.bottom)
        return false;
      for (const Box& other : placed) {
        if (box.overlaps(other)) return false;
      }
      placed.push_back(box);
      cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
      cairo_rectangle(cr, box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      text(cr, cx, cy, s, kLabelSize, 0.5, 0.5);
      return true;
    };
    const double outlet_y = axes.py(flume.outlet[0]);
    try_label("chute outlet", axes.px(flume.chute_centre_y), outlet_y - kLabelSize);
    try_label("chute axis", axes.px(flume.chute_centre_y), axes.top + kLabelSize);
    try_label("valley bottom", axes.left + 40, axes.py(0.0));
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      const std::string s = fmt::format("{:g}", (k + 1) * step_mm);
      const auto& candidates = pieces[k];
      const std::size_t stride = std::max<std::size_t>(1, candidates.size() / 16);
      std::vector<std::array<double, 2>> labelled;
      for (std::size_t c = 0; c < candidates.size() && labelled.size() < 2; c += stride) {
        const auto& p = candidates[c];
        const bool far = std::all_of(labelled.begin(), labelled.end(), [&](const auto& q) {
          return std::hypot(p[0] - q[0], p[1] - q[1]) > 0.25 * (axes.right - axes.left);
        });
        if (far && try_label(s, p[0], p[1])) labelled.push_back(p);
      }
    }
    axes.draw(cr, title, "y along the valley (m)", "x across the valley (m)");
    // Colour bar in mm, ticked at the contours.
    const double bar_left = axes.right + 24;
    const double bar_top = axes.top + 14;
    for (int k = 0; k < 100; ++k) {
      const Colour c = ramp(k / 99.0);
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      const double y = axes.bottom - (axes.bottom - bar_top) * (k + 1) / 100.0;
      cairo_rectangle(cr, bar_left, y, 14, (axes.bottom - bar_top) / 100.0 + 0.5);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    text(cr, bar_left - 4, axes.top, "thickness (mm)", 10, 0.0, 0.0);
    if (peak > 0.0) {
      const double tick_every = tick_step(1e3 * peak, 5);
      cairo_set_line_width(cr, 1.0);
      for (double v = 0.0; v <= 1e3 * peak + 1e-9; v += tick_every) {
        const double y = axes.bottom - (axes.bottom - bar_top) * v / (1e3 * peak);
        cairo_move_to(cr, bar_left + 14, y);
        cairo_line_to(cr, bar_left + 18, y);
        cairo_stroke(cr);
        text(cr, bar_left + 21, y, fmt::format("{:g}", v), 10, 0.0, 0.5);
      }
    }
  };
  return render(draw, stem, width, figure_height, dpi,
                fmt::format("{}: vertical thickness of the deposit in plan, contours every {:g} mm, flow "
                            "upwards from the chute outlet (dashed: the chute's axis and the valley bottom)",
                            title, step_mm));
}

Figure draw_group_spread_chart(const std::vector<GroupMetrics>& groups, const std::string& metric_id,
                               const std::string& title, const std::string& y_label, const std::string& stem,
                               int width, int height, double dpi) {
  LineChart chart{title, "gradation", y_label, {}, {}, false, false, {}};
  for (const Gradation g : {Gradation::fine, Gradation::even, Gradation::coarse})
    chart.x_categories.push_back(gradation_text(g));
  std::map<long, std::vector<const GroupMetrics*>> by_angle;  // in thousandths of a degree
  for (const GroupMetrics& g : groups) {
    if (g.gradation) by_angle[std::lround(g.start_angle_deg * 1000.0)].push_back(&g);
  }
  constexpr double kAngleSpacing = 0.14;  // the angles' columns side by side within a gradation
  constexpr double kSeedSpacing = 0.02;   // a group's seeds side by side within its column
  int colour = 0;
  for (const auto& [angle, members] : by_angle) {
    const double offset = kAngleSpacing * (colour - 0.5 * (static_cast<double>(by_angle.size()) - 1.0));
    Series means{fmt::format("{:g} deg start-up zone", angle / 1000.0), {}, {}};
    Series seeds{"", {}, {}};
    means.colour = seeds.colour = colour++;
    seeds.dots = true;
    std::vector<const GroupMetrics*> ordered = members;
    std::stable_sort(ordered.begin(), ordered.end(), [](const GroupMetrics* a, const GroupMetrics* b) {
      return a->gradation < b->gradation;
    });
    for (const GroupMetrics* g : ordered) {
      const double x = static_cast<double>(static_cast<int>(*g->gradation)) + offset;
      means.x.push_back(x);
      means.y.push_back(g->value(metric_id));
      means.error.push_back(sample_spread(*g, metric_id));
      const std::vector<double> samples = g->sample_values(metric_id);
      for (std::size_t k = 0; k < samples.size(); ++k) {
        seeds.x.push_back(x + kSeedSpacing * (static_cast<double>(k) - 0.5 * (samples.size() - 1.0)));
        seeds.y.push_back(samples[k]);
      }
    }
    chart.series.push_back(means);
    chart.series.push_back(seeds);
  }
  return draw_line_chart(chart, stem, width, height, dpi);
}

void add_claim_charts(ReportInput& input, const std::vector<GroupMetrics>& groups,
                      const std::vector<ClaimResult>& claims, const std::string& directory) {
  const std::vector<Metric> definitions = metric_definitions();
  for (const ClaimResult& c : claims) {
    if (c.verdict == Verdict::agrees || c.verdict == Verdict::not_tested) continue;
    for (const std::string& id : c.metric_ids) {
      const auto found =
          std::find_if(definitions.begin(), definitions.end(), [&](const Metric& m) { return m.id == id; });
      if (found == definitions.end()) continue;
      const std::string y_label =
          found->unit == "1" ? found->name : fmt::format("{} ({})", found->name, found->unit);
      input.claim_figures[c.id].push_back(draw_group_spread_chart(
          groups, id, fmt::format("{}: {} over the seeds", c.id, found->name), y_label,
          (fs::path(directory) / "charts" / fmt::format("claim-{}-{}", c.id, id)).string(), 1000, 420,
          input.chart_dpi));
    }
  }
}

void add_report_charts(ReportInput& input, const std::string& directory) {
  const fs::path charts = fs::path(directory) / "charts";
  std::vector<std::string> names;
  for (const RunReport& run : input.runs) {
    names.push_back(run.identity.group > 0 ? fmt::format("G{}", run.identity.group) : run.identity.label);
  }
  LineChart outlines{"Plan outlines of the deposits (Fig. 6, 7a)",
                     "along the chute outlet, y - chute centre (m)",
                     "from the chute outlet, x - outlet x (m)",
                     {},
                     {},
                     false,
                     true};
  LineChart profiles{"Profiles along the chute centre line (Fig. 8a)",
                     "x across the valley (m)",
                     "z (m)",
                     {},
                     {},
                     false,
                     true};
  LineChart gradations{"Gradation curves (Fig. 1)", "diameter (mm)", "mass finer (%)", {}, {}, true, false};
  BarChart timing{"Time of entering the valley and of completing accumulation (Fig. 5)",
                  "time (s)",
                  names,
                  {"entering the valley", "accumulation complete"},
                  {{}, {}}};
  for (std::size_t r = 0; r < input.runs.size(); ++r) {
    RunReport& run = input.runs[r];
    const RunMetrics& m = run.metrics;
    const LabGeometry& geometry = run.geometry;
    const std::string stem = (charts / fmt::format("run{:02d}", r)).string();
    if (m.thickness.nx >= 2 && m.thickness.ny >= 2) {
      run.figures.figures.push_back(draw_thickness_map(m.thickness, geometry,
                                                       names[r] + ": deposit thickness", stem + "-thickness",
                                                       1000, 420, input.chart_dpi));
    }
    Series outline{names[r], {}, {}, true};
    for (const auto& loop : m.outline.loops) {
      for (const auto& p : loop) {
        outline.x.push_back(p[1] - geometry.flume.chute_centre_y);
        outline.y.push_back(p[0] - geometry.flume.outlet[0]);
      }
      outline.x.push_back(NAN);
      outline.y.push_back(NAN);
    }
    outlines.series.push_back(outline);
    const Series profile{names[r], m.profile.x, m.profile.surface_z, false};
    profiles.series.push_back(profile);
    LineChart single{names[r] + ": profile along the chute centre line",
                     "x across the valley (m)",
                     "z (m)",
                     {profile},
                     {{"valley", m.profile.x, m.profile.valley_z, false}},
                     false,
                     true};
    run.figures.figures.push_back(draw_line_chart(single, stem + "-profile", 1000, 420, input.chart_dpi));
    Series gradation{names[r], {}, {}, false};
    for (const auto& p : m.gradation_curve) {
      gradation.x.push_back(p[0]);
      gradation.y.push_back(p[1]);
    }
    gradations.series.push_back(gradation);
    timing.values[0].push_back(m.value("time_enter_valley_s"));
    timing.values[1].push_back(m.value("time_accumulation_complete_s"));
  }
  if (input.runs.empty()) return;
  const LabGeometry& geometry = input.runs.front().geometry;
  profiles.guides.push_back(
      {"valley", input.runs.front().metrics.profile.x, input.runs.front().metrics.profile.valley_z});
  const double half = geometry.crest_half_width();
  outlines.guides.push_back(
      {"valley", {-geometry.flume.chute_width / 2, geometry.flume.chute_width / 2}, {0.0, 0.0}});
  outlines.guides.push_back(
      {"opposite crest",
       {-geometry.flume.chute_centre_y, geometry.flume.valley_length - geometry.flume.chute_centre_y},
       {half - geometry.flume.outlet[0], half - geometry.flume.outlet[0]}});
  input.comparison_figures.push_back(
      draw_line_chart(outlines, (charts / "outlines").string(), 1000, 520, input.chart_dpi));
  input.comparison_figures.push_back(
      draw_line_chart(profiles, (charts / "profiles").string(), 1000, 460, input.chart_dpi));
  input.comparison_figures.push_back(
      draw_bar_chart(timing, (charts / "timing").string(), 1000, 420, input.chart_dpi));
  input.comparison_figures.push_back(
      draw_line_chart(gradations, (charts / "gradations").string(), 1000, 420, input.chart_dpi));
}

}  // namespace debrislab::report
