// Plain data the renderer draws: particles, wall facets and the lab layout that frames the views.
// Nothing here knows about VTK or the run file; run_input.hpp adapts a run file to these types.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "debrislab/sim/flume_geometry.hpp"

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

/// The lab flume's geometry (the run file's contract, debrislab/sim/flume_geometry.hpp) frames the views.
using sim::FlumeGeometry;

}  // namespace debrislab::render
