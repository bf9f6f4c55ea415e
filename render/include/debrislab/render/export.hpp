// One state of a run file in the formats other tools read, so that a run can go on in LIGGGHTS or LAMMPS or
// be analysed in any VTK tool: a LAMMPS data file, VTK PolyData, CSV, and the walls as STL.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace debrislab::render {

enum class ExportFormat {
  lammps,  ///< LAMMPS data file, atom_style sphere (LIGGGHTS: granular), units si: Atoms and Velocities
  vtp,     ///< VTK XML PolyData: one vertex a sphere, its radius, velocity, ... as point data
  csv,     ///< one row a sphere, a header row naming every column with its unit
};

/// "lammps", "vtp" or "csv"; nothing for another name.
std::optional<ExportFormat> parse_export_format(std::string_view name);

/// What export_state wrote.
struct ExportedState {
  double time = 0.0;          ///< the frame's time [s]
  std::string stream;         ///< the frame stream it came from: "regular" or "highspeed"
  std::size_t particles = 0;  ///< spheres written
  std::size_t left_out = 0;   ///< spheres the run had deleted as lost by then (not written)
};

/// Writes the frame of run file `run_path` at `time` as `format` to `output`. `time` must be a frame time of
/// either stream (within half a time step; the regular stream first); without one, the last frame of the
/// run. A time with no frame is an InputError naming the frames nearest to it. Particle ids are the run's
/// particle indices + 1, atom types its particle groups + 1.
ExportedState export_state(const std::string& run_path, std::optional<double> time, ExportFormat format,
                           const std::string& output);

/// Writes the walls present at `time` (without the boundary_* walls that only fence the domain, moving walls
/// where they are then) as binary STL, one file per facet group: `prefix`-GROUP.stl. Returns the paths.
std::vector<std::string> export_walls(const std::string& run_path, double time, const std::string& prefix);

}  // namespace debrislab::render
