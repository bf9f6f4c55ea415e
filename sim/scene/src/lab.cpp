// The lab scene reader (schema: scenes/README.md, "Lab scenes").
#include "debrislab/sim/lab.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "scene_toml.hpp"

namespace debrislab::sim {

namespace {

using detail::NumberRule;
using detail::TableReader;
namespace rules = detail::rules;

constexpr NumberRule inclination{0.0, 90.0, false, false, "an inclination in degrees, in (0, 90)"};
constexpr NumberRule solid_fraction{0.0, 1.0, false, false, "a solid volume fraction in (0, 1)"};
constexpr NumberRule packed_solid_fraction{0.36, 0.74, true, true,
                                           "a solid fraction of a sphere packing in [0.36, 0.74]"};
constexpr NumberRule positive_speed{0.0, std::numeric_limits<double>::infinity(), false, false,
                                    "a speed in m/s, above 0"};
constexpr NumberRule gate_speed{0.0, 1.0e3, true, true,
                                "a lifting speed in m/s, 0 (the gate removed at once) or more"};
constexpr NumberRule energy_share{0.0, 1.0, false, false, "a share of the peak kinetic energy in (0, 1)"};
constexpr NumberRule mass_share{0.0, 1.0, false, false, "a share of the debris mass in (0, 1)"};

/// Paper Table 1: the start-up angle and gradation of test groups 1-6 (sliding zone 40 deg in all).
struct TestGroup {
  double start_angle_deg;
  Gradation gradation;
};
constexpr TestGroup paper_test_groups[6] = {
    {60.0, Gradation::fine}, {60.0, Gradation::even}, {60.0, Gradation::coarse},
    {50.0, Gradation::fine}, {50.0, Gradation::even}, {50.0, Gradation::coarse},
};

/// The paper's bin: 0.5 m x 0.4 m x 0.3 m filled to 65% solid volume (section 4.1).
constexpr double paper_solid_volume = 0.65 * 0.5 * 0.4 * 0.3;

std::optional<Gradation> gradation_from_name(std::string_view name) {
  if (name == "fine") return Gradation::fine;
  if (name == "even") return Gradation::even;
  if (name == "coarse") return Gradation::coarse;
  return std::nullopt;
}

void read_friction_table(std::optional<TableReader> table, LabFrictionTable& values) {
  if (!table) return;
  values.ball_ball = table->number_or("ball_ball", values.ball_ball, rules::friction);
  values.ball_landslide = table->number_or("ball_landslide", values.ball_landslide, rules::friction);
  values.ball_valley = table->number_or("ball_valley", values.ball_valley, rules::friction);
  table->reject_unknown_keys();
}

}  // namespace

double paper_particle_count(Gradation gradation) {
  switch (gradation) {
    case Gradation::fine:
      return 127000.0;
    case Gradation::even:
      return 44000.0;
    case Gradation::coarse:
      return 15000.0;
  }
  return 44000.0;
}

LabFrictionTable paper_friction(Gradation gradation) {
  switch (gradation) {
    case Gradation::fine:
      return {0.45, 0.18, 0.12};
    case Gradation::even:
      return {0.40, 0.15, 0.10};
    case Gradation::coarse:
      return {0.35, 0.12, 0.08};
  }
  return {0.40, 0.15, 0.10};
}

LabFrictionTable calibrated_rolling_friction(Gradation gradation) {
  switch (gradation) {
    case Gradation::fine:
      return {0.225, 0.24, 0.24};
    case Gradation::even:
      return {0.2, 0.2, 0.2};
    case Gradation::coarse:
      return {0.175, 0.16, 0.16};
  }
  return {0.2, 0.2, 0.2};
}

bool is_lab_scene(std::string_view text) {
  try {
    return toml::parse(text).contains("lab");
  } catch (const toml::parse_error&) {
    return false;
  }
}

LabScene parse_lab_scene(std::string_view text, const std::string& path_for_messages,
                         const SceneOverrides& overrides) {
  const std::string& path = path_for_messages;
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw InputError(
        fmt::format("{}:1: the scene file is empty: expected a [lab] table (see scenes/README.md)", path));
  }
  const toml::table root = detail::parse_toml(text, path, overrides);
  TableReader top(root, "top level", path);
  auto lab_table = top.table("lab");
  if (!lab_table) top.fail("missing table [lab]: not a lab scene");
  top.reject_unknown_keys();  // a lab scene is the [lab] table alone
  TableReader& lab = *lab_table;

  LabScene scene;
  scene.source_path = path;
  scene.source_text = detail::scene_text_after(text, path, overrides, root);
  scene.title = lab.string_or("title", "", "a title (a string)");
  scene.test_group =
      static_cast<int>(lab.integer_or("test_group", 0, 1, 6, "a test group of the paper's Table 1, 1..6"));
  if (scene.test_group > 0) {
    const TestGroup& group = paper_test_groups[scene.test_group - 1];
    scene.start_angle_deg = group.start_angle_deg;
    scene.gradation = group.gradation;
  }
  if (lab.has("gradation")) {
    const std::string name = lab.string("gradation", "\"fine\", \"even\" or \"coarse\"");
    const std::optional<Gradation> gradation = gradation_from_name(name);
    if (!gradation) lab.fail_value("gradation", "\"fine\", \"even\" or \"coarse\"");
    if (scene.test_group > 0 && *gradation != scene.gradation) {
      lab.fail_value("gradation",
                     fmt::format("\"{}\", the gradation of test_group = {} (paper Table 1), or no "
                                 "test_group",
                                 gradation_name(scene.gradation), scene.test_group));
    }
    scene.gradation = *gradation;
  }
  scene.scale = lab.number_or("scale", scene.scale, rules::positive_scale);
  scene.seed = static_cast<std::uint64_t>(lab.integer_or(
      "seed", 0, 0, std::numeric_limits<std::int64_t>::max(), "a seed, an integer zero or more"));
  scene.duration = lab.number_or("duration", scene.duration, rules::positive_time);
  scene.time_step = lab.number_or("time_step", 0.0, rules::positive_time);
  scene.safety_factor = lab.number_or("safety_factor", scene.safety_factor, rules::safety_factor);
  scene.neighbor_skin = lab.number_or("neighbor_skin", scene.neighbor_skin, rules::non_negative_length);
  scene.lost = read_lost_particles(lab, "lost", scene.lost);

  if (auto flume = lab.table("flume")) {
    const bool start_given = flume->has("start_angle_deg");
    scene.start_angle_deg = flume->number_or("start_angle_deg", scene.start_angle_deg, inclination);
    if (start_given && scene.test_group > 0 &&
        scene.start_angle_deg != paper_test_groups[scene.test_group - 1].start_angle_deg) {
      flume->fail_value(
          "start_angle_deg",
          fmt::format("{}, the start-up angle of test_group = {} (paper Table 1), or no test_group",
                      paper_test_groups[scene.test_group - 1].start_angle_deg, scene.test_group));
    }
    scene.slide_angle_deg = flume->number_or("slide_angle_deg", scene.slide_angle_deg, inclination);
    scene.startup_length = flume->number_or("startup_length", scene.startup_length, rules::positive_length);
    scene.slide_length = flume->number_or("slide_length", scene.slide_length, rules::positive_length);
    scene.chute_width = flume->number_or("chute_width", scene.chute_width, rules::positive_length);
    scene.side_wall_height =
        flume->number_or("side_wall_height", scene.side_wall_height, rules::positive_length);
    if (scene.start_angle_deg < scene.slide_angle_deg) {
      if (start_given) {
        flume->fail_value(
            "start_angle_deg",
            fmt::format("a start-up angle no smaller than slide_angle_deg = {}", scene.slide_angle_deg));
      }
      flume->fail_value("slide_angle_deg",
                        fmt::format("a sliding angle no larger than the start-up angle, {} deg{}",
                                    scene.start_angle_deg, scene.test_group > 0 ? " (test_group)" : ""));
    }
    flume->reject_unknown_keys();
  }
  if (auto valley = lab.table("valley")) {
    scene.valley_depth = valley->number_or("depth", scene.valley_depth, rules::positive_length);
    scene.valley_length = valley->number_or("length", scene.valley_length, rules::positive_length);
    scene.bank_angle_deg = valley->number_or("bank_angle_deg", scene.bank_angle_deg, inclination);
    scene.ground_far_x = valley->number_or("ground_far_x", scene.ground_far_x, rules::any_number);
    scene.ground_near_x = valley->number_or("ground_near_x", scene.ground_near_x, rules::any_number);
    scene.ground_fence_height =
        valley->number_or("ground_fence_height", scene.ground_fence_height, rules::positive_length);
    // The crests of the V lie at x = -/+ depth / tan(bank angle); the ground must reach beyond them. The
    // error names the ground's key when the file gives it, else what moved the crest.
    const double crest_x = crest_half_width(scene);
    const auto ground_fails = [&](const char* key, double value, const std::string& expected) {
      if (valley->has(key)) valley->fail_value(key, expected);
      valley->fail_value(valley->has("depth") ? "depth" : "bank_angle_deg",
                         fmt::format("a crest inside the ground ({} = {} m): {}", key, value, expected));
    };
    if (!(scene.ground_far_x > crest_x)) {
      ground_fails("ground_far_x", scene.ground_far_x,
                   fmt::format("an x beyond the opposite crest at x = {:.4g} m", crest_x));
    }
    if (!(scene.ground_near_x < -crest_x)) {
      ground_fails("ground_near_x", scene.ground_near_x,
                   fmt::format("an x before the near crest at x = {:.4g} m", -crest_x));
    }
    valley->reject_unknown_keys();
  }
  std::optional<TableReader> bin = lab.table("bin");
  if (bin) {
    scene.bin_length = bin->number_or("length", scene.bin_length, rules::positive_length);
    scene.bin_width = bin->number_or("width", scene.bin_width, rules::positive_length);
    scene.bin_height = bin->number_or("height", scene.bin_height, rules::positive_length);
    scene.fill_fraction = bin->number_or("fill_fraction", scene.fill_fraction, solid_fraction);
    scene.gate_lift_speed = bin->number_or("gate_lift_speed", scene.gate_lift_speed, gate_speed);
    constexpr const char* fills =
        "\"poured\" (placed loosely above the bin, falls into it) or \"packed\" (placed in the bin under a "
        "lid and grown to size)";
    const std::string fill =
        bin->string_or("fill", scene.fill == BinFill::packed ? "packed" : "poured", fills);
    if (fill == "poured") {
      scene.fill = BinFill::poured;
    } else if (fill == "packed") {
      scene.fill = BinFill::packed;
    } else {
      bin->fail_value("fill", fills);
    }
    scene.packed_fraction = bin->number_or("packed_fraction", scene.packed_fraction, packed_solid_fraction);
    bin->reject_unknown_keys();
  }
  // A bin that does not fit the chute: the error names the bin's key when the file gives it.
  const bool bin_fits = scene.bin_length <= scene.startup_length && scene.bin_width <= scene.chute_width;
  if (bin && bin->has("length") && scene.bin_length > scene.startup_length) {
    bin->fail_value("length",
                    fmt::format("a bin no longer than the start-up zone ({} m)", scene.startup_length));
  }
  if (bin && bin->has("width") && scene.bin_width > scene.chute_width) {
    bin->fail_value("width", fmt::format("a bin no wider than the chute ({} m)", scene.chute_width));
  }
  if (!bin_fits) {
    lab.fail(
        fmt::format("the bin ({} m x {} m) does not fit the flume's start-up zone ({} m x {} m): "
                    "set [lab.bin] length and width",
                    scene.bin_length, scene.bin_width, scene.startup_length, scene.chute_width));
  }
  // The largest sphere with the fill's clearance round it (place_in_bin) must fit across the bin.
  const double largest_diameter = gradation_max_diameter * scene.scale;
  const double room = gradation_max_diameter + fill_clearance * gradation_min_diameter;  // at scale 1
  const double bin_side = std::min(scene.bin_length, scene.bin_width);
  if (room * scene.scale > bin_side) {
    const std::string fits = fmt::format(
        "the largest sphere ({:.3g} mm x scale = {:.3g} mm) to fit in the bin "
        "({} m x {} m)",
        gradation_max_diameter * 1e3, largest_diameter * 1e3, scene.bin_length, scene.bin_width);
    if (lab.has("scale")) {
      lab.fail_value("scale", fmt::format("a scale of at most {:.4g} for {}", bin_side / room, fits));
    }
    lab.fail(fmt::format("expected {}: set [lab.bin] length and width, or scale", fits));
  }
  if (auto material = lab.table("material")) {
    scene.density = material->number_or("density", scene.density, rules::density);
    ContactParams& params = scene.material;
    params.modulus = material->number_or("modulus", params.modulus, rules::modulus);
    params.stiffness_ratio =
        material->number_or("stiffness_ratio", params.stiffness_ratio, rules::positive_ratio);
    params.normal_damping =
        material->number_or("normal_damping", params.normal_damping, rules::damping_ratio);
    params.shear_damping = material->number_or("shear_damping", params.shear_damping, rules::damping_ratio);
    params.dashpot_mode = static_cast<DashpotMode>(material->integer_or(
        "dashpot_mode", static_cast<int>(params.dashpot_mode), 0, 3,
        "a dashpot mode 0..3 (0 full, 1 no tension, 2 no shear dashpot while sliding, 3 both)"));
    if (material->has("dashpot_mode_ball_landslide")) {
      scene.landslide_dashpot_mode = static_cast<DashpotMode>(material->integer_or(
          "dashpot_mode_ball_landslide", 0, 0, 3,
          "a dashpot mode 0..3 (0 full, 1 no tension, 2 no shear dashpot while sliding, 3 both)"));
    }
    material->reject_unknown_keys();
  }
  scene.friction = paper_friction(scene.gradation);
  read_friction_table(lab.table("friction"), scene.friction);
  scene.rolling_friction = calibrated_rolling_friction(scene.gradation);
  read_friction_table(lab.table("rolling_friction"), scene.rolling_friction);
  if (auto output = lab.table("output")) {
    scene.output_interval = output->number_or("interval", scene.output_interval, rules::non_negative_time);
    scene.high_speed.start =
        output->number_or("high_speed_start", scene.high_speed.start, rules::non_negative_time);
    scene.high_speed.end = output->number_or("high_speed_end", scene.high_speed.end, rules::positive_time);
    scene.high_speed.rate = output->number_or("high_speed_rate", scene.high_speed.rate, rules::positive_rate);
    if (!(scene.high_speed.end > scene.high_speed.start)) {
      output->fail_value("high_speed_end",
                         fmt::format("an end time after high_speed_start = {} s", scene.high_speed.start));
    }
    output->reject_unknown_keys();
  }
  if (auto settle = lab.table("settle")) {
    LabSettling& s = scene.settle;
    s.local_damping = settle->number_or("local_damping", s.local_damping, rules::local_damping);
    s.rms_speed = settle->number_or("rms_speed", s.rms_speed, positive_speed);
    s.hold_time = settle->number_or("hold_time", s.hold_time, rules::positive_time);
    s.max_time = settle->number_or("max_time", s.max_time, rules::positive_time);
    settle->reject_unknown_keys();
  }
  if (auto rest = lab.table("rest")) {
    scene.rest.energy_share = rest->number_or("energy_share", scene.rest.energy_share, energy_share);
    scene.rest.hold_time = rest->number_or("hold_time", scene.rest.hold_time, rules::positive_time);
    scene.rest.front_mass_share =
        rest->number_or("front_mass_share", scene.rest.front_mass_share, mass_share);
    rest->reject_unknown_keys();
  }
  lab.reject_unknown_keys();
  return scene;
}

LabScene read_lab_scene_file(const std::string& path, const SceneOverrides& overrides) {
  return parse_lab_scene(detail::read_text_file(path, "scene file"), path, overrides);
}

double crest_half_width(const LabScene& lab) {
  return lab.valley_depth / std::tan(lab.bank_angle_deg * std::numbers::pi / 180.0);
}

std::vector<ContactRule> lab_contact_rules(const LabScene& lab) {
  const auto rule = [&](int second, bool is_facet, double friction, double rolling) {
    ContactRule result;
    result.first_group = 0;
    result.second_group = second;
    result.second_is_facet_group = is_facet;
    result.params = lab.material;
    result.params.friction = friction;
    result.params.rolling_friction = rolling;
    return result;
  };
  ContactRule landslide = rule(0, true, lab.friction.ball_landslide, lab.rolling_friction.ball_landslide);
  landslide.params.dashpot_mode = lab.landslide_dashpot_mode.value_or(lab.material.dashpot_mode);
  return {rule(0, false, lab.friction.ball_ball, lab.rolling_friction.ball_ball), landslide,
          rule(1, true, lab.friction.ball_valley, lab.rolling_friction.ball_valley)};
}

LabEstimate estimate_lab_scene(const LabScene& lab) {
  LabEstimate estimate;
  estimate.bin_volume = lab.bin_length * lab.bin_width * lab.bin_height;
  estimate.solid_volume = lab.fill_fraction * estimate.bin_volume;
  estimate.particle_count = paper_particle_count(lab.gradation) *
                            (estimate.solid_volume / paper_solid_volume) /
                            (lab.scale * lab.scale * lab.scale);
  estimate.smallest_radius = 0.5 * gradation_min_diameter * lab.scale;
  return estimate;
}

Scene lab_probe_scene(const LabScene& lab) {
  Scene scene;
  scene.source_path = lab.source_path;
  scene.particle_groups = {"debris"};
  scene.facet_groups = {"landslide", "valley"};
  const double radius = estimate_lab_scene(lab).smallest_radius;
  for (int i = 0; i < 2; ++i) {
    ParticleSpec particle;
    particle.position = Vec3(3.0 * radius * i, 0.0, radius);
    particle.radius = radius;
    particle.density = lab.density;
    scene.particles.push_back(particle);
  }
  for (int group = 0; group < 2; ++group) {
    WallSpec wall;
    wall.name = scene.facet_groups[static_cast<std::size_t>(group)];
    wall.facet_group = group;
    wall.triangles.push_back({Vec3(-1.0, -1.0, 0.0), Vec3(1.0, -1.0, 0.0), Vec3(0.0, 1.0, 0.0)});
    scene.walls.push_back(wall);
  }
  scene.contacts = lab_contact_rules(lab);
  scene.time_step = lab.time_step;
  scene.safety_factor = lab.safety_factor;
  scene.duration = lab.duration;
  return scene;
}

}  // namespace debrislab::sim
