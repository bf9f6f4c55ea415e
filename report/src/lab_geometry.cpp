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

double LabGeometry::crest_half_width() const {
  return valley_depth / bank_slope();
}

double LabGeometry::bank_slope() const {
  return std::tan(radians(bank_angle_deg));
}

double LabGeometry::surface_z(double x) const {
  const double half = crest_half_width();
  if (std::abs(x) >= half) return valley_depth;
  return std::abs(x) * bank_slope();
}

// The chute rises from the outlet towards -X: the sliding zone, then the start-up zone; the bin's back wall
// stands normal to the start-up zone at its upper end, bin_height tall.
double LabGeometry::release_x() const {
  if (!std::isnan(release_top_x)) return release_top_x;
  const double start = radians(start_angle_deg);
  return outlet_x - slide_length * std::cos(radians(slide_angle_deg)) - startup_length * std::cos(start) +
         bin_height * std::sin(start);
}

double LabGeometry::release_z() const {
  if (!std::isnan(release_top_z)) return release_top_z;
  const double start = radians(start_angle_deg);
  return outlet_z + slide_length * std::sin(radians(slide_angle_deg)) + startup_length * std::sin(start) +
         bin_height * std::cos(start);
}

LabGeometry LabGeometry::from_parameters(const std::map<std::string, double>& parameters) {
  LabGeometry geometry;
  const std::map<std::string, double*> fields = {
      {"valley_depth", &geometry.valley_depth},
      {"bank_angle_deg", &geometry.bank_angle_deg},
      {"valley_length", &geometry.valley_length},
      {"outlet_x", &geometry.outlet_x},
      {"outlet_z", &geometry.outlet_z},
      {"chute_centre_y", &geometry.chute_centre_y},
      {"chute_width", &geometry.chute_width},
      {"slide_angle_deg", &geometry.slide_angle_deg},
      {"slide_length", &geometry.slide_length},
      {"start_angle_deg", &geometry.start_angle_deg},
      {"startup_length", &geometry.startup_length},
      {"bin_height", &geometry.bin_height},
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
  // The chute outlet is the near crest unless the run says otherwise.
  if (!parameters.contains("outlet_x")) geometry.outlet_x = -geometry.crest_half_width();
  if (!parameters.contains("outlet_z")) geometry.outlet_z = geometry.valley_depth;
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
