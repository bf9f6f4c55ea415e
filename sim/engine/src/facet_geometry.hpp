// Triangles as walls: the closest point of a triangle to a sphere centre, and which feature it lies on.
#pragma once

#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// Where on a triangle the closest point lies: its interior, one of its edges, or one of its corners.
enum class Feature : int { face = 0, edge = 1, vertex = 2 };

struct ClosestPoint {
  Vec3 point;
  Feature feature = Feature::face;
};

/// A triangle prepared for repeated queries.
struct Facet {
  Vec3 a, b, c;
  Vec3 unit_normal;  ///< (b - a) x (c - a), normalised
  int group = 0;     ///< facet group (selects the contact parameters)
  int wall = 0;      ///< index of the wall it belongs to
  double removal_time = 0.0;
};

/// Prepares a triangle; the normal of a degenerate triangle is zero (such facets are rejected by the reader).
Facet make_facet(const Triangle& t, int group, int wall, double removal_time);

/// Closest point of the triangle to `p` (Ericson, "Real-Time Collision Detection", 2005, section 5.1.5,
/// Voronoi-region walk), with the feature it lies on.
ClosestPoint closest_point(const Facet& f, const Vec3& p);

}  // namespace debrislab::sim
