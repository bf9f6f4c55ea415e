#include "debrislab/report/lab_geometry.hpp"

#include <cmath>
#include <numbers>
#include <utility>

namespace debrislab::report {

namespace {
double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}
}  // namespace

double LabGeometry::bank_slope() const {
  return std::tan(radians(flume.bank_angle_deg));
}

double LabGeometry::surface_z(double x) const {
  if (std::abs(x) >= flume.crest_half_width) return flume.valley_depth;
  return std::abs(x) * bank_slope();
}

// Bin corner 5: bit 0 (the back, the start-up zone's upper end) and bit 2 (bin_height off the bed).
double LabGeometry::release_x() const {
  return std::isnan(release_top_x) ? flume.bin_corner[5][0] : release_top_x;
}

double LabGeometry::release_z() const {
  return std::isnan(release_top_z) ? flume.bin_corner[5][2] : release_top_z;
}

LabGeometry LabGeometry::with_flume(const sim::FlumeGeometry& flume) {
  LabGeometry geometry;
  geometry.flume = flume;
  return geometry;
}

LabGeometry LabGeometry::from_parameters(const std::map<std::string, double>& parameters,
                                         const std::string& source) {
  LabGeometry geometry = with_flume(sim::FlumeGeometry::from_parameters(parameters, source));
  const std::map<std::string, double*> fields = {
      {"release_top_x", &geometry.release_top_x},
      {"release_top_z", &geometry.release_top_z},
      {"rest_speed", &geometry.rest_speed},
      {"fine_max_diameter", &geometry.fine_max_diameter},
      {"coarse_min_diameter", &geometry.coarse_min_diameter},
      {"rest_energy_share", &geometry.rest_energy_share},
      {"front_mass_share", &geometry.front_mass_share},
      {"grid_cell", &geometry.grid_cell},
      {"profile_half_width", &geometry.profile_half_width},
      {"profile_step", &geometry.profile_step},
      {"lacey_cell", &geometry.lacey_cell},
      {"outline_alpha_radius", &geometry.outline_alpha_radius},
      {"early_mass_share", &geometry.early_mass_share},
      {"rest_check_interval", &geometry.rest_check_interval},
  };
  for (const auto& [key, value] : parameters) {
    if (const auto field = fields.find(key); field != fields.end()) *field->second = value;
  }
  if (const auto count = parameters.find("lacey_min_particles"); count != parameters.end()) {
    geometry.lacey_min_particles = static_cast<int>(count->second);
  }
  // A scaled scene multiplies every diameter: the size classes follow, and so do the lengths measured in
  // grains (the outline's alpha radius must span the largest sphere, a Lacey cube hold a few of them).
  if (const auto scale = parameters.find("scale"); scale != parameters.end() && scale->second > 0.0) {
    for (const auto& [key, field] : {std::pair{"fine_max_diameter", &geometry.fine_max_diameter},
                                     std::pair{"coarse_min_diameter", &geometry.coarse_min_diameter},
                                     std::pair{"outline_alpha_radius", &geometry.outline_alpha_radius},
                                     std::pair{"lacey_cell", &geometry.lacey_cell}}) {
      if (!parameters.contains(key)) *field *= scale->second;
    }
  }
  return geometry;
}

}  // namespace debrislab::report
