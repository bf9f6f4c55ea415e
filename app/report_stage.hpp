// The report stage as `report`, `lab` and `demo` share it: run files to the HTML and PDF report.
#pragma once

#include "commands.hpp"

#include <string>
#include <vector>

namespace debrislab::app {

/// Reads `runs`, computes their metrics, checks the paper's claims and writes the report into `output`,
/// with the figures found under `figures` (empty: none; layout in report::collect_figures). Prints where
/// everything went. A run that failed or stopped before its end is refused (RunError naming it) unless
/// `allow_incomplete`; then the report marks it wherever it appears.
void write_report_stage(const std::vector<std::string>& runs, const std::string& output,
                        const std::string& figures, const std::string& title, bool allow_incomplete = false,
                        const RunOutput& say = {});

}  // namespace debrislab::app
