// The named parameters a run file may carry (/parameters), each with its unit and a one-line meaning: the
// lab's geometry (flume_geometry.hpp), its material and rest criterion, and what the settling measured. The
// writer stores the unit and the meaning beside every value and refuses a name that is not listed here, so a
// new parameter is described when it is added; a reader names the parameters of a file it does not know.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace debrislab::runfile {

struct ParameterMeaning {
  std::string_view unit;         ///< SI unit, "1" for a number without one
  std::string_view description;  ///< one line
};

namespace detail {

struct NamedMeaning {
  std::string_view name;
  ParameterMeaning meaning;
};

inline constexpr std::array kParameters = {
    NamedMeaning{"valley_depth", {"m", "depth of the V trench below the level ground"}},
    NamedMeaning{"bank_angle_deg", {"deg", "inclination of both banks of the trench"}},
    NamedMeaning{"valley_length",
                 {"m", "length of the trench along y, between its end walls at y = 0 and here"}},
    NamedMeaning{"crest_half_width", {"m", "the crests of the trench lie at x = -/+ this"}},
    NamedMeaning{"ground_far_x", {"m", "the level ground beyond the opposite crest reaches this x"}},
    NamedMeaning{"ground_near_x", {"m", "the level ground beside the chute starts at this x"}},
    NamedMeaning{"chute_width", {"m", "width of the chute between its side walls"}},
    NamedMeaning{"chute_centre_y", {"m", "y of the chute's centre line"}},
    NamedMeaning{"slide_angle_deg", {"deg", "inclination of the sliding zone"}},
    NamedMeaning{"slide_length", {"m", "length of the sliding zone along its slope"}},
    NamedMeaning{"start_angle_deg", {"deg", "inclination of the start-up zone"}},
    NamedMeaning{"startup_length", {"m", "length of the start-up zone along its slope"}},
    NamedMeaning{"side_wall_height", {"m", "height of the chute's side walls, normal to the bed"}},
    NamedMeaning{"outlet_x", {"m", "x of the chute's outlet, its lower edge on the near crest"}},
    NamedMeaning{"outlet_z", {"m", "z of the chute's outlet"}},
    NamedMeaning{"knee_x", {"m", "x of the slope break between the start-up and the sliding zone"}},
    NamedMeaning{"knee_z", {"m", "z of the slope break"}},
    NamedMeaning{"top_x", {"m", "x of the start-up zone's upper end"}},
    NamedMeaning{"top_z", {"m", "z of the start-up zone's upper end"}},
    NamedMeaning{"bin_length", {"m", "the bin's length along the slope"}},
    NamedMeaning{"bin_width", {"m", "the bin's width across the chute"}},
    NamedMeaning{"bin_height", {"m", "the bin's height normal to the bed"}},
    NamedMeaning{"bin_column_height", {"m", "the bin's walls and gate reach this far from the bed"}},
    NamedMeaning{"bin_volume", {"m^3", "length x width x height of the bin"}},
    NamedMeaning{"bin_packed_fraction",
                 {"1", "solid fraction under a packed fill's lid; 0 for a poured fill"}},
    NamedMeaning{"bin_lid_z", {"m", "z of the level lid that held a packed fill"}},
    NamedMeaning{"gate_lift_speed",
                 {"m/s", "speed at which the gate was lifted at t = 0; 0: removed at once"}},
    NamedMeaning{"release_top_x", {"m", "x of the fill's highest point at release"}},
    NamedMeaning{"release_top_z", {"m", "z of the fill's highest point (its top surface) at release"}},
    NamedMeaning{"test_group", {"1", "test group of the paper's Table 1 (1-6; 0: none)"}},
    NamedMeaning{"scale", {"1", "every diameter of the gradation multiplied by this"}},
    NamedMeaning{"density", {"kg/m^3", "density of the debris"}},
    NamedMeaning{"friction_ball_ball", {"1", "sliding friction coefficient between spheres"}},
    NamedMeaning{"friction_ball_landslide",
                 {"1", "sliding friction coefficient on the bin, gate, chute and side walls"}},
    NamedMeaning{"friction_ball_valley",
                 {"1", "sliding friction coefficient on the banks, end walls and ground"}},
    NamedMeaning{"rolling_friction_ball_ball", {"1", "rolling resistance coefficient between spheres"}},
    NamedMeaning{"rolling_friction_ball_landslide",
                 {"1", "rolling resistance coefficient on the landslide walls"}},
    NamedMeaning{"rolling_friction_ball_valley", {"1", "rolling resistance coefficient on the valley walls"}},
    NamedMeaning{"rest_energy_share",
                 {"1", "accumulation is complete below this share of the peak kinetic energy"}},
    NamedMeaning{"front_mass_share",
                 {"1", "the flow front is the x beyond which this share of the mass lies"}},
    NamedMeaning{"rest_check_interval", {"s", "how often the rest criterion and the front were checked"}},
    NamedMeaning{"settle_time_s", {"s", "simulated time the fill took to settle in the bin before release"}},
    NamedMeaning{"settle_rms_speed", {"m/s", "rms speed of the fill when it counted as settled"}},
    NamedMeaning{"settle_wall_s", {"s", "wall-clock time of the settling"}},
    NamedMeaning{"settle_largest_overlap",
                 {"1", "largest overlap at release, over the smaller radius of its pair"}},
    NamedMeaning{"packing_time_s", {"s", "simulated time of a packed fill's growth under its lid"}},
    NamedMeaning{"packing_wall_s", {"s", "wall-clock time of a packed fill's growth"}},
    // Settings of the report's metrics (report/include/debrislab/report/lab_geometry.hpp): the lab does not
    // write them; a run file that carries one has the report use it instead of its default.
    NamedMeaning{"rest_speed", {"m/s", "report: a sphere slower than this is at rest"}},
    NamedMeaning{"fine_max_diameter", {"m", "report: the fine class holds diameters up to this"}},
    NamedMeaning{"coarse_min_diameter", {"m", "report: the coarse class holds diameters from this"}},
    NamedMeaning{"grid_cell", {"m", "report: cell of the deposit's thickness grid"}},
    NamedMeaning{"profile_half_width", {"m", "report: half width of the band round the chute's centre line"}},
    NamedMeaning{"profile_step", {"m", "report: spacing of the profile's samples along x"}},
    NamedMeaning{"lacey_cell", {"m", "report: edge of the cubes of the Lacey mixing index"}},
    NamedMeaning{"outline_alpha_radius", {"m", "report: radius of the alpha shape of the plan outline"}},
    NamedMeaning{"early_mass_share", {"1", "report: the early deposit holds this share of the final one"}},
};

// "bin_corner_<0-7>_<x|y|z>": corner i of the bin (bit 0 along the slope, 0 at the gate; bit 1 across, 0 at
// low y; bit 2 normal to the bed, 0 on it).
inline bool is_bin_corner(std::string_view name) {
  constexpr std::string_view prefix = "bin_corner_";
  return name.size() == prefix.size() + 3 && name.starts_with(prefix) && name[prefix.size()] >= '0' &&
         name[prefix.size()] <= '7' && name[prefix.size() + 1] == '_' &&
         std::string_view("xyz").find(name.back()) != std::string_view::npos;
}

}  // namespace detail

/// The unit and meaning of parameter `name`, nothing for a name this version does not know.
inline std::optional<ParameterMeaning> parameter_meaning(std::string_view name) {
  for (const detail::NamedMeaning& entry : detail::kParameters) {
    if (entry.name == name) return entry.meaning;
  }
  if (detail::is_bin_corner(name)) return ParameterMeaning{"m", "a corner of the bin (flume_geometry.hpp)"};
  return std::nullopt;
}

}  // namespace debrislab::runfile
