// A lab run: the flume and the bin's fill, the settling phase, the release at t = 0 and the flow to rest.
#include "lab_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/gradation.hpp"
#include "run_driver.hpp"

namespace debrislab::sim {

namespace detail {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNever = std::numeric_limits<double>::infinity();

/// How often the settling and rest criteria look at the kinetic energy [s of simulated time].
constexpr double kCheckInterval = 0.005;
/// A packed fill grows from its placement radii to its own in this many stages, each relaxed for at least
/// kGrowthStageTime and until its rms speed is below kGrowthRelaxedSpeed, at most kGrowthStageMaxTime.
constexpr int kGrowthStages = 10;
constexpr double kGrowthStageTime = 0.005;    // [s]
constexpr double kGrowthStageMaxTime = 0.02;  // [s]
constexpr double kGrowthRelaxedSpeed = 0.05;  // [m/s]

std::int64_t steps_per_check(const Engine& engine) {
  return std::max<std::int64_t>(1, std::llround(kCheckInterval / engine.time_step()));
}

std::size_t gate_wall(const Scene& scene) {
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    if (scene.walls[w].name == "bin_gate") return w;
  }
  throw RunError("the lab flume has no wall named bin_gate");
}

/// The walls that close the bin until the release: the gate, and the lid of a packed fill.
std::vector<std::size_t> closing_walls(const Scene& scene) {
  std::vector<std::size_t> walls = {gate_wall(scene)};
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    if (scene.walls[w].name == "bin_lid") walls.push_back(w);
  }
  return walls;
}

double total_mass(const Engine& engine) {
  double mass = 0.0;
  for (double m : engine.masses()) mass += m;
  return mass;
}

/// Events of the flow phase and the end of the run: the flow front crossing the chute outlet
/// (front_mass_share of the mass past outlet_x, looked at every step) and accumulation complete (LabRest).
/// The run ends at rest, but not before the high-speed window has ended: the paper's frames (0.3 ... 2.0 s)
/// all lie in it, so every one of them has a frame of its time.
class LabWatch final : public RunWatch {
 public:
  LabWatch(const LabScene& lab, double outlet_x, double total_mass)
      : rest_(lab.rest), earliest_end_(lab.high_speed.end), outlet_x_(outlet_x), total_mass_(total_mass) {}

  void observe(const Engine& engine, runfile::Writer& writer) override {
    const double t = engine.time();
    if (engine.step_count() == 0) writer.set_event("release", t);
    if (!front_passed_) {
      if (total_mass_ > 0.0 && engine.mass_beyond_x(outlet_x_) >= rest_.front_mass_share * total_mass_) {
        front_passed_ = true;
        writer.set_event("front_at_outlet", t);
      }
    }
    if (engine.step_count() % steps_per_check(engine) != 0) return;
    if (complete_) {
      finished_ = t >= earliest_end_ - 0.5 * engine.time_step();
      return;
    }
    const double kinetic = engine.kinetic_energy();
    peak_ = std::max(peak_, kinetic);
    if (peak_ > 0.0 && kinetic < rest_.energy_share * peak_) {
      if (std::isnan(below_since_)) below_since_ = t;
      if (t - below_since_ >= rest_.hold_time - 0.5 * engine.time_step()) {
        complete_ = true;
        writer.set_event("accumulation_complete", below_since_);
        finished_ = t >= earliest_end_ - 0.5 * engine.time_step();
      }
    } else {
      below_since_ = kNaN;
    }
  }

  bool finished() const override { return finished_; }

  void save(runfile::Checkpoint& checkpoint) const override {
    checkpoint.reals[kKey] = {peak_, below_since_, front_passed_ ? 1.0 : 0.0, finished_ ? 1.0 : 0.0,
                              complete_ ? 1.0 : 0.0};
  }

  void load(const runfile::Checkpoint& checkpoint) override {
    const auto found = checkpoint.reals.find(kKey);
    // Four entries in a checkpoint written before the run waited for the high-speed window.
    if (found == checkpoint.reals.end() || (found->second.size() != 4 && found->second.size() != 5)) {
      throw InputError(fmt::format("checkpoint: array '{}' is missing or has the wrong size", kKey));
    }
    const std::vector<double>& v = found->second;
    peak_ = v[0];
    below_since_ = v[1];
    front_passed_ = v[2] != 0.0;
    finished_ = v[3] != 0.0;
    complete_ = v.size() == 5 ? v[4] != 0.0 : finished_;
  }

 private:
  static constexpr const char* kKey = "lab_watch";
  LabRest rest_;
  double earliest_end_;  // [s] the end of the high-speed window
  double outlet_x_;
  double total_mass_;
  double peak_ = 0.0;
  double below_since_ = kNaN;
  bool front_passed_ = false;
  bool complete_ = false;  // accumulation complete (its event is set)
  bool finished_ = false;  // complete and past the high-speed window: the run ends
};

struct Settling {
  double time = 0.0;  ///< [s] simulated
  double rms_speed = 0.0;
  double wall_seconds = 0.0;
};

void stop_if_signalled(const RunOptions& options, double time) {
  if (options.stop_signal != nullptr && options.stop_signal->load() != 0) {
    throw Interrupted(options.stop_signal->load(),
                      fmt::format("stopped by signal {} while the bin's fill was settling (t = {:.4g} s of "
                                  "settling): the run file is written from the release on, so there is "
                                  "nothing to resume; run the scene again",
                                  options.stop_signal->load(), time));
  }
}

void close_bin(Engine& engine, const Scene& scene, const LabSettling& rule) {
  for (const std::size_t wall : closing_walls(scene)) {
    engine.set_wall_removal_time(wall, kNever);
    engine.set_wall_motion(wall, WallMotion{});
  }
  engine.set_local_damping(rule.local_damping);
}

Settling grow_packed_fill(Scene& scene, const LabScene& lab, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const double factor = packed_start_factor(lab);
  Settling grown;
  if (factor >= 1.0) return grown;
  const LabSettling& rule = lab.settle;
  for (int stage = 1; stage <= kGrowthStages; ++stage) {
    const double grow = factor + (1.0 - factor) * stage / kGrowthStages;
    Scene staged = scene;
    for (ParticleSpec& p : staged.particles) p.radius *= grow;
    // Frictionless while it grows: the spheres slip into a dense packing instead of locking a loose one.
    for (ContactRule& rule_k : staged.contacts) {
      rule_k.params.friction = 0.0;
      rule_k.params.rolling_friction = 0.0;
    }
    Engine engine(staged);
    close_bin(engine, staged, rule);
    const double mass = total_mass(engine);  // of the spheres at this stage's radii
    const std::int64_t every = steps_per_check(engine);
    // Each stage relaxes the overlaps its growth made: at least kGrowthStageTime, then until the fill moves
    // no faster than kGrowthRelaxedSpeed (rms), at most kGrowthStageMaxTime.
    while (true) {
      stop_if_signalled(options, grown.time + engine.time());
      engine.step();
      if (engine.step_count() % every != 0) continue;
      grown.rms_speed = std::sqrt(2.0 * engine.kinetic_energy() / mass);
      if (engine.time() >= kGrowthStageMaxTime ||
          (engine.time() >= kGrowthStageTime && grown.rms_speed < kGrowthRelaxedSpeed))
        break;
    }
    grown.time += engine.time();
    const auto positions = engine.positions();
    for (std::size_t i = 0; i < scene.particles.size(); ++i) scene.particles[i].position = positions[i];
  }
  grown.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return grown;
}

/// Settles the fill with the gate (and a packed fill's lid) closed and local damping on, then starts the flow
/// phase: gate and lid removed at t = 0, local damping off, clock and energy bookkeeping restarted.
Settling settle(Engine& engine, const Scene& scene, const LabScene& lab, const RunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const LabSettling& rule = lab.settle;
  close_bin(engine, scene, rule);
  if (options.on_phase) options.on_phase({"settling", engine.time(), rule.max_time, engine.step_count()});

  const double mass = total_mass(engine);
  const std::int64_t every = steps_per_check(engine);
  double below_since = kNaN;
  double rms = kNaN;
  while (true) {
    stop_if_signalled(options, engine.time());
    engine.step();
    if (options.on_progress && engine.step_count() % options.progress_interval_steps == 0)
      options.on_progress(engine);
    if (engine.step_count() % every != 0) continue;
    rms = std::sqrt(2.0 * engine.kinetic_energy() / mass);
    const double t = engine.time();
    if (rms < rule.rms_speed) {
      if (std::isnan(below_since)) below_since = t;
      if (t - below_since >= rule.hold_time - 0.5 * engine.time_step()) break;
    } else {
      below_since = kNaN;
    }
    if (t >= rule.max_time) {
      throw RunError(
          fmt::format("{}: the bin's fill has not settled after {} s of settling (rms speed {:.3g} m/s, "
                      "above [lab.settle] "
                      "rms_speed = {} m/s for {} s): raise [lab.settle] max_time or rms_speed",
                      lab.source_path, rule.max_time, rms, rule.rms_speed, rule.hold_time));
    }
  }
  Settling result{engine.time(), rms,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
  engine.set_local_damping(scene.local_damping);
  engine.restart_clock();
  // The release at t = 0: the gate removed now, or lifted from now on (LabScene::gate_lift_speed).
  for (const std::size_t wall : closing_walls(scene)) {
    engine.set_wall_removal_time(wall, scene.walls[wall].removal_time);
    engine.set_wall_motion(wall, scene.walls[wall].motion);
  }
  return result;
}

std::map<std::string, double> lab_parameters(const LabScene& lab, const RunOptions& options) {
  std::map<std::string, double> p = flume_parameters(lab);
  p["test_group"] = lab.test_group;
  p["scale"] = lab.scale;
  p["density"] = lab.density;
  p["friction_ball_ball"] = lab.friction.ball_ball;
  p["friction_ball_landslide"] = lab.friction.ball_landslide;
  p["friction_ball_valley"] = lab.friction.ball_valley;
  p["rolling_friction_ball_ball"] = lab.rolling_friction.ball_ball;
  p["rolling_friction_ball_landslide"] = lab.rolling_friction.ball_landslide;
  p["rolling_friction_ball_valley"] = lab.rolling_friction.ball_valley;
  p["dashpot_mode"] = static_cast<double>(lab.material.dashpot_mode);
  p["dashpot_mode_ball_landslide"] =
      static_cast<double>(lab.landslide_dashpot_mode.value_or(lab.material.dashpot_mode));
  p["rest_energy_share"] = lab.rest.energy_share;
  p["front_mass_share"] = lab.rest.front_mass_share;
  p["rest_check_interval"] = kCheckInterval;
  for (const auto& [key, value] : options.parameters) p[key] = value;
  return p;
}

}  // namespace

Scene lab_scene(const LabScene& lab) {
  Scene scene = build_flume(lab);
  const GradationCurve curve = load_gradation(lab);
  scene.input_files.push_back(gradation_file_path(lab));
  scene.particles = fill_bin(lab, curve, lab.seed);
  for (const double diameter : curve.diameters) scene.size_class_edges.push_back(diameter * lab.scale);
  return scene;
}

RunSummary resume_lab(const LabScene& lab, const Scene& scene, const runfile::Checkpoint& checkpoint,
                      const RunOptions& options) {
  Engine engine(scene);
  engine.restore(checkpoint);
  LabWatch watch(lab, flume_parameters(lab).at("outlet_x"), total_mass(engine));
  watch.load(checkpoint);
  runfile::Writer writer = runfile::Writer::reopen(options.output_path, checkpoint.time);
  return drive(scene, engine, writer, options, &checkpoint, &watch);
}

}  // namespace detail

RunSummary run_lab(const LabScene& lab, const RunOptions& options) {
  Scene scene = detail::lab_scene(lab);
  // The curve's contents as the fill read them, recorded before the settling, which takes minutes.
  const std::string inputs = detail::input_record(scene);
  if (options.on_phase && lab.fill == BinFill::packed)
    options.on_phase({"packing", 0.0, detail::kGrowthStages * detail::kGrowthStageMaxTime, 0});
  const detail::Settling grown = detail::grow_packed_fill(scene, lab, options);
  Engine engine(scene);
  detail::Settling settled = detail::settle(engine, scene, lab, options);
  settled.time += grown.time;
  settled.wall_seconds += grown.wall_seconds;

  RunOptions flow = options;
  flow.parameters = detail::lab_parameters(lab, options);
  flow.parameters["settle_time_s"] = settled.time;
  flow.parameters["settle_rms_speed"] = settled.rms_speed;
  flow.parameters["settle_wall_s"] = settled.wall_seconds;
  flow.parameters["settle_largest_overlap"] = engine.largest_relative_overlap();
  if (lab.fill == BinFill::packed) {
    flow.parameters["packing_time_s"] = grown.time;
    flow.parameters["packing_wall_s"] = grown.wall_seconds;
  }
  // The top of the release is the settled fill's highest point, not the bin's rim.
  const auto positions = engine.positions();
  const auto radii = engine.radii();
  std::size_t top = 0;
  for (std::size_t i = 1; i < positions.size(); ++i) {
    if (positions[i].z() + radii[i] > positions[top].z() + radii[top]) top = i;
  }
  if (!positions.empty()) {
    flow.parameters["release_top_x"] = positions[top].x();
    flow.parameters["release_top_z"] = positions[top].z() + radii[top];
  }
  flow.labels["gradation"] = std::string(gradation_name(lab.gradation));
  if (!lab.title.empty()) flow.labels["title"] = lab.title;
  for (const auto& [key, value] : options.labels) flow.labels[key] = value;

  detail::LabWatch watch(lab, flow.parameters.at("outlet_x"), detail::total_mass(engine));
  runfile::Writer writer(options.output_path, detail::run_header(scene, engine, flow, inputs),
                         detail::particle_constants(scene), detail::facet_geometry(scene));
  if (options.on_phase) options.on_phase({"flow", engine.time(), scene.duration, engine.step_count()});
  RunSummary summary = detail::drive(scene, engine, writer, flow, nullptr, &watch);
  summary.settle_time = settled.time;
  summary.settle_wall_seconds = settled.wall_seconds;
  return summary;
}

}  // namespace debrislab::sim
