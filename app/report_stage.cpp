#include "report_stage.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "debrislab/report/report.hpp"
#include "debrislab/report/run_input.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "run_stage.hpp"

namespace debrislab::app {

namespace fs = std::filesystem;

void write_report_stage(const std::vector<std::string>& runs, const std::string& output,
                        const ReportSettings& settings, const RunOutput& say) {
  const std::string& figures = settings.figures;
  const bool text = !say.quiet && !say.json;
  report::ReportInput input;
  input.title = settings.title;
  input.chart_dpi = settings.chart_dpi;
  std::vector<std::string> incomplete;
  for (const std::string& path : runs) {
    if (!fs::is_regular_file(path)) {
      throw InputError(
          fmt::format("run file '{}': not found; expected a run file written by debrislab simulate", path));
    }
    if (text) fmt::print("reading {}\n", path);
    const runfile::Reader reader(path);
    warn_unknown_parameters(reader);
    if (!reader.header().parameters.contains("outlet_x")) {
      throw InputError(fmt::format(
          "run file '{}' is a run of a generic scene ({}), not of a lab scene: the report's metrics and the "
          "paper's claims are defined for the lab's flume. Look at it with `debrislab render` or in ParaView "
          "({})",
          path, reader.header().scene_path, fs::path(path).replace_extension(".xdmf").string()));
    }
    report::RunReport run = report::read_run_report(reader, path);
    run.figures = report::collect_figures(figures, fs::path(path).stem().string());
    if (!run.provenance.incomplete.empty()) {
      incomplete.push_back(fmt::format("{}: {}", path, run.provenance.incomplete));
      fmt::print(stderr, "debrislab: warning: {}: {}\n", path, run.provenance.incomplete);
    }
    if (!run.provenance.not_at_rest.empty())
      fmt::print(stderr, "debrislab: warning: {}: {}\n", path, run.provenance.not_at_rest);
    input.runs.push_back(std::move(run));
  }
  if (!incomplete.empty() && !settings.allow_incomplete) {
    std::string list;
    for (const std::string& line : incomplete) list += "\n  " + line;
    throw RunError(fmt::format(
        "report: {} of {} run files are incomplete, and their last frames are not the deposits the claims "
        "are about:{}\nResume or simulate them again, or give --allow-incomplete to report them marked as "
        "incomplete",
        incomplete.size(), runs.size(), list));
  }
  // Group order, as the paper's tables; runs without a group number keep their command-line order at the end.
  std::stable_sort(input.runs.begin(), input.runs.end(),
                   [](const report::RunReport& a, const report::RunReport& b) {
                     const int ga = a.identity.group > 0 ? a.identity.group : 1 << 30;
                     const int gb = b.identity.group > 0 ? b.identity.group : 1 << 30;
                     return ga < gb;
                   });
  input.comparison_figures = report::collect_comparison_figures(figures);
  const report::ReportFiles files = report::write_report(input, output);

  std::map<report::Verdict, int> count;
  for (const auto& claim : report::check_claims(report::group_metrics(input))) ++count[claim.verdict];
  if (say.json) {
    const nlohmann::json j = {{"runs", input.runs.size()},
                              {"html", files.html_index},
                              {"pdf", files.pdf},
                              {"pdf_pages", files.pdf_pages},
                              {"metrics_json", files.metrics_json},
                              {"metrics_csv", files.metrics_csv},
                              {"figures", !figures.empty()},
                              {"claims",
                               {{"agree", count[report::Verdict::agrees]},
                                {"disagree", count[report::Verdict::disagrees]},
                                {"undecided", count[report::Verdict::undecided]},
                                {"not_tested", count[report::Verdict::not_tested]}}}};
    fmt::print("{}\n", j.dump());
    return;
  }
  if (!text) return;
  fmt::print("claims: {} agree, {} disagree, {} undecided, {} not tested\n", count[report::Verdict::agrees],
             count[report::Verdict::disagrees], count[report::Verdict::undecided],
             count[report::Verdict::not_tested]);
  if (figures.empty())
    fmt::print("no figures folder: the report holds tables and charts only (render first, or --figures)\n");
  fmt::print("report: {}\n        {} ({} pages)\nmetrics: {}\n         {}\n", files.html_index, files.pdf,
             files.pdf_pages, files.metrics_json, files.metrics_csv);
}

}  // namespace debrislab::app
