// Running a scene to a run file: the engine stepped to the end, frames written at the regular rate and in
// the high-speed window, the energy budget as a time series, and a checkpoint with every regular frame so
// that an interrupted run resumes and ends bitwise identical to an uninterrupted one.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

struct RunOptions {
  std::string output_path;  ///< the run file (.h5); its XDMF sidecar is written beside it
  int thread_count = 1;     ///< recorded in the run file (the result does not depend on it)
  /// Called every `progress_interval_steps` steps with the engine, for a progress display.
  std::function<void(const Engine&)> on_progress;
  std::int64_t progress_interval_steps = 200;
  /// Least wall time between two checkpoints [s]; a checkpoint goes with a regular frame once this much
  /// time has passed since the last one (0: with every regular frame), and with the last frame.
  double checkpoint_interval_seconds = 30.0;
  /// Extra numeric parameters and labels recorded in the run file (the lab geometry, for instance).
  std::map<std::string, double> parameters;
  std::map<std::string, std::string> labels;
};

struct RunSummary {
  std::int64_t steps = 0;         ///< steps taken by this call (fewer than the run's total after a resume)
  double wall_seconds = 0.0;
  double end_time = 0.0;
  std::uint64_t state_hash = 0;   ///< Engine::state_hash() at the end
  StageTimes stage_times;
  EnergyBudget energy;
};

/// Runs `scene` from its start to its duration, writing `options.output_path`.
RunSummary run_scene(const Scene& scene, const RunOptions& options);

/// Continues the run file `path` from its last checkpoint to the end of the scene stored in it.
/// Frames written after the checkpoint are dropped and written again.
RunSummary resume_run(const std::string& path, const RunOptions& options);

/// The columns of the run file's "energy" series, in order.
const std::vector<std::string>& energy_columns();

}  // namespace debrislab::sim
