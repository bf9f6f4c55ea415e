// The 2-D figures, drawn with cairo as PNG (for the pages) and SVG (vector, linked from the HTML): the
// contour map of the thickness grid, overlaid profiles and outlines, timing bars, gradation curves, and the
// claims' metrics over the groups and seeds. They draw
// the metrics (metrics.hpp) and are the only chart code: `debrislab render` draws its maps and overlays with
// them too. The renderer's views of the particles sit beside them as files.
#pragma once

#include <string>
#include <vector>

#include "debrislab/report/document.hpp"
#include "debrislab/report/metrics.hpp"
#include "debrislab/report/report.hpp"

namespace debrislab::report {

/// One line of a chart; a NaN y breaks the line.
struct Series {
  std::string label;  ///< its legend entry; "" for none
  std::vector<double> x;
  std::vector<double> y;
  bool closed = false;             ///< draw as closed polygons split at NaN (outlines)
  std::vector<double> error = {};  ///< when given, one a point: a bar from y - error to y + error
  bool dots = false;               ///< small dots at the points instead of a line (single seeds)
  int colour = -1;                 ///< palette index; -1: the series' place in the chart
};

struct LineChart {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  std::vector<Series> guides;  ///< drawn thin and grey first (the valley surface, the chute outlet)
  bool log_x = false;
  bool equal_aspect = false;  ///< same scale on both axes (plan views and profiles)
  /// When given, x is a category axis: ticks at 0, 1, ... named by these instead of numbers.
  std::vector<std::string> x_categories = {};
};

struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;      ///< one group of bars each
  std::vector<std::string> series_labels;   ///< one bar of each group each
  std::vector<std::vector<double>> values;  ///< [series][category]; NaN: no bar
};

/// A chart is laid out in points of 1/96 inch, `width` x `height` of them; its PNG has `dpi` / kScreenDpi
/// pixels a point (report.hpp), its SVG (and the PDF's drawing of it) is vector at any resolution.

/// Writes `stem`.png and `stem`.svg; returns the figure (caption = title).
Figure draw_line_chart(const LineChart& chart, const std::string& stem, int width, int height,
                       double dpi = kScreenDpi);
Figure draw_bar_chart(const BarChart& chart, const std::string& stem, int width, int height,
                      double dpi = kScreenDpi);
/// The thickness grid in plan as the paper's Fig. 7a (flow upwards, the landslide bank at the bottom): a
/// colour map with contour lines at a round step in mm, each labelled where no other label is, the chute's
/// axis and outlet and the valley bottom marked, axes in metres at one scale. Throws InputError for a grid
/// whose size does not match its values.
Figure draw_thickness_map(const ThicknessGrid& grid, const LabGeometry& geometry, const std::string& title,
                          const std::string& stem, int width, int height, double dpi = kScreenDpi);

/// Metric `metric_id` of `groups` (pooled as check_claims reads them): the gradations along x, one colour a
/// start-up angle (set a little apart), each seed a small dot, the mean with a bar of one sample standard
/// deviation either side, the means of an angle joined. Groups without a gradation are left out.
Figure draw_group_spread_chart(const std::vector<GroupMetrics>& groups, const std::string& metric_id,
                               const std::string& title, const std::string& y_label, const std::string& stem,
                               int width, int height, double dpi = kScreenDpi);

/// Draws, for each claim that was tested and does not agree, a group spread chart of every metric its
/// comparisons read (ClaimResult::metric_ids) into `directory`/charts, as `input.claim_figures`.
void add_claim_charts(ReportInput& input, const std::vector<GroupMetrics>& groups,
                      const std::vector<ClaimResult>& claims, const std::string& directory);

/// Draws the report's charts into `directory` at `input.chart_dpi`: per run a thickness map and its
/// centre-line profile (added to the run's figures); across runs the overlaid outlines, overlaid profiles,
/// timing bars and gradation curves.
void add_report_charts(ReportInput& input, const std::string& directory);

}  // namespace debrislab::report
