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

namespace debrislab::report {

/// The lab geometry and the thresholds of the metrics. Defaults are the paper's; the command line fills it
/// from the run file's Header::parameters (keys as the field names).
struct LabGeometry {
  double valley_depth = 0.32;     ///< m, crest above the bottom line
  double bank_angle_deg = 45.0;   ///< deg, both banks
  double valley_length = 2.5;     ///< m, between the end walls at y = 0 and y = valley_length
  double outlet_x = -0.32;        ///< m, chute outlet edge (top of the landslide bank)
  double outlet_z = 0.32;         ///< m
  double chute_centre_y = 1.25;   ///< m, centre line of the sliding zone
  double chute_width = 0.5;       ///< m
  double slide_angle_deg = 40.0;  ///< deg
  double slide_length = 2.0;      ///< m, along the slope
  double start_angle_deg = 60.0;  ///< deg, start-up zone
  double startup_length = 0.6;    ///< m, along the slope
  double bin_height = 0.3;        ///< m, normal to the start-up zone
  /// Top of the release (highest point of the debris at t = 0). NaN: derived from the slopes above
  /// (top of the bin's back wall at the upper end of the start-up zone).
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

  /// Half width of the valley at the crests (m): depth / tan(bank angle).
  double crest_half_width() const;
  /// Rise of a bank per metre across it: tan(bank angle).
  double bank_slope() const;
  /// Elevation of the valley surface (banks and the ground beyond) at horizontal position x (m).
  double surface_z(double x) const;
  /// Top of the release: the fields if set, else the top of the bin's back wall derived from the slopes.
  double release_x() const;
  double release_z() const;

  /// The paper's geometry overridden by any field named in `parameters` (unknown keys are ignored;
  /// the report must keep working with run files from newer scenes).
  static LabGeometry from_parameters(const std::map<std::string, double>& parameters);
};

}  // namespace debrislab::report
