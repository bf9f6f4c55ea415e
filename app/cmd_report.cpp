// debrislab report: metrics from run files, the paper's claims checked, the report as HTML and PDF.
//
//   debrislab report RUN.h5... -o DIR [--figures FIGDIR] [--title TEXT] [--dpi N]
//
// Writes DIR/index.html (+ DIR/images/), DIR/report.pdf, DIR/metrics.json and DIR/metrics.csv. Figures are
// picked up from FIGDIR (default DIR/figures when it exists) as report::collect_figures describes:
// FIGDIR/<run file stem>/*.png, FIGDIR/<run file stem>/highspeed/*.png and FIGDIR/*.png across groups.
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "report_stage.hpp"

namespace debrislab::app {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> runs;
  std::string output;
  std::string figures;
  std::string title = "debrislab experiment report";
  bool allow_incomplete = false;
  bool json = false;
  double dpi = report::kScreenDpi;
};

void run_report(const ReportOptions& options, const GlobalOptions& global) {
  std::string figures = options.figures;
  if (figures.empty() && fs::is_directory(fs::path(options.output) / "figures")) {
    figures = (fs::path(options.output) / "figures").string();
  }
  if (!figures.empty() && !fs::is_directory(figures)) {
    throw InputError(
        fmt::format("--figures '{}': not a folder; expected the renderer's output folder", figures));
  }
  write_report_stage(options.runs, options.output,
                     {figures, options.title, options.allow_incomplete, options.dpi},
                     {global.quiet, options.json});
}

}  // namespace

void add_report_command(CLI::App& parent, const GlobalOptions& global) {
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
  command->add_flag("--allow-incomplete", options->allow_incomplete,
                    "report runs that failed or stopped before their end (refused otherwise), marked as "
                    "incomplete in every table and section");
  command
      ->add_option("--dpi", options->dpi,
                   "resolution of the charts' PNGs (default 96; their SVGs and the PDF's charts are vector)")
      ->check(CLI::Range(24.0, 1200.0));
  command->add_flag("--json", options->json,
                    "print where the report went and the claims' tally as one JSON object on stdout");
  command->callback([options, &global] { run_report(*options, global); });
}

}  // namespace debrislab::app
