// The report's own plots, drawn with cairo as PNG (for the pages) and SVG (vector, linked from the HTML):
// the figures that need the metrics (contour map of the thickness grid, overlaid profiles and outlines,
// timing bars, gradation curves). The renderer's figures sit beside them as files.
#pragma once

#include <string>
#include <vector>

#include "debrislab/report/document.hpp"
#include "debrislab/report/metrics.hpp"
#include "debrislab/report/report.hpp"

namespace debrislab::report {

/// One line of a chart; a NaN y breaks the line.
struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  bool closed = false;             ///< draw as closed polygons split at NaN (outlines)
  std::vector<double> error = {};  ///< when given, one a point: a bar from y - error to y + error
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  std::vector<Series> guides;  ///< drawn thin and grey first (the valley surface, the chute outlet)
  bool log_x = false;
  bool equal_aspect = false;  ///< same scale on both axes (plan views and profiles)
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;      ///< one group of bars each
  std::vector<std::string> series_labels;   ///< one bar of each group each
  std::vector<std::vector<double>> values;  ///< [series][category]; NaN: no bar
};

/// Writes `stem`.png (width x height pixels) and `stem`.svg; returns the figure (caption = title).
Figure draw_line_chart(const LineChart& chart, const std::string& stem, int width, int height);
Figure draw_bar_chart(const BarChart& chart, const std::string& stem, int width, int height);
/// Thickness grid as a colour map with contour lines every `interval` m, the chute centre line marked.
Figure draw_thickness_map(const ThicknessGrid& grid, const LabGeometry& geometry, const std::string& title,
                          const std::string& stem, int width, int height);

/// Draws the report's charts into `directory`: per run a thickness map and its centre-line profile (added to
/// the run's figures); across runs the overlaid outlines, overlaid profiles, timing bars and gradation
/// curves.
void add_report_charts(ReportInput& input, const std::string& directory);

}  // namespace debrislab::report
