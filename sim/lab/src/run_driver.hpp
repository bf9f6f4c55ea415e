// The loop shared by generic and lab runs: step the engine, write the frames and series as they fall due,
// checkpoint, and let a watch record events and end the run early.
#pragma once

#include <optional>
#include <string>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim::detail {

/// Follows a run step by step. Its state travels in the checkpoint, so a resumed run watches on exactly
/// as the uninterrupted one would.
class RunWatch {
 public:
  virtual ~RunWatch() = default;
  /// Called once before the first step and after every step; records events through `writer`.
  virtual void observe(const Engine& engine, runfile::Writer& writer) = 0;
  /// True once the run should stop before the scene's duration.
  virtual bool finished() const = 0;
  virtual void save(runfile::Checkpoint& checkpoint) const = 0;
  virtual void load(const runfile::Checkpoint& checkpoint) = 0;
};

/// What the run file records of the files `scene` read besides its text (Header::input_files), with their
/// absolute paths. It reads them: call it as soon as the scene is built, before a lab's settling.
std::string input_record(const Scene& scene);

/// What the run file stores of a scene; `inputs` from input_record() when the scene was built.
runfile::Header run_header(const Scene& scene, double time_step, const RunOptions& options,
                           const std::string& inputs);
runfile::Particles particle_constants(const Scene& scene);
runfile::Facets facet_geometry(const Scene& scene);

/// Throws InputError, naming the run file `path`, when `scene`, rebuilt from the run's copy of its scene file
/// to resume it, is not the scene the run started from: other particles (count, radius, density) or walls
/// than the run file stores (a file the scene reads changed, or is not found from the current folder). With
/// the run's `recorded_inputs` (Header::input_files) the message names the file that changed.
void check_resumed_scene(const std::string& path, const Scene& scene, const runfile::Particles& particles,
                         const runfile::Facets& facets, const std::optional<std::string>& recorded_inputs);

/// Steps `engine` to the scene's duration (or until `watch` says so), writing into `writer`; closes it and
/// writes the XDMF sidecar, also when the run fails (RunError is rethrown after the event "failed").
/// `resumed_from`: the checkpoint a resumed run was restored from (null for a fresh run); a resumed run
/// reports the phase "resumed" (from the checkpoint's time and step) to `options.on_phase`.
RunSummary drive(const Scene& scene, Engine& engine, runfile::Writer& writer, const RunOptions& options,
                 const runfile::Checkpoint* resumed_from, RunWatch* watch);

}  // namespace debrislab::sim::detail
