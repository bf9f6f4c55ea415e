#include "scene_plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/gradation.hpp"
#include "debrislab/sim/gradation_name.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "progress.hpp"

namespace debrislab::app {

namespace {

/// PFC's words for a dashpot mode.
const char* dashpot_mode_words(sim::DashpotMode mode) {
  switch (mode) {
    case sim::DashpotMode::full:
      return "full dashpots, as PFC's default";
    case sim::DashpotMode::no_tension:
      return "no tension";
    case sim::DashpotMode::no_shear_dashpot_sliding:
      return "no shear dashpot while sliding";
    case sim::DashpotMode::no_tension_no_sliding_dashpot:
      break;
  }
  return "no tension, no shear dashpot while sliding";
}

std::string read_scene_text(const std::string& path) {
  std::error_code code;
  if (std::filesystem::is_directory(path, code)) {
    throw InputError(fmt::format("{}: cannot read scene file: it is a directory", path));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open scene file: {}", path, std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::int64_t step_count(double duration, double time_step) {
  // The relative slack keeps a duration that is a whole number of steps from gaining one by round-off.
  return static_cast<std::int64_t>(std::ceil(duration / time_step * (1.0 - 1e-12)));
}

std::string format_count(double value) {
  const std::string digits = std::to_string(std::llround(value));
  // Thousands separators, built forwards (std::string::insert trips GCC 12's -Wrestrict false positive).
  std::string grouped;
  const std::size_t first_digit = digits.front() == '-' ? 1 : 0;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > first_digit && (digits.size() - i) % 3 == 0) grouped += ',';
    grouped += digits[i];
  }
  return grouped;
}

std::string plural(std::size_t count, std::string_view noun) {
  return fmt::format("{} {}{}", count, noun, count == 1 ? "" : "s");
}

std::string format_time_estimate(double seconds) {
  if (seconds < 60.0) return fmt::format("{:.2g} s", seconds);
  return format_duration(seconds) + " (h:mm:ss)";
}

void add_run_lines(ScenePlan& plan, const std::string& critical_source) {
  plan.lines.emplace_back("critical step",
                          fmt::format("{:.3g} s, set by {}", plan.critical_step, critical_source));
  plan.lines.emplace_back(
      "time step",
      plan.time_step_automatic
          ? fmt::format("{:.3g} s (automatic: safety factor {} x the critical step)", plan.time_step,
                        plan.safety_factor)
          : fmt::format("{:.3g} s (from the scene; limit {} x the critical step = {:.3g} s)", plan.time_step,
                        plan.safety_factor, plan.safety_factor * plan.critical_step));
  plan.lines.emplace_back("duration", fmt::format("{} s: {} steps", plan.duration,
                                                  format_count(static_cast<double>(plan.steps))));
  const double particle_steps = plan.particle_count * static_cast<double>(plan.steps + plan.settle_steps);
  plan.estimated_run_seconds = particle_steps / assumed_particle_steps_per_second;
  plan.lines.emplace_back(
      "frames", fmt::format("{} regular, {} high-speed", plan.regular_frames, plan.high_speed_frames));
  plan.lines.emplace_back(
      "run time",
      fmt::format(
          "about {} (estimate: {} particle-steps{}, at an assumed {:.1f} M particle-steps/s on one thread)",
          format_time_estimate(plan.estimated_run_seconds), format_count(particle_steps),
          plan.settle_steps > 0 ? fmt::format(" with {:g} s of settling", assumed_settling_seconds)
                                : std::string(),
          assumed_particle_steps_per_second / 1e6));
}

ScenePlan plan_generic(const std::string& text, const std::string& path,
                       const sim::SceneOverrides& overrides) {
  const sim::Scene scene = sim::parse_scene(text, path, overrides);
  ScenePlan plan;
  plan.text = scene.source_text;
  plan.path = path;
  plan.input_files = scene.input_files;
  plan.particle_count = static_cast<double>(scene.particles.size());

  std::vector<std::size_t> members(scene.particle_groups.size(), 0);
  double smallest = scene.particles.front().radius;
  double largest = smallest;
  for (const sim::ParticleSpec& particle : scene.particles) {
    ++members[static_cast<std::size_t>(particle.group)];
    smallest = std::min(smallest, particle.radius);
    largest = std::max(largest, particle.radius);
  }
  std::string groups;
  for (std::size_t g = 0; g < members.size(); ++g) {
    groups += fmt::format("{}{} {}", groups.empty() ? "" : ", ", scene.particle_groups[g], members[g]);
  }
  plan.lines.emplace_back("scene", fmt::format("{} (generic DEM scene)", path));
  plan.lines.emplace_back(
      "particles", fmt::format("{} ({}), radius {:.4g} .. {:.4g} mm", format_count(plan.particle_count),
                               groups, smallest * 1e3, largest * 1e3));
  std::size_t facets = 0;
  std::size_t removable = 0;
  for (const sim::WallSpec& wall : scene.walls) {
    facets += wall.triangles.size();
    if (std::isfinite(wall.removal_time)) ++removable;
  }
  plan.lines.emplace_back(
      "walls",
      fmt::format("{}, {} in {}{}", plural(scene.walls.size(), "wall"), plural(facets, "facet"),
                  plural(scene.facet_groups.size(), "facet group"),
                  removable > 0 ? fmt::format(", {} removed during the run", removable) : std::string()));
  plan.lines.emplace_back("contacts", plural(scene.contacts.size(), "contact rule"));

  const sim::CriticalStep critical = sim::critical_time_step(scene);
  plan.time_step = sim::checked_time_step(scene);
  plan.time_step_automatic = !(scene.time_step > 0.0);
  plan.safety_factor = scene.safety_factor;
  plan.critical_step = critical.seconds;
  plan.critical_radius = critical.radius;
  plan.duration = scene.duration;
  plan.steps = step_count(scene.duration, plan.time_step);
  const sim::FrameCounts frames = sim::count_frames(scene);
  plan.regular_frames = frames.regular;
  plan.high_speed_frames = frames.high_speed;
  const std::string source = std::isfinite(critical.seconds)
                                 ? fmt::format("the sphere r = {:.4g} mm (particle #{})",
                                               critical.radius * 1e3, critical.particle + 1)
                                 : std::string("no contact (none can form)");
  add_run_lines(plan, source);
  return plan;
}

ScenePlan plan_lab(const std::string& text, const std::string& path, const sim::SceneOverrides& overrides) {
  const sim::LabScene lab = sim::parse_lab_scene(text, path, overrides);
  const sim::LabEstimate estimate = sim::estimate_lab_scene(lab);
  ScenePlan plan;
  plan.text = lab.source_text;
  plan.path = path;
  plan.is_lab = true;
  plan.particle_count = estimate.particle_count;
  plan.lines.emplace_back(
      "scene",
      fmt::format("{} (lab scene{})", path,
                  lab.test_group > 0 ? fmt::format(", test group {}", lab.test_group) : std::string()));
  if (!lab.title.empty()) plan.lines.emplace_back("title", lab.title);
  plan.lines.emplace_back(
      "flume",
      fmt::format("start-up zone {} deg x {} m, sliding zone {} deg x {} m, {} m wide", lab.start_angle_deg,
                  lab.startup_length, lab.slide_angle_deg, lab.slide_length, lab.chute_width));
  plan.lines.emplace_back("valley", fmt::format("V trench {} m deep, banks at {} deg, {} m long",
                                                lab.valley_depth, lab.bank_angle_deg, lab.valley_length));
  plan.lines.emplace_back(
      "particles",
      fmt::format("about {} (estimate: {} gradation, paper count {} x solid volume {:.4g} m^3 / 0.039 m^3 / "
                  "scale^3 with scale {}), diameters {:.3g} .. {:.3g} mm",
                  format_count(estimate.particle_count), sim::gradation_name(lab.gradation),
                  format_count(sim::paper_particle_count(lab.gradation)), estimate.solid_volume, lab.scale,
                  sim::gradation_min_diameter * lab.scale * 1e3,
                  sim::gradation_max_diameter * lab.scale * 1e3));
  // The curve is read here, so that a missing or malformed curve file is found by check, not by the run.
  plan.gradation_curve = sim::gradation_file_path(lab);
  sim::read_gradation_file(plan.gradation_curve);
  plan.input_files = {plan.gradation_curve};
  plan.lines.emplace_back(
      "gradation", fmt::format("{}: curve {}", sim::gradation_title(lab.gradation), plan.gradation_curve));
  plan.lines.emplace_back(
      "friction", fmt::format("ball-ball {}, ball-landslide {}, ball-valley {}; rolling {}, {}, {}",
                              lab.friction.ball_ball, lab.friction.ball_landslide, lab.friction.ball_valley,
                              lab.rolling_friction.ball_ball, lab.rolling_friction.ball_landslide,
                              lab.rolling_friction.ball_valley));
  plan.lines.emplace_back(
      "contacts",
      fmt::format("Ec {:g} Pa, kn/ks {:g}, damping {:g} normal and {:g} shear, dashpot mode {} ({})",
                  lab.material.modulus, lab.material.stiffness_ratio, lab.material.normal_damping,
                  lab.material.shear_damping, static_cast<int>(lab.material.dashpot_mode),
                  dashpot_mode_words(lab.material.dashpot_mode)));
  plan.lines.emplace_back("walls",
                          "the flume (facet groups landslide and valley), the bin and its gate, a fence "
                          "round the ground, the laboratory floor");
  plan.lines.emplace_back("lost", lab.lost == sim::LostParticles::delete_
                                      ? "a sphere that leaves the domain is deleted and counted"
                                      : "a sphere that leaves the domain stops the run");
  plan.lines.emplace_back(
      "gate",
      lab.gate_lift_speed > 0.0
          ? fmt::format("lifted at {:g} m/s from t = 0, removed once clear of the fill", lab.gate_lift_speed)
          : std::string("removed at once at t = 0"));
  plan.lines.emplace_back(
      "phases",
      fmt::format("settling with the gate closed (local damping {}, until the rms speed stays below {} m/s "
                  "for {} s, at most {} s), then flow from t = 0 until the kinetic energy stays below "
                  "{:g}% of its peak for {} s",
                  lab.settle.local_damping, lab.settle.rms_speed, lab.settle.hold_time, lab.settle.max_time,
                  100.0 * lab.rest.energy_share, lab.rest.hold_time));

  const sim::Scene probe = sim::lab_probe_scene(lab);
  const sim::CriticalStep critical = sim::critical_time_step(probe);
  try {
    plan.time_step = sim::checked_time_step(probe);
  } catch (const InputError&) {
    // The engine's message speaks of [simulation]; a lab scene sets the step in [lab].
    throw InputError(
        fmt::format("{}: [lab] time_step = {:.3g} s exceeds safety_factor {} x the critical step "
                    "{:.3g} s of the smallest sphere (r = {:.3g} mm): lower time_step to at most "
                    "{:.3g} s, raise scale, or omit time_step",
                    path, lab.time_step, lab.safety_factor, critical.seconds, critical.radius * 1e3,
                    lab.safety_factor * critical.seconds));
  }
  plan.time_step_automatic = !(lab.time_step > 0.0);
  plan.safety_factor = lab.safety_factor;
  plan.critical_step = critical.seconds;
  plan.critical_radius = critical.radius;
  plan.duration = lab.duration;
  plan.steps = step_count(lab.duration, plan.time_step);
  plan.settle_steps = step_count(assumed_settling_seconds, plan.time_step);
  sim::Scene output;
  output.duration = lab.duration;
  output.output_interval = lab.output_interval;
  output.high_speed = lab.high_speed;
  const sim::FrameCounts frames = sim::count_frames(output);
  plan.regular_frames = frames.regular;
  plan.high_speed_frames = frames.high_speed;
  add_run_lines(plan, fmt::format("the smallest sphere r = {:.4g} mm", critical.radius * 1e3));
  return plan;
}

}  // namespace

ScenePlan plan_scene_file(const std::string& path, const sim::SceneOverrides& overrides) {
  const std::string text = read_scene_text(path);
  ScenePlan plan =
      sim::is_lab_scene(text) ? plan_lab(text, path, overrides) : plan_generic(text, path, overrides);
  plan.overrides = overrides;
  for (std::string& file : plan.input_files) {
    file = std::filesystem::absolute(file).lexically_normal().string();
  }
  plan.input_record = runfile::input_file_lines(plan.input_files);
  for (const std::string& o : overrides) plan.lines.emplace_back("override", "--set " + o);
  return plan;
}

std::string plan_identity(const ScenePlan& plan) {
  return runfile::sha256_hex(plan.text + '\n' + plan.input_record);
}

std::string format_plan(const ScenePlan& plan) {
  std::size_t width = 0;
  for (const auto& [label, value] : plan.lines) width = std::max(width, label.size());
  std::string text;
  for (const auto& [label, value] : plan.lines) text += fmt::format("{:<{}}  {}\n", label, width, value);
  return text;
}

}  // namespace debrislab::app
