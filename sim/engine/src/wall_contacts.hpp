// Contacts of spheres with triangle walls: candidate facets near each sphere, and the choice of one
// consistent set of contacts when a sphere touches several facets at once.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "facet_geometry.hpp"

namespace debrislab::sim {

/// Facets bucketed in a uniform grid, for finding the facets within reach of a sphere.
class FacetGrid {
 public:
  /// `reach`: the largest sphere radius plus the skin; facets are bucketed with that margin. `sweep`, empty
  /// or one a facet: how far facet f moves in a straight line from where it is; it is bucketed along that
  /// path.
  FacetGrid(std::span<const Facet> facets, double reach, std::span<const Vec3> sweep = {});
  /// Candidate facets within `reach` of `p` (not yet filtered by distance), ascending, no duplicates.
  std::span<const std::int32_t> near(const Vec3& p) const;

 private:
  std::int64_t cell_key(const Vec3& p) const;
  double cell_size_ = 1.0;
  Vec3 lower_ = Vec3::Zero();
  std::int64_t nx_ = 1, ny_ = 1, nz_ = 1;
  std::vector<std::int32_t> cell_offset_;
  std::vector<std::int32_t> cell_facet_;
};

/// A touching facet of one sphere, before the choice of consistent contacts.
struct FacetTouch {
  std::int32_t candidate = 0;  ///< index into the sphere's candidate list
  std::int32_t facet = 0;
  Vec3 point;  ///< closest point on the facet
  Feature feature = Feature::face;
};

/// Chooses which touches become contacts, in place (the rejected ones are removed). Face contacts are
/// kept; an edge or vertex touch is dropped when it coincides with a kept contact's point or lies on or
/// behind the plane of a kept face contact (a seam between coplanar triangles, the crest between two
/// surfaces seen from the face side), so a sphere rolling over a seam feels one contact, not two.
/// `centre`, `radius` belong to the sphere; the result is ordered by feature, then candidate index.
void choose_contacts(std::vector<FacetTouch>& touches, const Vec3& centre, double radius);

}  // namespace debrislab::sim
