// Plain data the renderer draws: particles, wall facets and the lab layout that frames the views.
// Nothing here knows about VTK or the run file; run_input.hpp adapts a run file to these types.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace debrislab::render {

/// A point or vector in the lab frame [m]: X towards the opposite bank, Y along the valley, Z up.
using Point3 = std::array<double, 3>;

/// The spheres of one instant.
struct ParticleSet {
  double time = 0.0;  ///< [s] since release
  std::vector<Point3> position;
  std::vector<double> radius;  ///< [m], one per position
};

/// Wall geometry as triangles, each in a named group ("landslide", "valley").
struct FacetSet {
  std::vector<std::array<Point3, 3>> triangles;
  std::vector<int> group;  ///< index into group_names, one per triangle
  std::vector<std::string> group_names;
};

/// The lab's dimensions (docs/design.md "The lab scene"), used to frame the views and to build test flumes.
/// Defaults are the paper's; run_input.hpp overrides them from the run file's parameters.
struct LabLayout {
  double valley_depth = 0.32;       ///< [m] the V trench, bottom line at x = 0, z = 0
  double crest_half_width = 0.32;   ///< [m] crests at x = -/+ this: depth / tan(bank angle), depth at 45 deg
  double valley_length = 2.5;       ///< [m] along Y, end walls at y = 0 and y = valley_length
  double ground_extent = 2.0;       ///< [m] level ground beyond the opposite bank, up to this x
  double chute_width = 0.5;         ///< [m] sliding and start-up zones, centred on chute_centre_y
  double chute_centre_y = 1.25;     ///< [m]
  double sliding_angle_deg = 40.0;  ///< the sliding zone, its lower edge (outlet) on the near crest
  double sliding_length = 2.0;      ///< [m] along the slope
  double start_angle_deg = 60.0;    ///< the start-up zone above the sliding zone
  double start_length = 0.6;        ///< [m] along the slope
  double bin_length = 0.5;          ///< [m] along the slope
  double bin_width = 0.4;           ///< [m]
  double bin_height = 0.3;          ///< [m] normal to the start-up zone
  double side_wall_height = 0.35;   ///< [m] plexiglass walls along the chute edges

  /// The chute outlet: the sliding zone's lower edge, on the near bank's crest.
  Point3 outlet() const { return {-crest_half_width, chute_centre_y, valley_depth}; }
  /// The kink between the sliding and start-up zones, on the chute centre line.
  Point3 slope_break() const;
  /// The upper end of the start-up zone, on the chute centre line.
  Point3 slope_top() const;
};

}  // namespace debrislab::render
