// Synthetic deposits whose metrics are known, for the report tests.
#pragma once

#include <cmath>
#include <functional>

#include "debrislab/report/metrics.hpp"
#include "debrislab/sim/flume.hpp"

namespace debrislab::report::testing {

/// The report's thresholds on the paper's flume, as the lab builds it (a default lab scene).
inline LabGeometry paper_geometry() {
  return LabGeometry::with_flume(sim::flume_geometry(sim::LabScene{}));
}

/// A lab run's parameters of the paper's flume, and `more`.
inline std::map<std::string, double> paper_parameters(std::map<std::string, double> more = {}) {
  std::map<std::string, double> p = sim::flume_parameters(sim::LabScene{});
  for (const auto& [key, value] : more) p[key] = value;
  return p;
}

/// A run with no particles yet, the paper's geometry, and everything at rest.
inline RunInput empty_run(const std::string& name = "synthetic") {
  RunInput run;
  run.geometry = paper_geometry();
  run.name = name;
  return run;
}

/// Adds one particle at rest at `position`.
inline void add_particle(RunInput& run, const Vec3& position, double radius, double density = 2650.0) {
  run.particles.radius.push_back(radius);
  run.particles.density.push_back(density);
  run.final.position.push_back(position);
  run.final.velocity.push_back({0.0, 0.0, 0.0});
}

/// Fills a cubic lattice (spacing `spacing`, centres at (k + 1/2) spacing) over the box [lo, hi] with
/// particles whose radius `radius_at(centre)` gives (a radius <= 0 leaves the site empty).
inline void fill_lattice(RunInput& run, const Vec3& lo, const Vec3& hi, double spacing,
                         const std::function<double(const Vec3&)>& radius_at) {
  auto first = [&](double bound) { return static_cast<long>(std::ceil(bound / spacing - 0.5)); };
  auto last = [&](double bound) { return static_cast<long>(std::floor(bound / spacing - 0.5)); };
  for (long i = first(lo[0]); i <= last(hi[0]); ++i) {
    for (long j = first(lo[1]); j <= last(hi[1]); ++j) {
      for (long k = first(lo[2]); k <= last(hi[2]); ++k) {
        const Vec3 centre{(i + 0.5) * spacing, (j + 0.5) * spacing, (k + 0.5) * spacing};
        const double radius = radius_at(centre);
        if (radius > 0.0) add_particle(run, centre, radius);
      }
    }
  }
}

}  // namespace debrislab::report::testing
