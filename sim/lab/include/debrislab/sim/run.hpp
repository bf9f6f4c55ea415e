// Running a scene to a run file: the engine stepped to the end, frames written at the regular rate and in
// the high-speed window, the energy budget as a time series, and a checkpoint with every regular frame so
// that an interrupted run resumes and ends bitwise identical to an uninterrupted one.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// A phase of a run, as RunOptions::on_phase reports it when it starts.
struct RunPhase {
  /// "packing" (a lab run's packed fill growing, before release: stages with clocks of their own), "settling"
  /// (the fill, before release), "flow", or "resumed" (a flow resumed from its checkpoint; a lab run resumed
  /// before its release reports "packing" or "settling" again, from where it stopped)
  std::string_view name;
  double start_time = 0.0;      ///< [s] simulated time at its start (a resumed run's checkpoint)
  double end_time = 0.0;        ///< [s] simulated time at which it ends at the latest
  std::int64_t first_step = 0;  ///< the engine's step count at its start
};

struct RunOptions {
  std::string output_path;  ///< the run file (.h5); its XDMF sidecar is written beside it
  int thread_count = 1;     ///< recorded in the run file (the result does not depend on it)
  /// Called every `progress_interval_steps` steps with the engine (a packing stage's, the settling's or the
  /// flow's), for a progress display.
  std::function<void(const Engine&)> on_progress;
  std::int64_t progress_interval_steps = 200;
  /// Called when a phase starts (RunPhase).
  std::function<void(const RunPhase& phase)> on_phase;
  /// Least wall time between two checkpoints [s]; a checkpoint goes with a regular frame once this much
  /// time has passed since the last one (0: with every regular frame), and with the last frame.
  double checkpoint_interval_seconds = 30.0;
  /// When set and non-zero (a signal's number, stored by a signal handler), the run stops after the step
  /// under way: it writes a checkpoint and the sidecar, and throws Interrupted saying how to resume.
  const std::atomic<int>* stop_signal = nullptr;
  /// Extra numeric parameters and labels recorded in the run file (the lab geometry, for instance).
  std::map<std::string, double> parameters;
  std::map<std::string, std::string> labels;
};

struct RunSummary {
  std::int64_t steps = 0;  ///< steps taken by this call (fewer than the run's total after a resume)
  double wall_seconds = 0.0;
  double end_time = 0.0;
  std::uint64_t state_hash = 0;  ///< Engine::state_hash() at the end
  StageTimes stage_times;
  double output_seconds = 0.0;  ///< wall time spent writing frames, series and checkpoints
  EnergyBudget energy;
  double settle_time = 0.0;  ///< [s] simulated settling before release (lab runs)
  double settle_wall_seconds = 0.0;
  std::size_t lost_count = 0;  ///< particles deleted as lost over the whole run (Domain::lost)
  double lost_mass = 0.0;      ///< [kg] their mass
};

/// The columns of the run file's "lost" series: one row a particle deleted as lost, as it left the domain
/// (time, scene index, mass, radius, position, velocity, and the kinetic plus potential energy it took away:
/// the energy series' budget leaves it out, this column closes it).
const std::vector<std::string>& lost_columns();
/// Their units, one a column.
const std::vector<std::string>& lost_units();

/// Runs `scene` from its start to its duration, writing `options.output_path`.
RunSummary run_scene(const Scene& scene, const RunOptions& options);

/// Runs a lab scene: the flume and the bin's fill (flume.hpp), the fill settled with the gate closed and
/// local damping on (LabSettling; a phase of its own, before t = 0), released at t = 0 with the flow
/// parameters, and run until accumulation is complete (LabRest) or the duration is reached. Events:
/// release, front_at_outlet, accumulation_complete, end; the header carries flume_parameters() and the
/// settling (settle_time_s, settle_rms_speed, settle_wall_s, added at the release), the labels gradation and
/// title. The run file begins with the settling and holds its checkpoints (with the same wall-time spacing as
/// the flow's), so that a run stopped while its fill settles resumes there (resume_run) and ends bitwise as
/// the uninterrupted run.
RunSummary run_lab(const LabScene& lab, const RunOptions& options);

/// Continues the run file `path` (of a generic or a lab scene) from its last checkpoint to its end.
/// Frames written after the checkpoint are dropped and written again (all of them when a lab run's checkpoint
/// was written before its release).
RunSummary resume_run(const std::string& path, const RunOptions& options);

/// The columns of the run file's "energy" series, in order.
const std::vector<std::string>& energy_columns();
/// Their units, one a column.
const std::vector<std::string>& energy_units();

}  // namespace debrislab::sim
