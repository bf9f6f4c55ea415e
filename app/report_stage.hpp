// The report stage as `report`, `lab` and `demo` share it: run files to the HTML and PDF report.
#pragma once

#include "commands.hpp"
#include "debrislab/report/report.hpp"

#include <string>
#include <vector>

namespace debrislab::app {

struct ReportSettings {
  std::string figures;  ///< the renderer's figures ("": none; layout in report::collect_figures)
  std::string title = "debrislab experiment report";
  /// A run that failed or stopped before its end is refused (RunError naming it) unless this is set; then
  /// the report marks it wherever it appears.
  bool allow_incomplete = false;
  double chart_dpi = report::kScreenDpi;  ///< resolution of the charts' PNGs
};

/// Reads `runs`, computes their metrics, checks the paper's claims and writes the report into `output`.
/// Prints where everything went.
void write_report_stage(const std::vector<std::string>& runs, const std::string& output,
                        const ReportSettings& settings, const RunOutput& say = {});

}  // namespace debrislab::app
