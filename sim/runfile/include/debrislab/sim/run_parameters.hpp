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

/// What a parameter describes: the report groups its parameter tables by this, and pools runs by all but the
/// measured and report ones.
enum class ParameterTopic {
  flume,          ///< the chute
  valley,         ///< the V trench and the ground round it
  bin,            ///< the bin, its fill and its gate
  derived_point,  ///< points of the flume derived from the above (outlet, knee, top, bin corners)
  material,       ///< the test group, scale, density and friction
  rest,           ///< the rest criterion and the front's definition
  measured,       ///< what the run measured (settling, the release point): no part of its setup
  report,         ///< a setting of the report's metrics (the lab writes none)
};

struct ParameterMeaning {
  std::string_view unit;         ///< SI unit, "1" for a number without one
  std::string_view description;  ///< one line
  ParameterTopic topic = ParameterTopic::flume;
};

namespace detail {

struct NamedMeaning {
  std::string_view name;
  ParameterMeaning meaning;
};

inline constexpr std::array kParameters = {
    NamedMeaning{"valley_depth",
                 {"m", "depth of the V trench below the level ground", ParameterTopic::valley}},
    NamedMeaning{"bank_angle_deg",
                 {"deg", "inclination of both banks of the trench", ParameterTopic::valley}},
    NamedMeaning{"valley_length",
                 {"m", "length of the trench along y, between its end walls at y = 0 and here",
                  ParameterTopic::valley}},
    NamedMeaning{"crest_half_width",
                 {"m", "the crests of the trench lie at x = -/+ this", ParameterTopic::valley}},
    NamedMeaning{"ground_far_x",
                 {"m", "the level ground beyond the opposite crest reaches this x", ParameterTopic::valley}},
    NamedMeaning{"ground_near_x",
                 {"m", "the level ground beside the chute starts at this x", ParameterTopic::valley}},
    NamedMeaning{"chute_width", {"m", "width of the chute between its side walls", ParameterTopic::flume}},
    NamedMeaning{"chute_centre_y", {"m", "y of the chute's centre line", ParameterTopic::flume}},
    NamedMeaning{"slide_angle_deg", {"deg", "inclination of the sliding zone", ParameterTopic::flume}},
    NamedMeaning{"slide_length", {"m", "length of the sliding zone along its slope", ParameterTopic::flume}},
    NamedMeaning{"start_angle_deg", {"deg", "inclination of the start-up zone", ParameterTopic::flume}},
    NamedMeaning{"startup_length",
                 {"m", "length of the start-up zone along its slope", ParameterTopic::flume}},
    NamedMeaning{"side_wall_height",
                 {"m", "height of the chute's side walls, normal to the bed", ParameterTopic::flume}},
    NamedMeaning{
        "outlet_x",
        {"m", "x of the chute's outlet, its lower edge on the near crest", ParameterTopic::derived_point}},
    NamedMeaning{"outlet_z", {"m", "z of the chute's outlet", ParameterTopic::derived_point}},
    NamedMeaning{"knee_x",
                 {"m", "x of the slope break between the start-up and the sliding zone",
                  ParameterTopic::derived_point}},
    NamedMeaning{"knee_z", {"m", "z of the slope break", ParameterTopic::derived_point}},
    NamedMeaning{"top_x", {"m", "x of the start-up zone's upper end", ParameterTopic::derived_point}},
    NamedMeaning{"top_z", {"m", "z of the start-up zone's upper end", ParameterTopic::derived_point}},
    NamedMeaning{"bin_length", {"m", "the bin's length along the slope", ParameterTopic::bin}},
    NamedMeaning{"bin_width", {"m", "the bin's width across the chute", ParameterTopic::bin}},
    NamedMeaning{"bin_height", {"m", "the bin's height normal to the bed", ParameterTopic::bin}},
    NamedMeaning{"bin_column_height",
                 {"m", "the bin's walls and gate reach this far from the bed", ParameterTopic::bin}},
    NamedMeaning{"bin_volume", {"m^3", "length x width x height of the bin", ParameterTopic::bin}},
    NamedMeaning{"bin_packed_fraction",
                 {"1", "solid fraction under a packed fill's lid; 0 for a poured fill", ParameterTopic::bin}},
    NamedMeaning{"bin_lid_z", {"m", "z of the level lid that held a packed fill", ParameterTopic::bin}},
    NamedMeaning{
        "gate_lift_speed",
        {"m/s", "speed at which the gate was lifted at t = 0; 0: removed at once", ParameterTopic::bin}},
    NamedMeaning{"release_top_x",
                 {"m", "x of the fill's highest point at release", ParameterTopic::measured}},
    NamedMeaning{
        "release_top_z",
        {"m", "z of the fill's highest point (its top surface) at release", ParameterTopic::measured}},
    NamedMeaning{"test_group",
                 {"1", "test group of the paper's Table 1 (1-6; 0: none)", ParameterTopic::material}},
    NamedMeaning{"scale",
                 {"1", "every diameter of the gradation multiplied by this", ParameterTopic::material}},
    NamedMeaning{"density", {"kg/m^3", "density of the debris", ParameterTopic::material}},
    NamedMeaning{"friction_ball_ball",
                 {"1", "sliding friction coefficient between spheres", ParameterTopic::material}},
    NamedMeaning{"friction_ball_landslide",
                 {"1", "sliding friction coefficient on the bin, gate, chute and side walls",
                  ParameterTopic::material}},
    NamedMeaning{
        "friction_ball_valley",
        {"1", "sliding friction coefficient on the banks, end walls and ground", ParameterTopic::material}},
    NamedMeaning{"rolling_friction_ball_ball",
                 {"1", "rolling resistance coefficient between spheres", ParameterTopic::material}},
    NamedMeaning{"rolling_friction_ball_landslide",
                 {"1", "rolling resistance coefficient on the landslide walls", ParameterTopic::material}},
    NamedMeaning{"rolling_friction_ball_valley",
                 {"1", "rolling resistance coefficient on the valley walls", ParameterTopic::material}},
    NamedMeaning{
        "dashpot_mode",
        {"1", "PFC's dp_mode of the contacts: 0 full, 1 no tension, 2 no shear dashpot while sliding, 3 both",
         ParameterTopic::material}},
    NamedMeaning{
        "dashpot_mode_ball_landslide",
        {"1", "dp_mode of the ball-landslide contacts (the bin and the chute)", ParameterTopic::material}},
    NamedMeaning{
        "rest_energy_share",
        {"1", "accumulation is complete below this share of the peak kinetic energy", ParameterTopic::rest}},
    NamedMeaning{
        "front_mass_share",
        {"1", "the flow front is the x beyond which this share of the mass lies", ParameterTopic::rest}},
    NamedMeaning{"rest_check_interval",
                 {"s", "how often the rest criterion and the front were checked", ParameterTopic::rest}},
    NamedMeaning{
        "settle_time_s",
        {"s", "simulated time the fill took to settle in the bin before release", ParameterTopic::measured}},
    NamedMeaning{"settle_rms_speed",
                 {"m/s", "rms speed of the fill when it counted as settled", ParameterTopic::measured}},
    NamedMeaning{"settle_wall_s", {"s", "wall-clock time of the settling", ParameterTopic::measured}},
    NamedMeaning{
        "settle_largest_overlap",
        {"1", "largest overlap at release, over the smaller radius of its pair", ParameterTopic::measured}},
    NamedMeaning{"packing_time_s",
                 {"s", "simulated time of a packed fill's growth under its lid", ParameterTopic::measured}},
    NamedMeaning{"packing_wall_s",
                 {"s", "wall-clock time of a packed fill's growth", ParameterTopic::measured}},
    // Settings of the report's metrics (report/include/debrislab/report/lab_geometry.hpp): the lab does not
    // write them; a run file that carries one has the report use it instead of its default.
    NamedMeaning{"rest_speed",
                 {"m/s", "report: a sphere slower than this is at rest", ParameterTopic::report}},
    NamedMeaning{"fine_max_diameter",
                 {"m", "report: the fine class holds diameters up to this", ParameterTopic::report}},
    NamedMeaning{"coarse_min_diameter",
                 {"m", "report: the coarse class holds diameters from this", ParameterTopic::report}},
    NamedMeaning{"grid_cell", {"m", "report: cell of the deposit's thickness grid", ParameterTopic::report}},
    NamedMeaning{
        "profile_half_width",
        {"m", "report: half width of the band round the chute's centre line", ParameterTopic::report}},
    NamedMeaning{"profile_step",
                 {"m", "report: spacing of the profile's samples along x", ParameterTopic::report}},
    NamedMeaning{"lacey_cell",
                 {"m", "report: edge of the cubes of the Lacey mixing index", ParameterTopic::report}},
    NamedMeaning{"outline_alpha_radius",
                 {"m", "report: radius of the alpha shape of the plan outline", ParameterTopic::report}},
    NamedMeaning{
        "early_mass_share",
        {"1", "report: the early deposit holds this share of the final one", ParameterTopic::report}},
    // Format 1 stored the run's wall-clock time among the parameters; format 2 has it as an event.
    NamedMeaning{"wall_time_s",
                 {"s", "wall-clock seconds the run took (format 1)", ParameterTopic::measured}},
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
  if (detail::is_bin_corner(name))
    return ParameterMeaning{"m", "a corner of the bin (flume_geometry.hpp)", ParameterTopic::derived_point};
  return std::nullopt;
}

}  // namespace debrislab::runfile
