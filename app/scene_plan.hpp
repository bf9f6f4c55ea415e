// What a scene would run, worked out before running it: `debrislab check` prints it, `simulate` and `lab`
// validate with it. Both scene kinds (generic DEM scenes and lab scenes) are handled.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "debrislab/sim/scene.hpp"

namespace debrislab::app {

/// Particle-steps per second assumed for the run-time estimate: what the engine did on one thread of a
/// shared 2-core machine (bench/README.md: 3.5 to 4.2 M on b2_44k; the full-scale group 2 lab run 4.5 to 6 M
/// while settling), rounded down.
inline constexpr double assumed_particle_steps_per_second = 4.0e6;

/// Simulated settling assumed for the estimate of a lab run [s] (measured: 1.1 to 2.1 s at demo scale).
inline constexpr double assumed_settling_seconds = 1.5;

struct ScenePlan {
  std::string path;
  sim::SceneOverrides overrides;  ///< --set KEY=VALUE, in order
  std::string text;               ///< the scene text after the overrides: what the run parses and records
  std::string run_name;           ///< the run's name in a lab or sweep folder; "" for the scene file's stem
  bool is_lab = false;
  std::string gradation_curve;  ///< lab scenes: the gradation curve file the fill is drawn from
  /// The files the scene reads besides its text (a lab's gradation curve; a generic scene's meshes and
  /// particle files), and their contents when planned: runfile::input_file_lines of them.
  std::vector<std::string> input_files;
  std::string input_record;
  double particle_count = 0.0;   ///< exact for a generic scene, an estimate for a lab scene
  double critical_step = 0.0;    ///< [s]
  double critical_radius = 0.0;  ///< [m] radius of the sphere that sets the critical step
  double time_step = 0.0;        ///< [s] the step the run uses
  bool time_step_automatic = false;
  double safety_factor = 0.0;
  double duration = 0.0;  ///< [s]
  std::int64_t steps = 0;
  std::int64_t settle_steps = 0;  ///< lab scenes: the assumed settling before release, in steps
  std::int64_t regular_frames = 0;
  std::int64_t high_speed_frames = 0;
  double estimated_run_seconds = 0.0;
  /// Labelled lines in print order ("particles", "2 in group grain").
  std::vector<std::pair<std::string, std::string>> lines;
};

/// The SHA-256 of what a run of `plan` depends on: its scene text and the contents of the files it reads, as
/// planned. A lab or sweep hands it to the process that runs the scene (simulate's --planned-scene-hash).
std::string plan_identity(const ScenePlan& plan);

/// Reads, validates and plans the scene at `path`. Throws InputError for bad input, including a time step
/// above the safety factor times the critical step.
ScenePlan plan_scene_file(const std::string& path, const sim::SceneOverrides& overrides = {});

/// The plan as aligned "label  value" lines.
std::string format_plan(const ScenePlan& plan);

}  // namespace debrislab::app
