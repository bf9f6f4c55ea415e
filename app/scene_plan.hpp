// What a scene would run, worked out before running it: `debrislab check` prints it, `simulate` and `lab`
// validate with it. Both scene kinds (generic DEM scenes and lab scenes) are handled.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace debrislab::app {

/// Particle-steps per second assumed for the run-time estimate, until the engine's speed is measured on
/// the flume (bench/): the order of the peer engines on 2 cores (../shared/peers/README.md: LIGGGHTS ran
/// the real flume workload at 1.7 M on 2 ranks, the settled hopper case at 9 M).
inline constexpr double assumed_particle_steps_per_second = 2.0e6;

struct ScenePlan {
  std::string path;
  bool is_lab = false;
  double particle_count = 0.0;   ///< exact for a generic scene, an estimate for a lab scene
  double critical_step = 0.0;    ///< [s]
  double critical_radius = 0.0;  ///< [m] radius of the sphere that sets the critical step
  double time_step = 0.0;        ///< [s] the step the run uses
  bool time_step_automatic = false;
  double safety_factor = 0.0;
  double duration = 0.0;  ///< [s]
  std::int64_t steps = 0;
  std::int64_t regular_frames = 0;
  std::int64_t high_speed_frames = 0;
  double estimated_run_seconds = 0.0;
  /// Labelled lines in print order ("particles", "2 in group grain").
  std::vector<std::pair<std::string, std::string>> lines;
};

/// Reads, validates and plans the scene at `path`. Throws InputError for bad input, including a time step
/// above the safety factor times the critical step.
ScenePlan plan_scene_file(const std::string& path);

/// The plan as aligned "label  value" lines.
std::string format_plan(const ScenePlan& plan);

}  // namespace debrislab::app
