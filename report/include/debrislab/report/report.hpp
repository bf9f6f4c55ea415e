// The experiment report for a set of runs: provenance, one section per group (parameters, figures, the
// high-speed sequence, metrics), the comparison across groups, the claims table; written as an HTML folder,
// a PDF, metrics.json and metrics.csv in one directory.
//
// Figures plug in as files. collect_figures() is the hook for the renderer: it picks up
//   <figures>/<run>/*.png             the run's figures, in file-name order (caption from the file name)
//   <figures>/<run>/highspeed/*.png   the high-speed frames, played as an animation
//   <figures>/<run>/deposit.gltf      the final deposit as a 3-D model
//   <figures>/*.png                   figures across groups (overlaid outlines, profiles, timing bars,
//   gradations)
// with an optional <name>.pdf or <name>.svg beside a PNG linked as its vector version.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "debrislab/report/claims.hpp"
#include "debrislab/report/document.hpp"
#include "debrislab/report/metrics.hpp"

namespace debrislab::report {

/// Where a run came from (the run file's header) and what it cost.
struct RunProvenance {
  std::string run_path;
  std::string code_version;
  /// The other versions that continued the run, "<version> at t = <time> s" each, joined by "; " (the
  /// run file's label resumed_by); "" when the version that started it wrote all of it.
  std::string resumed_by;
  std::string scene_path;
  std::string scene_hash;
  /// The files its scene read besides its text, a line "<SHA-256>  <path>" each (runfile::Header::
  /// input_files); nullopt for a run file that did not record them.
  std::optional<std::string> input_files;
  std::uint64_t seed = 0;
  int thread_count = 0;
  double time_step = 0.0;       ///< s
  double simulated_time = 0.0;  ///< s, time of the last frame
  double wall_time = -1.0;      ///< s, from the run's "wall_time_s" parameter or event; < 0 if unknown
  /// Why the run is not complete, "" when it is: it failed (event "failed") or it stopped before its end
  /// (no event "end": killed, or still running). Its metrics are then those of its last frame.
  std::string incomplete;
  /// Why a finished lab run's last frame may not be its final deposit, "" when it is: the run reached its
  /// duration before the debris came to rest (no event "accumulation_complete").
  std::string not_at_rest;
  /// Particles the run deleted as they left the domain (its series "lost"); the metrics leave them out.
  std::size_t lost_count = 0;
  double lost_mass = 0.0;   ///< kg
  double total_mass = 0.0;  ///< kg, of every particle the run started with
};

/// The figures of one run, as files (see collect_figures).
struct RunFigures {
  std::vector<Figure> figures;
  std::vector<std::string> highspeed_frames;
  std::string highspeed_animation;     ///< the renderer's animated PNG of the frames ("" when there is none)
  std::optional<Model> deposit_model;  ///< the renderer's glTF of the final deposit (deposit.gltf)
};

/// One run in the report.
struct RunReport {
  RunProvenance provenance;
  GroupMetrics identity;  ///< label, group number, start-up angle, gradation (values filled from metrics)
  std::map<std::string, double> parameters;
  LabGeometry geometry;  ///< the flume and the metrics' thresholds the run was measured with
  std::map<std::string, std::string> labels;
  RunMetrics metrics;
  RunFigures figures;
};

/// The resolution of a chart's PNG at one pixel a point (charts.hpp).
inline constexpr double kScreenDpi = 96.0;

struct ReportInput {
  std::string title = "debrislab experiment report";
  std::vector<RunReport> runs;
  std::vector<Figure> comparison_figures;
  /// Per claim id: the charts of its part of "Where the lab and the paper differ" (add_claim_charts).
  std::map<std::string, std::vector<Figure>> claim_figures;
  double chart_dpi = kScreenDpi;  ///< resolution of the charts' PNGs (their SVGs and the PDF's are vector)
};

/// The paths written by write_report.
struct ReportFiles {
  std::string html_index;
  std::string pdf;
  int pdf_pages = 0;
  std::string metrics_json;
  std::string metrics_csv;
};

/// GroupMetrics of each run with every metric value, in run order.
std::vector<GroupMetrics> group_metrics(const ReportInput& input);

/// The figures found for run `run_name` under `figures_directory` (empty if none; see the file comment).
RunFigures collect_figures(const std::string& figures_directory, const std::string& run_name);
/// The figures across groups directly in `figures_directory`.
std::vector<Figure> collect_comparison_figures(const std::string& figures_directory);

/// The report as a document (shared by the HTML and PDF writers).
Document build_document(const ReportInput& input, const std::vector<ClaimResult>& claims);

/// metrics.json: every run's identity, provenance, metric values (null for NaN) with units, its profile,
/// outline and thickness grid, the metric definitions and the claims.
void write_metrics_json(const ReportInput& input, const std::vector<ClaimResult>& claims,
                        const std::string& path);
/// metrics.csv: one row per run and metric:
/// run,run_file,seed,group,start_angle_deg,gradation,metric,unit,value.
void write_metrics_csv(const ReportInput& input, const std::string& path);
/// A CSV field, quoted as RFC 4180 asks when it holds a comma, quote or line break.
std::string csv_field(const std::string& text);

/// Writes index.html (+ images/), report.pdf, metrics.json and metrics.csv into `directory`.
ReportFiles write_report(const ReportInput& input, const std::string& directory);

}  // namespace debrislab::report
