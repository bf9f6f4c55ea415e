// Reading a generic DEM scene from a TOML file (schema: scenes/README.md), the wall and particle formats a
// scene may import (STL meshes, LAMMPS "sphere" data files), and the frame counts `debrislab check` prints.
// The critical time step is the engine's (engine.hpp: critical_time_step, checked_time_step).
//
// Every function here throws debrislab::InputError on bad input, with a message of the form
//   scenes/x.toml:12: [[particle]] #3 key 'radius' = -0.01: expected a positive length in metres
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// Reads and validates the generic scene file at `path` (relative file references resolve against its
/// folder).
Scene read_scene_file(const std::string& path, const SceneOverrides& overrides = {});

/// Parses and validates scene text; `path_for_messages` names the file in errors and anchors relative paths.
Scene parse_scene(std::string_view text, const std::string& path_for_messages,
                  const SceneOverrides& overrides = {});

/// Reads an ASCII or binary STL file (the format is detected from the content) into triangles, scaled by
/// `scale` (e.g. 0.001 for a mesh in millimetres). Zero-area facets and non-finite coordinates are errors.
std::vector<Triangle> read_stl_file(const std::string& path, double scale = 1.0);

/// Reads the Atoms (and optional Velocities) section of a LAMMPS data file written with atom_style sphere
/// (LIGGGHTS: atom_style granular), columns `id type diameter density x y z`, SI units. Particles come out in
/// ascending id order, all in particle group `group`.
std::vector<ParticleSpec> read_lammps_data_file(const std::string& path, int group);

/// Number of regular frames (first and last included) and of high-speed frames a run writes.
struct FrameCounts {
  std::int64_t regular = 0;
  std::int64_t high_speed = 0;
};
FrameCounts count_frames(const Scene& scene);

}  // namespace debrislab::sim
