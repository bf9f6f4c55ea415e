// The subcommands of the debrislab command line. Each add_* registers one subcommand on the parent.
#pragma once

#include <CLI/CLI.hpp>

namespace debrislab::app {

/// Options shared by every subcommand.
struct GlobalOptions {
  int threads = 0;  ///< 0: OpenMP's default
};

void add_check_command(CLI::App& parent, const GlobalOptions& global);
void add_simulate_command(CLI::App& parent, const GlobalOptions& global);
void add_render_command(CLI::App& parent, const GlobalOptions& global);
void add_report_command(CLI::App& parent, const GlobalOptions& global);
void add_lab_command(CLI::App& parent, const GlobalOptions& global);
void add_demo_command(CLI::App& parent, const GlobalOptions& global);

}  // namespace debrislab::app
