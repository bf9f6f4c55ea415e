// Synthetic, seeded inputs for the golden tests and the benchmark: the lab flume as triangles and
// particle sets that look like a bin fill, a flow and a deposit. Not physics: only plausible pictures
// whose every pixel is reproducible (own sampling code on std::mt19937_64: the standard distributions differ
// between library versions).
#pragma once

#include <cstdint>

#include "debrislab/render/scene.hpp"

namespace debrislab::render::synthetic {

/// The paper's flume: the lab's default geometry (sim::flume_geometry of a default lab scene).
FlumeGeometry paper_flume();

/// The flume of `layout`: valley banks, end walls and ground ("valley"); sliding and start-up zones,
/// side walls and bin ("landslide"); the bin's gate only when `with_gate`.
FacetSet lab_flume(const FlumeGeometry& layout, bool with_gate);

/// `count` spheres stacked in the bin, diameters log-uniform in [min_diameter, max_diameter] [m].
ParticleSet bin_fill(const FlumeGeometry& layout, int count, double min_diameter, double max_diameter,
                     std::uint64_t seed);

/// `count` spheres in a sheet on the chute between path distances `tail` and `front` [m] measured
/// down the slope from the top of the start-up zone (front > sliding + start length reaches the valley).
ParticleSet chute_flow(const FlumeGeometry& layout, int count, double tail, double front, double min_diameter,
                       double max_diameter, std::uint64_t seed, double time);

/// `count` spheres in a mound in the valley centred on the chute axis, coarse ones towards the
/// opposite bank (the paper's sorting), with its plan half-axes along X and Y.
ParticleSet valley_deposit(const FlumeGeometry& layout, int count, double min_diameter, double max_diameter,
                           std::uint64_t seed, double time);

}  // namespace debrislab::render::synthetic
