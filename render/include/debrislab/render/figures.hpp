// Plain data for the maps and plots: thickness grids, plan outlines, side profiles, charts.
// The report's metrics fill these; the renderer draws them (renderer.hpp).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace debrislab::render {

/// A scalar field on a regular plan grid over the valley, e.g. the deposit thickness.
/// value(i, j) lies at x = x0 + i dx, y = y0 + j dy (lab frame, metres): for a cell-centred grid pass the
/// centre of cell (0, 0) as (x0, y0). Zero or NaN means no deposit.
struct ThicknessGrid {
  double x0 = 0.0;
  double y0 = 0.0;
  double dx = 0.0;  ///< [m] > 0
  double dy = 0.0;  ///< [m] > 0
  int nx = 0;       ///< values along X (at least 2)
  int ny = 0;       ///< values along Y (at least 2)
  std::vector<double>
      thickness;  ///< [m], nx * ny values, index i + nx * j; 0 or NaN where there is no deposit

  double value(int i, int j) const {
    return thickness[static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * j];
  }
};

/// A point in a plan or a profile [m].
using Point2 = std::array<double, 2>;

/// One named curve.
struct Curve {
  std::string name;
  std::vector<double> x;
  std::vector<double> y;
};

/// A line chart (gradation curves, plan outlines, side profiles).
struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool x_logarithmic = false;
  bool equal_axes = false;  ///< same metres per pixel on both axes (plans and profiles)
  std::vector<Curve> curves;
};

/// A grouped bar chart (timing bars, Fig. 5): one bar per series in each category.
struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;      ///< e.g. the three gradations
  std::vector<std::string> series_names;    ///< e.g. "entering valley", "accumulation complete"
  std::vector<std::vector<double>> values;  ///< values[series][category]
};

/// How a contour map is drawn.
struct ContourMapStyle {
  std::string title;
  double isoline_step = 0.02;  ///< [m] between labelled isolines
};

}  // namespace debrislab::render
