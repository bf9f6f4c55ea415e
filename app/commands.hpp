// The subcommands of the debrislab command line. Each add_* registers one subcommand on the parent.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace debrislab::app {

/// Options shared by every subcommand.
struct GlobalOptions {
  int threads = 0;     ///< 0: OpenMP's default
  bool quiet = false;  ///< --quiet: no progress and no summaries; errors and warnings still on stderr
};

/// What a stage says while it runs and when it ends.
struct RunOutput {
  bool quiet = false;  ///< no progress and no text summary
  bool json = false;   ///< the summary as one JSON object on stdout instead of text
};

/// The repeatable --set KEY=VALUE of the commands that read scenes (sim::SceneOverrides).
inline void add_set_option(CLI::App* command, std::vector<std::string>& overrides) {
  command
      ->add_option("--set", overrides,
                   "override a scene key by its TOML path, e.g. --set lab.flume.start_angle_deg=50 --set "
                   "lab.seed=3 (repeatable; checked as the file is; the run file records the result)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

void add_check_command(CLI::App& parent, const GlobalOptions& global);
void add_simulate_command(CLI::App& parent, const GlobalOptions& global);
void add_render_command(CLI::App& parent, const GlobalOptions& global);
void add_report_command(CLI::App& parent, const GlobalOptions& global);
void add_lab_command(CLI::App& parent, const GlobalOptions& global);
void add_demo_command(CLI::App& parent, const GlobalOptions& global);
void add_sweep_command(CLI::App& parent, const GlobalOptions& global);
void add_export_command(CLI::App& parent, const GlobalOptions& global);

}  // namespace debrislab::app

namespace debrislab::app {

/// ": did you mean 'X'?" for the name in `names` closest to `given` (edit distance at most a third of its
/// length, at least 2), "" when none is that close.
std::string did_you_mean(const std::string& given, const std::vector<std::string>& names);

}  // namespace debrislab::app
