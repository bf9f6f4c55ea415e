// The lab geometry the metrics need, as plain numbers (paper section 2.2 and docs/design.md "The lab scene").
//
// Coordinates as in the paper: X horizontal towards the opposite bank (the flow direction), Y along the
// valley axis, Z up, origin at the left end of the valley-bottom line. The valley is a V trench with its
// bottom line along Y at x = 0, z = 0, banks at 45 deg up to crests at x = -crest and x = +crest, cut into
// level ground at z = depth. The chute outlet is the near (landslide) crest edge.
#pragma once

#include <limits>
#include <map>
#include <string>

#include "debrislab/sim/flume_geometry.hpp"

namespace debrislab::report {

/// The lab's flume (the run file's contract, debrislab/sim/flume_geometry.hpp) and the thresholds of the
/// metrics (defaults: the report's, overridden by run file parameters of the same names).
struct LabGeometry {
  sim::FlumeGeometry flume;
  /// Top of the release (highest point of the debris at t = 0), as the lab run measured it. NaN: the top of
  /// the bin's back wall (bin corner 5).
  double release_top_x = kUnset;
  double release_top_z = kUnset;

  // Thresholds of the metrics.
  double rest_speed = 0.05;            ///< m/s, a particle slower than this is at rest
  double front_mass_share = 0.01;      ///< the flow front is the x beyond which this share of the mass lies
  double fine_max_diameter = 0.010;    ///< m, "fine" class: diameter at most this
  double coarse_min_diameter = 0.020;  ///< m, "coarse" class: diameter at least this
  double grid_cell = 0.02;             ///< m, cell of the thickness grid
  double profile_half_width = 0.05;    ///< m, half width of the band around the chute centre line
  double profile_step = 0.01;          ///< m, spacing of the profile samples along X
  double end_wall_band = 0.10;         ///< m, band along each end wall of end_wall_mass_share
  double lacey_cell = 0.04;            ///< m, edge of the cubes of the Lacey mixing index
  int lacey_min_particles = 10;        ///< cells with fewer particles are left out of the Lacey index
  double outline_alpha_radius = 0.04;  ///< m, radius of the alpha shape that draws the plan outline
  double rest_energy_share =
      0.01;  ///< accumulation is complete when kinetic energy falls below this share of its peak
  double early_mass_share = 0.10;  ///< the "early" deposit holds this share of the final valley mass
  /// s, how often the run looked for the end of accumulation (the run file's rest_check_interval; runs
  /// written without it looked every 5 ms)
  double rest_check_interval = 0.005;

  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

  /// Half width of the valley at the crests [m].
  double crest_half_width() const { return flume.crest_half_width; }
  /// Rise of a bank per metre across it: tan(bank angle).
  double bank_slope() const;
  /// Elevation of the valley surface (banks and the ground beyond) at horizontal position x [m].
  double surface_z(double x) const;
  /// Top of the release: the fields if set, else the top of the bin's back wall.
  double release_x() const;
  double release_z() const;

  /// The flume from a run's parameters (InputError naming `source` and the first key a lab run must have and
  /// this one lacks), and every threshold the parameters name; other parameters are the run's own.
  static LabGeometry from_parameters(const std::map<std::string, double>& parameters,
                                     const std::string& source);
  /// The report's thresholds on `flume`, with no run's parameters.
  static LabGeometry with_flume(const sim::FlumeGeometry& flume);
};

}  // namespace debrislab::report
