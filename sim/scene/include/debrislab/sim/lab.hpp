// The lab scene: the paper's chute experiment described by its parameters (a scene file with a top-level
// [lab] table, schema in scenes/README.md) rather than by explicit particles and walls. Defaults are the
// paper's (Zhang et al., sections 2.2 and 4.1, Tables 1-3; docs/design.md "The lab scene"). SI units, angles
// in degrees where the name says so. The flume geometry and the bin fill are built from this by the lab
// builder.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/sim/gradation_name.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// How the bin's fill is placed before it settles (LabScene::fill).
enum class BinFill { poured, packed };

/// Particle counts the paper reports for a full bin (section 4.1): 127,000 fine, 44,000 even, 15,000 coarse.
double paper_particle_count(Gradation gradation);

/// Smallest and largest diameter of every gradation at scale 1 (paper section 2.1: 4 mm to 60 mm).
inline constexpr double gradation_min_diameter = 0.004;
inline constexpr double gradation_max_diameter = 0.060;
/// The bin fill keeps this share of the smallest radius clear between spheres and to the walls
/// (place_in_bin).
inline constexpr double fill_clearance = 0.01;

/// Friction coefficients of one gradation (paper Table 3), or the rolling-resistance coefficients.
struct LabFrictionTable {
  double ball_ball = 0.0;
  double ball_landslide =
      0.0;  ///< against the "landslide" facets: bin, gate, start-up and sliding zones, side walls
  double ball_valley = 0.0;  ///< against the "valley" facets: both banks, end walls, ground
};

/// Table 3 of the paper.
LabFrictionTable paper_friction(Gradation gradation);

/// The rolling-resistance coefficients the paper does not give. The even gradation's, 0.2 for every contact
/// class, are calibrated on test group 2 against the paper's timeline and deposit; the other gradations'
/// are scaled from them as Table 3 scales each class's friction (coarse 0.35/0.40, 0.12/0.15, 0.08/0.10 of
/// the even material's, fine 0.45/0.40, 0.18/0.15, 0.12/0.10): rolling resistance stands for the grains'
/// shape and roughness, which Table 3 grades by material (scenes/CALIBRATION.md).
LabFrictionTable calibrated_rolling_friction(Gradation gradation);

/// The dashpot mode of a lab scene's contacts: PFC's default dp_mode 0 (the paper gives Table 2's damping
/// ratios and no mode). It decides the deposit more than any coefficient: only with the shear dashpot acting
/// while a contact slides does the deposit stay in the valley's middle (scenes/CALIBRATION.md).
inline constexpr DashpotMode lab_dashpot_mode = DashpotMode::full;

/// Settling of the bin's fill before release: a phase of its own, with the gate closed and PFC local
/// damping on, before the paper's time axis starts. Its time does not count in the run's duration.
struct LabSettling {
  double local_damping = 0.5;  ///< PFC local damping coefficient while settling
  /// [m/s] the fill is settled once its rms speed sqrt(2 KE / M) (kinetic energy per unit mass) has stayed
  /// below this for hold_time
  double rms_speed = 0.01;
  double hold_time = 0.05;  ///< [s]
  double max_time = 5.0;    ///< [s] of settling; a fill still moving then stops the run with an error
};

/// When the run ends before its duration: accumulation is complete once the kinetic energy has stayed below
/// energy_share of its peak (after release) for hold_time; the run stops at the end of that interval and the
/// event accumulation_complete is the time the energy first fell below.
struct LabRest {
  double energy_share = 0.01;
  double hold_time = 0.25;  ///< [s]
  /// The flow front is the x beyond which this share of the mass lies (a lone particle ahead is not the
  /// front); the event front_at_outlet is the first step at which the front is past the chute outlet.
  double front_mass_share = 0.01;
};

struct LabScene {
  std::string source_path;  ///< the scene file, for messages and provenance
  std::string source_text;  ///< its full text, stored in the run file

  std::string title;   ///< free text for figures and the report
  int test_group = 0;  ///< the paper's Table 1 group (1-6), 0 for none

  // Flume (paper section 2.2)
  double start_angle_deg = 60.0;  ///< start-up zone inclination (Table 1: 60 or 50)
  double slide_angle_deg = 40.0;  ///< sliding zone inclination
  double startup_length = 0.6;    ///< along the slope [m]
  double slide_length = 2.0;      ///< along the slope [m]
  double chute_width = 0.5;       ///< between the side walls [m]
  double side_wall_height = 0.3;  ///< plexiglass side walls, normal to the bed [m]; not given by the paper

  // Valley (a 90 deg V trench cut into level ground)
  double valley_depth = 0.32;        ///< [m]
  double valley_length = 2.5;        ///< along Y, closed by end walls [m]
  double bank_angle_deg = 45.0;      ///< both banks
  double ground_far_x = 2.0;         ///< level ground beyond the opposite crest reaches this x [m]
  double ground_near_x = -1.0;       ///< level ground beside the chute on the near side starts at this x [m]
  double ground_fence_height = 3.0;  ///< fence round the ground (valley ends, far and near x), above it [m]

  // Debris bin on the start-up zone, closed downslope by a gate removed at t = 0
  double bin_length = 0.5;      ///< along the slope [m]
  double bin_width = 0.4;       ///< across the chute [m]
  double bin_height = 0.3;      ///< normal to the bed [m]
  double fill_fraction = 0.65;  ///< solid volume / bin volume (paper section 4.1)
  /// How the fill gets into the bin before it settles (bench/README.md, "Settling"): `poured` places the
  /// spheres loosely in the bin's column and lets them fall into the bin; `packed` places them in the part
  /// of the column below a level lid that holds them at packed_fraction, grows them there frictionless from
  /// smaller radii to their own, and removes the lid with the gate at t = 0.
  BinFill fill = BinFill::poured;
  double packed_fraction = 0.6;  ///< solid fraction of the packed fill's region (fill = packed)
  /// [m/s] How the gate opens at t = 0: lifted along the bin's height (in its own plane) at this speed until
  /// its lower edge clears the fill column, then removed; 0 removes it at once. The paper does not say how
  /// fast its gate was lifted (scenes/CALIBRATION.md).
  double gate_lift_speed = 0.0;

  Gradation gradation = Gradation::even;
  double scale =
      1.0;  ///< multiplies every diameter: the count falls by scale^3, the time step grows by scale

  // Contact law (paper Table 2) and friction (Table 3 for the gradation unless overridden)
  double density = 2650.0;
  ContactParams material{
      .dashpot_mode =
          lab_dashpot_mode};  ///< modulus, stiffness ratio, damping, dashpot mode; friction fields unused
  /// The dashpot mode of the ball-landslide contacts (the bin, the chute's bed and side walls); that of
  /// `material` when unset ([lab.material] dashpot_mode_ball_landslide).
  std::optional<DashpotMode> landslide_dashpot_mode;
  LabFrictionTable friction;
  LabFrictionTable rolling_friction;

  // Run
  double duration = 3.0;   ///< longest simulated time after release [s]; the run may stop at rest
  double time_step = 0.0;  ///< [s]; 0: safety_factor times the critical step
  double safety_factor = 0.5;
  double neighbor_skin = 0.0;  ///< [m] Verlet skin of the neighbour list; 0: the smallest diameter. Speed
                               ///< only: results do not depend on it
  double output_interval =
      0.05;  ///< [s] between regular frames (covers the paper's 0.3, 0.5, 0.8, 1.0, 1.5, 2.0 s)
  HighSpeedWindow high_speed{0.0, 2.0, 179.0};  ///< the paper's 179 Hz camera over the flow
  LabSettling settle;
  LabRest rest;
  std::uint64_t seed = 0;
  /// A sphere thrown out of the set-up is deleted and counted (the laboratory floor under the set-up catches
  /// nearly all; a run need not die of one sphere). "stop" makes it an error instead.
  LostParticles lost = LostParticles::delete_;
};

/// True when `text` is TOML with a top-level [lab] table (false for text that is not TOML at all).
bool is_lab_scene(std::string_view text);

/// Parses and validates a lab scene; errors are InputError naming the file, line, key, value and expectation.
LabScene parse_lab_scene(std::string_view text, const std::string& path_for_messages,
                         const SceneOverrides& overrides = {});

/// Reads and validates the lab scene file at `path`.
LabScene read_lab_scene_file(const std::string& path, const SceneOverrides& overrides = {});

/// Half width of the V trench at the ground: its crests lie at x = -/+ valley_depth / tan(bank_angle_deg).
double crest_half_width(const LabScene& lab);

/// The lab's contact rules in terms of its groups: particle group 0 "debris", facet groups 0 "landslide"
/// and 1 "valley".
std::vector<ContactRule> lab_contact_rules(const LabScene& lab);

/// What a lab scene will amount to, computed before building it.
struct LabEstimate {
  double bin_volume = 0.0;       ///< [m^3]
  double solid_volume = 0.0;     ///< [m^3] fill_fraction * bin_volume
  double particle_count = 0.0;   ///< the paper's count for the gradation, scaled by volume and scale^-3
  double smallest_radius = 0.0;  ///< [m] 0.5 * 4 mm * scale
};

/// The estimate: count = paper count * (solid volume / the paper's 0.039 m^3) / scale^3.
LabEstimate estimate_lab_scene(const LabScene& lab);

/// A two-sphere scene with the lab's smallest spheres, one facet in each facet group and the lab's contact
/// rules: what the engine's critical_time_step needs to give the lab's critical step before the fill exists.
Scene lab_probe_scene(const LabScene& lab);

}  // namespace debrislab::sim
