// A lab run: the flume and the bin's fill, the settling phase, the release at t = 0 and the flow to rest.
#include "lab_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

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

/// What the phases before the release measured: simulated time, the fill's last rms speed, wall time.
struct Settling {
  double time = 0.0;  ///< [s] simulated
  double rms_speed = 0.0;
  double wall_seconds = 0.0;
};

/// The checkpoint entry of a lab run written before its release; a checkpoint without it is the flow's.
constexpr const char* kPreReleaseKey = "lab_pre_release";

/// Where a lab run stands before its release: the packed fill's growth stage or the settling, and what the
/// finished stages measured. It travels in the checkpoints of these phases, so that a run interrupted while
/// its fill grows or settles resumes there and goes on bitwise as the uninterrupted run.
struct PreRelease {
  int stage = 0;              ///< growth stage under way (1 ... kGrowthStages), or 0: the settling
  Settling packing;           ///< the growth: its finished stages' time, its wall time so far
  double settle_wall = 0.0;   ///< [s] wall time of the settling so far
  double below_since = kNaN;  ///< [s] since when the settling fill has stayed below its rest speed

  void save(runfile::Checkpoint& checkpoint) const {
    checkpoint.reals[kPreReleaseKey] = {static_cast<double>(stage), packing.time, packing.rms_speed,
                                        packing.wall_seconds,       settle_wall,  below_since};
  }

  static PreRelease load(const runfile::Checkpoint& checkpoint) {
    const std::vector<double>& v = checkpoint.reals.at(kPreReleaseKey);
    if (v.size() != 6 || !(v[0] >= 0.0 && v[0] <= kGrowthStages) || v[0] != std::floor(v[0])) {
      throw InputError(
          fmt::format("checkpoint: array '{}' is not the state of a lab run before its release "
                      "(expected 6 entries, the first a growth stage 0 ... {})",
                      kPreReleaseKey, kGrowthStages));
    }
    PreRelease state;
    state.stage = static_cast<int>(v[0]);
    state.packing = {v[1], v[2], v[3]};
    state.settle_wall = v[4];
    state.below_since = v[5];
    return state;
  }
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The checkpoints of the phases before the release, into the run file: at the fill's first check (the run
/// file appears then, as a flow's with its first frame), then once checkpoint_interval_seconds of wall time
/// have passed since the last one, and when a stop signal arrives (then it throws Interrupted, saying how to
/// resume).
class PreReleaseCheckpoints {
 public:
  PreReleaseCheckpoints(runfile::Writer& writer, const RunOptions& options)
      : writer_(writer), options_(options) {}

  void at_check(const Engine& engine, const PreRelease& state) {
    if (seconds_since(last_) >= options_.checkpoint_interval_seconds) write(engine, state);
  }

  /// `state_now()` gives the state with its wall time brought up to date; it is asked only once a signal has
  /// come, since this runs before every step.
  template <class StateNow>
  void stop_if_signalled(const Engine& engine, StateNow&& state_now) {
    if (options_.stop_signal == nullptr || options_.stop_signal->load() == 0) return;
    const PreRelease& state = state_now();
    write(engine, state);
    writer_.close();
    const std::string where =
        state.stage > 0
            ? fmt::format("while the bin's fill grew (stage {} of {}, t = {:.4g} s of it)", state.stage,
                          kGrowthStages, engine.time())
            : fmt::format("while the bin's fill settled (t = {:.4g} s of settling)", engine.time());
    throw Interrupted(options_.stop_signal->load(),
                      fmt::format("stopped by signal {} {}; {} keeps a checkpoint there: `debrislab simulate "
                                  "--resume {}` continues the run",
                                  options_.stop_signal->load(), where, writer_.path(), writer_.path()));
  }

 private:
  void write(const Engine& engine, const PreRelease& state) {
    runfile::Checkpoint checkpoint = engine.checkpoint();
    state.save(checkpoint);
    writer_.write_checkpoint(checkpoint);
    last_ = std::chrono::steady_clock::now();
  }

  runfile::Writer& writer_;
  const RunOptions& options_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now() - std::chrono::hours(1);
};

void close_bin(Engine& engine, const Scene& scene, const LabSettling& rule) {
  for (const std::size_t wall : closing_walls(scene)) {
    engine.set_wall_removal_time(wall, kNever);
    engine.set_wall_motion(wall, WallMotion{});
  }
  engine.set_local_damping(rule.local_damping);
}

/// Grows a packed fill from its placement radii to its own (the stages from `state.stage` on; `resumed`: the
/// checkpoint written in that stage, or null), moving `scene`'s particles to the grown positions.
void grow_packed_fill(Scene& scene, const LabScene& lab, const RunOptions& options, PreRelease& state,
                      PreReleaseCheckpoints& checkpoints, const runfile::Checkpoint* resumed) {
  const auto start = std::chrono::steady_clock::now();
  const double earlier_wall = state.packing.wall_seconds;
  const auto current = [&]() -> const PreRelease& {
    state.packing.wall_seconds = earlier_wall + seconds_since(start);
    return state;
  };
  const double factor = packed_start_factor(lab);
  for (int stage = state.stage; stage >= 1 && stage <= kGrowthStages; ++stage) {
    state.stage = stage;
    const double grow = factor + (1.0 - factor) * stage / kGrowthStages;
    Scene staged = scene;
    for (ParticleSpec& p : staged.particles) p.radius *= grow;
    // Frictionless while it grows: the spheres slip into a dense packing instead of locking a loose one.
    for (ContactRule& rule_k : staged.contacts) {
      rule_k.params.friction = 0.0;
      rule_k.params.rolling_friction = 0.0;
    }
    Engine engine(staged);
    close_bin(engine, staged, lab.settle);
    if (resumed != nullptr) engine.restore(*std::exchange(resumed, nullptr));
    const double mass = total_mass(engine);  // of the spheres at this stage's radii
    const std::int64_t every = steps_per_check(engine);
    // Each stage relaxes the overlaps its growth made: at least kGrowthStageTime, then until the fill moves
    // no faster than kGrowthRelaxedSpeed (rms), at most kGrowthStageMaxTime.
    while (true) {
      checkpoints.stop_if_signalled(engine, current);
      engine.step();
      if (options.on_progress && engine.step_count() % options.progress_interval_steps == 0)
        options.on_progress(engine);
      if (engine.step_count() % every != 0) continue;
      state.packing.rms_speed = std::sqrt(2.0 * engine.kinetic_energy() / mass);
      if (engine.time() >= kGrowthStageMaxTime ||
          (engine.time() >= kGrowthStageTime && state.packing.rms_speed < kGrowthRelaxedSpeed))
        break;
      checkpoints.at_check(engine, current());
    }
    state.packing.time += engine.time();
    const auto positions = engine.positions();
    for (std::size_t i = 0; i < scene.particles.size(); ++i) scene.particles[i].position = positions[i];
  }
  current();
  state.stage = 0;
}

/// Settles the fill with the gate (and a packed fill's lid) closed and local damping on (from `resumed`, a
/// checkpoint of the settling, when not null), then starts the flow phase: gate and lid removed at t = 0,
/// local damping off, clock and energy bookkeeping restarted. Returns the settling's own measures.
Settling settle(Engine& engine, const Scene& scene, const LabScene& lab, const RunOptions& options,
                PreRelease& state, PreReleaseCheckpoints& checkpoints, const runfile::Checkpoint* resumed) {
  const auto start = std::chrono::steady_clock::now();
  const double earlier_wall = state.settle_wall;
  const auto current = [&]() -> const PreRelease& {
    state.settle_wall = earlier_wall + seconds_since(start);
    return state;
  };
  const LabSettling& rule = lab.settle;
  close_bin(engine, scene, rule);
  if (resumed != nullptr) engine.restore(*resumed);
  if (options.on_phase) options.on_phase({"settling", engine.time(), rule.max_time, engine.step_count()});

  const double mass = total_mass(engine);
  const std::int64_t every = steps_per_check(engine);
  double rms = kNaN;
  while (true) {
    checkpoints.stop_if_signalled(engine, current);
    engine.step();
    if (options.on_progress && engine.step_count() % options.progress_interval_steps == 0)
      options.on_progress(engine);
    if (engine.step_count() % every != 0) continue;
    rms = std::sqrt(2.0 * engine.kinetic_energy() / mass);
    const double t = engine.time();
    if (rms < rule.rms_speed) {
      if (std::isnan(state.below_since)) state.below_since = t;
      if (t - state.below_since >= rule.hold_time - 0.5 * engine.time_step()) break;
    } else {
      state.below_since = kNaN;
    }
    if (t >= rule.max_time) {
      throw RunError(
          fmt::format("{}: the bin's fill has not settled after {} s of settling (rms speed {:.3g} m/s, "
                      "above [lab.settle] "
                      "rms_speed = {} m/s for {} s): raise [lab.settle] max_time or rms_speed",
                      lab.source_path, rule.max_time, rms, rule.rms_speed, rule.hold_time));
    }
    checkpoints.at_check(engine, current());
  }
  const Settling result{engine.time(), rms, current().settle_wall};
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

/// Runs `phase`, one before the release: a RunError it throws is recorded in the run file as the event
/// "failed" (at t = 0, the release it did not reach), as drive records a failed flow, and thrown on.
template <class Phase>
decltype(auto) recording_failure(runfile::Writer& writer, Phase&& phase) {
  try {
    return phase();
  } catch (const RunError&) {
    try {
      writer.set_event("failed", 0.0);
      writer.close();
    } catch (const RunError&) {  // the file itself failed: the first error is the one to tell
    }
    throw;
  }
}

/// A lab run from its start (`resumed` null) or from `resumed`, a checkpoint written before its release: the
/// packed fill's growth, the settling, the release with what they measured added to the run file's
/// parameters, and the flow, into `writer`. `scene` is lab_scene(lab).
RunSummary settle_and_flow(const LabScene& lab, Scene scene, runfile::Writer& writer,
                           const RunOptions& options, const runfile::Checkpoint* resumed) {
  PreRelease state;
  if (resumed != nullptr) {
    state = PreRelease::load(*resumed);
  } else if (packed_start_factor(lab) < 1.0) {
    state.stage = 1;
  }
  PreReleaseCheckpoints checkpoints(writer, options);
  if (state.stage > 0) {
    if (options.on_phase) options.on_phase({"packing", 0.0, kGrowthStages * kGrowthStageMaxTime, 0});
    recording_failure(writer, [&] { grow_packed_fill(scene, lab, options, state, checkpoints, resumed); });
    resumed = nullptr;
  }
  Engine engine(scene);
  const Settling settled = recording_failure(
      writer, [&] { return settle(engine, scene, lab, options, state, checkpoints, resumed); });

  const double settle_time = state.packing.time + settled.time;
  const double settle_wall = state.packing.wall_seconds + settled.wall_seconds;
  writer.set_parameter("settle_time_s", settle_time);
  writer.set_parameter("settle_rms_speed", settled.rms_speed);
  writer.set_parameter("settle_wall_s", settle_wall);
  writer.set_parameter("settle_largest_overlap", engine.largest_relative_overlap());
  if (lab.fill == BinFill::packed) {
    writer.set_parameter("packing_time_s", state.packing.time);
    writer.set_parameter("packing_wall_s", state.packing.wall_seconds);
  }
  // The top of the release is the settled fill's highest point, not the bin's rim.
  const auto positions = engine.positions();
  const auto radii = engine.radii();
  std::size_t top = 0;
  for (std::size_t i = 1; i < positions.size(); ++i) {
    if (positions[i].z() + radii[i] > positions[top].z() + radii[top]) top = i;
  }
  if (!positions.empty()) {
    writer.set_parameter("release_top_x", positions[top].x());
    writer.set_parameter("release_top_z", positions[top].z() + radii[top]);
  }

  LabWatch watch(lab, flume_parameters(lab).at("outlet_x"), total_mass(engine));
  if (options.on_phase) options.on_phase({"flow", engine.time(), scene.duration, engine.step_count()});
  RunSummary summary = drive(scene, engine, writer, options, nullptr, &watch);
  summary.settle_time = settle_time;
  summary.settle_wall_seconds = settle_wall;
  return summary;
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
  if (checkpoint.reals.contains(kPreReleaseKey)) {
    // Nothing of the flow is kept: the run goes on from its growth or settling as if it had not stopped.
    runfile::Writer writer =
        runfile::Writer::reopen(options.output_path, -std::numeric_limits<double>::infinity());
    return settle_and_flow(lab, scene, writer, options, &checkpoint);
  }
  Engine engine(scene);
  engine.restore(checkpoint);
  LabWatch watch(lab, flume_parameters(lab).at("outlet_x"), total_mass(engine));
  watch.load(checkpoint);
  runfile::Writer writer = runfile::Writer::reopen(options.output_path, checkpoint.time);
  return drive(scene, engine, writer, options, &checkpoint, &watch);
}

}  // namespace detail

RunSummary run_lab(const LabScene& lab, const RunOptions& options) {
  const Scene scene = detail::lab_scene(lab);
  RunOptions run = options;
  run.parameters = detail::lab_parameters(lab, options);
  run.labels["gradation"] = std::string(gradation_name(lab.gradation));
  if (!lab.title.empty()) run.labels["title"] = lab.title;
  for (const auto& [key, value] : options.labels) run.labels[key] = value;
  // The run file begins before the fill settles, so that an interrupted settling resumes from its checkpoint;
  // it records the gradation curve's contents as the fill read them.
  runfile::Writer writer(
      options.output_path,
      detail::run_header(scene, checked_time_step(scene), run, detail::input_record(scene)),
      detail::particle_constants(scene), detail::facet_geometry(scene));
  return detail::settle_and_flow(lab, scene, writer, run, nullptr);
}

}  // namespace debrislab::sim
