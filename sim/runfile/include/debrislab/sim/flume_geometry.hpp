// The lab flume's geometry as a run file stores it: one contract between the lab that builds the flume
// and writes these numbers (sim/lab/src/flume.cpp) and the renderer and the report that read them back.
// Readers take the derived points (outlet, knee, top of the start-up zone, bin corners) from here instead of
// deriving them again. Part of the run file's library, which is all the renderer and the report link.
//
// Lab frame (paper section 4.1): X towards the opposite bank, Y along the valley, Z up, origin at the left
// end of the valley's bottom line; metres and degrees as the names say.
#pragma once

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"

namespace debrislab::sim {

struct FlumeGeometry {
  using Point = std::array<double, 3>;

  // The valley: a V trench along Y (bottom line at x = 0, z = 0) cut into level ground at z = valley_depth.
  double valley_depth = 0.0;      ///< [m]
  double bank_angle_deg = 0.0;    ///< both banks
  double valley_length = 0.0;     ///< [m] end walls at y = 0 and y = valley_length
  double crest_half_width = 0.0;  ///< [m] crests at x = -/+ this
  double ground_far_x = 0.0;      ///< [m] level ground beyond the opposite crest reaches this x
  double ground_near_x = 0.0;     ///< [m] level ground on the near side starts at this x

  // The chute: the sliding zone from the outlet (the near crest) up to the knee, the start-up zone above it.
  double chute_width = 0.0;       ///< [m]
  double chute_centre_y = 0.0;    ///< [m]
  double slide_angle_deg = 0.0;   ///< the sliding zone
  double slide_length = 0.0;      ///< [m] along the slope
  double start_angle_deg = 0.0;   ///< the start-up zone
  double startup_length = 0.0;    ///< [m] along the slope
  double side_wall_height = 0.0;  ///< [m] normal to the bed
  Point outlet{}, knee{}, top{};  ///< on the chute's centre line: lower edge, slope break, upper end

  // The bin on the start-up zone's upper end.
  double bin_length = 0.0;         ///< [m] along the slope
  double bin_width = 0.0;          ///< [m]
  double bin_height = 0.0;         ///< [m] normal to the bed
  double bin_column_height = 0.0;  ///< [m] its walls and gate reach this far from the bed
  /// Corner i: bit 0 along the slope (0 at the gate), bit 1 across (0 at low y), bit 2 normal (0 on the bed,
  /// 1 at bin_height).
  std::array<Point, 8> bin_corner{};

  /// The run file's parameters of this geometry, by name.
  std::map<std::string, double> parameters() const {
    std::map<std::string, double> p;
    for (const auto& [key, field] : scalars()) p[key] = this->*field;
    for (const auto& [key, point] : points()) {
      const Point& value = this->*point;
      p[key + "_x"] = value[0];
      p[key + "_z"] = value[2];
    }
    for (int corner = 0; corner < 8; ++corner) {
      for (int axis = 0; axis < 3; ++axis) p[corner_key(corner, axis)] = bin_corner[corner][axis];
    }
    return p;
  }

  /// The geometry from a run file's parameters; InputError naming `source` and the first missing key (a run
  /// that is not a lab run has none of them). Keys outside this geometry are other parameters of the run.
  static FlumeGeometry from_parameters(const std::map<std::string, double>& parameters,
                                       const std::string& source) {
    FlumeGeometry g;
    const auto get = [&](const std::string& key) {
      const auto found = parameters.find(key);
      if (found == parameters.end()) {
        throw InputError(fmt::format(
            "{}: the run file has no lab geometry parameter '{}': expected a run of a lab scene (written "
            "by debrislab simulate or lab)",
            source, key));
      }
      return found->second;
    };
    for (const auto& [key, field] : scalars()) g.*field = get(key);
    for (const auto& [key, point] : points()) g.*point = {get(key + "_x"), g.chute_centre_y, get(key + "_z")};
    for (int corner = 0; corner < 8; ++corner) {
      for (int axis = 0; axis < 3; ++axis) g.bin_corner[corner][axis] = get(corner_key(corner, axis));
    }
    return g;
  }

 private:
  /// "bin_corner_<corner>_<x|y|z>".
  static std::string corner_key(int corner, int axis) {
    return fmt::format("bin_corner_{}_{}", corner, "xyz"[axis]);
  }
  static std::vector<std::pair<std::string, double FlumeGeometry::*>> scalars() {
    return {{"valley_depth", &FlumeGeometry::valley_depth},
            {"bank_angle_deg", &FlumeGeometry::bank_angle_deg},
            {"valley_length", &FlumeGeometry::valley_length},
            {"crest_half_width", &FlumeGeometry::crest_half_width},
            {"ground_far_x", &FlumeGeometry::ground_far_x},
            {"ground_near_x", &FlumeGeometry::ground_near_x},
            {"chute_width", &FlumeGeometry::chute_width},
            {"chute_centre_y", &FlumeGeometry::chute_centre_y},
            {"slide_angle_deg", &FlumeGeometry::slide_angle_deg},
            {"slide_length", &FlumeGeometry::slide_length},
            {"start_angle_deg", &FlumeGeometry::start_angle_deg},
            {"startup_length", &FlumeGeometry::startup_length},
            {"side_wall_height", &FlumeGeometry::side_wall_height},
            {"bin_length", &FlumeGeometry::bin_length},
            {"bin_width", &FlumeGeometry::bin_width},
            {"bin_height", &FlumeGeometry::bin_height},
            {"bin_column_height", &FlumeGeometry::bin_column_height}};
  }
  static std::vector<std::pair<std::string, Point FlumeGeometry::*>> points() {
    return {{"outlet", &FlumeGeometry::outlet}, {"knee", &FlumeGeometry::knee}, {"top", &FlumeGeometry::top}};
  }
};

}  // namespace debrislab::sim
