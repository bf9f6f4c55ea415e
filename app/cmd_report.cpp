// debrislab report: metrics from run files, the paper's claims checked, the report as HTML and PDF.
//
//   debrislab report RUN.h5... -o DIR [--figures FIGDIR] [--title TEXT]
//
// Writes DIR/index.html (+ DIR/images/), DIR/report.pdf, DIR/metrics.json and DIR/metrics.csv. Figures are
// picked up from FIGDIR (default DIR/figures when it exists) as report::collect_figures describes:
// FIGDIR/<run file stem>/*.png, FIGDIR/<run file stem>/highspeed/*.png and FIGDIR/*.png across groups.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/report/run_input.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::app {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> runs;
  std::string output;
  std::string figures;
  std::string title = "debrislab experiment report";
};

void run_report(const ReportOptions& options) {
  report::ReportInput input;
  input.title = options.title;
  std::string figures = options.figures;
  if (figures.empty() && fs::is_directory(fs::path(options.output) / "figures")) {
    figures = (fs::path(options.output) / "figures").string();
  }
  if (!figures.empty() && !fs::is_directory(figures)) {
    throw InputError(
        fmt::format("--figures '{}': not a folder; expected the renderer's output folder", figures));
  }
  for (const std::string& path : options.runs) {
    if (!fs::is_regular_file(path)) {
      throw InputError(
          fmt::format("run file '{}': not found; expected a run file written by debrislab simulate", path));
    }
    fmt::print("reading {}\n", path);
    const runfile::Reader reader(path);
    report::RunReport run = report::read_run_report(reader, path);
    run.figures = report::collect_figures(figures, fs::path(path).stem().string());
    input.runs.push_back(std::move(run));
  }
  // Group order, as the paper's tables; runs without a group number keep their command-line order at the end.
  std::stable_sort(input.runs.begin(), input.runs.end(),
                   [](const report::RunReport& a, const report::RunReport& b) {
                     const int ga = a.identity.group > 0 ? a.identity.group : 1 << 30;
                     const int gb = b.identity.group > 0 ? b.identity.group : 1 << 30;
                     return ga < gb;
                   });
  input.comparison_figures = report::collect_comparison_figures(figures);
  const report::ReportFiles files = report::write_report(input, options.output);

  int agrees = 0, disagrees = 0, untested = 0;
  for (const auto& claim : report::check_claims(report::group_metrics(input))) {
    (claim.verdict == report::Verdict::agrees      ? agrees
     : claim.verdict == report::Verdict::disagrees ? disagrees
                                                   : untested)++;
  }
  fmt::print("claims: {} agree, {} disagree, {} not tested\n", agrees, disagrees, untested);
  if (figures.empty())
    fmt::print("no figures folder: the report holds tables only (render first, or --figures)\n");
  fmt::print("report: {}\n        {} ({} pages)\nmetrics: {}\n         {}\n", files.html_index, files.pdf,
             files.pdf_pages, files.metrics_json, files.metrics_csv);
}

}  // namespace

void add_report_command(CLI::App& parent, const GlobalOptions& /*global*/) {
  CLI::App* command =
      parent.add_subcommand("report",
                            "Compute the deposit metrics of run files, check the paper's claims and write "
                            "the report (HTML, PDF, metrics.json, metrics.csv)");
  auto options = std::make_shared<ReportOptions>();
  command->add_option("runs", options->runs, "run files (.h5)")->required();
  command->add_option("-o,--output", options->output, "folder for the report")->required();
  command->add_option("--figures", options->figures,
                      "folder of rendered figures (default: <output>/figures if it exists)");
  command->add_option("--title", options->title, "title of the report");
  command->callback([options] { run_report(*options); });
}

}  // namespace debrislab::app
