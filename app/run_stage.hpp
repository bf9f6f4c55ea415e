// The simulate stage as the subcommands share it: one scene file (generic or lab) to a run file, with a
// progress display on stderr and a summary on stdout.
#pragma once

#include <string>

#include "commands.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

/// Runs the planned (validated) scene file into the run file `output` on `threads` threads (0: OpenMP's
/// default) and prints the summary.
sim::RunSummary simulate_scene_file(const ScenePlan& plan, const std::string& output, int threads,
                                    const RunOutput& say = {});

/// Continues the run file `path` from its last checkpoint and prints the summary.
/// Warns on stderr of the parameters of a run file this version does not know (runfile::Reader); the stages
/// that read run files call it, so that such a parameter is never silently ignored.
void warn_unknown_parameters(const runfile::Reader& reader);

sim::RunSummary resume_run_file(const std::string& path, int threads, const RunOutput& say = {});

}  // namespace debrislab::app
