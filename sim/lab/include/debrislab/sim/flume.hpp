// The lab flume as walls (docs/design.md "The lab scene", paper section 2.2) and the placement of the bin's
// fill.
//
// Paper coordinates: origin at the left end of the valley-bottom axis, X towards the opposite bank, Y along
// the valley, Z up. The sliding zone rises from the near crest (the chute outlet) towards -X, the start-up
// zone continues it at its own angle, and the bin sits at the upper end of the start-up zone. Every facet's
// normal (b - a) x (c - a) points to the side where the debris is. Walls that touch share their vertices
// exactly, so the engine sees one surface across their seams.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "debrislab/sim/flume_geometry.hpp"
#include "debrislab/sim/gradation.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// Solid fraction at which place_in_bin() fills the bin's column (random sequential placement, largest
/// first, stays well below its jamming limit there).
inline constexpr double placement_solid_fraction = 0.35;

/// The bin in its own frame: a point is origin + s * along + w * across + h * normal with s in
/// [0, length], w in [0, width], h >= 0. `origin` is the bed point at the gate's lower corner on the low-Y
/// side; `along` points up the start-up zone (from the gate to the back wall); `normal` is the bed normal.
struct BinFrame {
  Vec3 origin = Vec3::Zero();
  Vec3 along = Vec3::UnitX();
  Vec3 across = Vec3::UnitY();
  Vec3 normal = Vec3::UnitZ();
  double length = 0.0;         ///< along the slope [m]
  double width = 0.0;          ///< across [m]
  double height = 0.0;         ///< the bin proper, normal to the bed [m]
  double column_height = 0.0;  ///< the bin's walls and gate reach this far from the bed [m]
  /// A packed fill's lid (LabScene::fill): the column's top and the level z = lid_z [m] closing the fill's
  /// region from above; NaN for none.
  double lid_z = std::numeric_limits<double>::quiet_NaN();
};

/// The bin's frame. Its walls (back, two sides) and the gate are as high as column_height =
/// max(height, fill_fraction * height / placement_solid_fraction): the bin proper with the filling column
/// above it, in the same planes, so the fill can settle into the bin before the gate opens.
BinFrame bin_frame(const LabScene& lab);

/// The flume's walls, groups and contact rules (no particles): facet groups 0 "landslide" (bin, gate,
/// start-up and sliding zones, side walls) and 1 "valley" (banks, end walls, ground), particle group 0
/// "debris", the rules of lab_contact_rules(). The gate is the wall "bin_gate", removed at t = 0.
/// Run settings (time step, duration, output, seed) are copied from the lab scene.
Scene build_flume(const LabScene& lab);

/// The flume's geometry as the run file stores it (flume_geometry.hpp): the lab's numbers and the points
/// derived from them with the very bits of the walls' vertices.
FlumeGeometry flume_geometry(const LabScene& lab);

/// The run file's parameters of the flume: flume_geometry(lab).parameters(), and release_top_z (the bed at
/// the top of the start-up zone; a lab run replaces it with the settled fill's top), gate_lift_speed,
/// bin_volume, bin_packed_fraction (0 for a poured fill) and bin_lid_z (a packed fill's lid).
std::map<std::string, double> flume_parameters(const LabScene& lab);

/// Non-overlapping spheres for `diameters` [m] inside the bin's column (clear of its walls, the gate and
/// the bed, under the lid of a packed fill), placed largest first at random positions (random sequential
/// placement on a cell grid), spread over the height the fill needs at placement_solid_fraction. Size classes
/// are left at -1 for the caller. Deterministic for a seed. RunError when a sphere finds no free place.
std::vector<ParticleSpec> place_in_bin(const LabScene& lab, const std::vector<double>& diameters,
                                       std::uint64_t seed);

/// True when the bin-frame point `local` (along, across, normal) lies at least `margin` below a packed fill's
/// level lid (always true without one).
bool below_packed_lid(const BinFrame& bin, const Vec3& local, double margin = 0.0);

/// The diameter factor at which a packed fill is placed (cbrt(placement_solid_fraction / packed_fraction),
/// so the smaller spheres fill the lidded bin at placement_solid_fraction); 1 for a poured fill.
double packed_start_factor(const LabScene& lab);

/// The lab's bin fill: diameters from `curve` for fill_fraction of the bin volume at the lab's scale
/// (sample_diameters), placed by place_in_bin, each with its size class (the curve segment). One seed
/// drives both: the sampler gets `seed`, the placement `seed + 1`.
std::vector<ParticleSpec> fill_bin(const LabScene& lab, const GradationCurve& curve, std::uint64_t seed);

}  // namespace debrislab::sim
