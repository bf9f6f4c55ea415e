#include "debrislab/sim/run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "lab_run.hpp"
#include "run_driver.hpp"

namespace debrislab::sim {

namespace detail {

runfile::Particles particle_constants(const Scene& scene) {
  runfile::Particles p;
  for (const ParticleSpec& s : scene.particles) {
    p.radius.push_back(s.radius);
    p.density.push_back(s.density);
    p.group.push_back(s.group);
    p.size_class.push_back(s.size_class);
  }
  p.group_names = scene.particle_groups;
  for (std::size_t k = 0; k + 1 < scene.size_class_edges.size(); ++k) {
    p.size_class_lower_diameter.push_back(scene.size_class_edges[k]);
    p.size_class_upper_diameter.push_back(scene.size_class_edges[k + 1]);
  }
  return p;
}

runfile::Facets facet_geometry(const Scene& scene) {
  runfile::Facets f;
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    for (const Triangle& t : scene.walls[w].triangles) {
      f.vertices.push_back(
          {{{t.a.x(), t.a.y(), t.a.z()}, {t.b.x(), t.b.y(), t.b.z()}, {t.c.x(), t.c.y(), t.c.z()}}});
      f.group.push_back(scene.walls[w].facet_group);
      f.wall.push_back(static_cast<std::int32_t>(w));
      f.removal_time.push_back(scene.walls[w].removal_time);
    }
  }
  f.group_names = scene.facet_groups;
  for (const WallSpec& wall : scene.walls) {
    f.wall_names.push_back(wall.name);
    f.wall_velocity.push_back({wall.motion.velocity.x(), wall.motion.velocity.y(), wall.motion.velocity.z()});
    f.wall_motion_start.push_back(wall.motion.start);
    f.wall_motion_end.push_back(wall.motion.end);
  }
  return f;
}

void check_resumed_scene(const std::string& path, const Scene& scene, const runfile::Particles& particles,
                         const runfile::Facets& facets, const std::optional<std::string>& recorded_inputs) {
  const runfile::Particles rebuilt = particle_constants(scene);
  std::string changed;
  if (rebuilt.radius.size() != particles.radius.size()) {
    changed =
        fmt::format("{} particles where the run has {}", rebuilt.radius.size(), particles.radius.size());
  } else if (rebuilt.radius != particles.radius || rebuilt.density != particles.density) {
    changed = "particles of other sizes or densities than the run's";
  } else if (facet_geometry(scene).vertices != facets.vertices) {
    changed = "other walls than the run's";
  }
  if (changed.empty()) return;  // the files it reads may have changed, but not what the run has of them
  std::string why =
      "A file it reads (a gradation curve, a particle file, a mesh) has changed or is not "
      "found from here";
  if (recorded_inputs) {
    // The run recorded the files' contents: name the one that changed.
    const std::vector<runfile::InputFile> then = runfile::parse_input_file_lines(*recorded_inputs);
    const std::vector<runfile::InputFile> now = runfile::parse_input_file_lines(input_record(scene));
    for (std::size_t k = 0; k < then.size() && k < now.size(); ++k) {
      if (then[k].sha256 == now[k].sha256) continue;
      why = fmt::format("The file {} is not the one the run read (SHA-256 {} now, {} when the run started)",
                        now[k].path, now[k].sha256, then[k].sha256);
      break;
    }
  }
  throw InputError(
      fmt::format("{}: cannot resume: the run's scene ({}), rebuilt here, gives {}. {}; run the "
                  "scene again from the start",
                  path, scene.source_path, changed, why));
}

namespace {

/// Checkpoint entry with the wall-clock seconds the run has taken so far (resumed runs add up).
constexpr const char* kWallSecondsKey = "run_wall_seconds";

runfile::Frame make_frame(const Engine& engine) {
  runfile::Frame frame;
  frame.time = engine.time();
  const auto to_float = [](std::span<const Vec3> values, std::vector<std::array<float, 3>>& out) {
    out.resize(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      out[i] = {static_cast<float>(values[i].x()), static_cast<float>(values[i].y()),
                static_cast<float>(values[i].z())};
    }
  };
  to_float(engine.positions(), frame.position);
  to_float(engine.velocities(), frame.velocity);
  to_float(engine.angular_velocities(), frame.angular_velocity);
  return frame;
}

std::vector<double> energy_row(const Engine& engine) {
  const EnergyBudget e = engine.energy();
  return {engine.time(),
          e.kinetic_translational,
          e.kinetic_rotational,
          e.potential,
          e.strain,
          e.dissipated_damping,
          e.dissipated_friction,
          e.dissipated_rolling,
          e.dissipated_local,
          e.removed_with_walls,
          e.wall_work};
}

/// The frame schedule: regular frames at multiples of the output interval, high-speed frames at the camera
/// rate inside its window. Frame k is due at the first step whose time reaches k * interval (half a step
/// early so that rounding of the step count does not skip one).
class Schedule {
 public:
  Schedule(const Scene& scene, double dt) : scene_(scene), dt_(dt) {}

  /// The index of the first regular frame at or after `time`.
  std::int64_t regular_index(double time) const {
    if (scene_.output_interval <= 0.0) return time <= 0.5 * dt_ ? 0 : 1;
    return static_cast<std::int64_t>(std::ceil((time - 0.5 * dt_) / scene_.output_interval));
  }
  double regular_time(std::int64_t k) const {
    if (scene_.output_interval <= 0.0) return k == 0 ? 0.0 : scene_.duration;
    return std::min(static_cast<double>(k) * scene_.output_interval, scene_.duration);
  }
  std::int64_t high_speed_index(double time) const {
    if (!scene_.high_speed) return 0;
    return std::max<std::int64_t>(
        0, static_cast<std::int64_t>(
               std::ceil((time - scene_.high_speed->start - 0.5 * dt_) * scene_.high_speed->rate)));
  }
  double high_speed_time(std::int64_t k) const {
    if (!scene_.high_speed) return std::numeric_limits<double>::infinity();
    const double t = scene_.high_speed->start + static_cast<double>(k) / scene_.high_speed->rate;
    return t <= scene_.high_speed->end + 0.5 * dt_ ? t : std::numeric_limits<double>::infinity();
  }
  bool due(double frame_time, double now) const { return now >= frame_time - 0.5 * dt_; }

 private:
  const Scene& scene_;
  double dt_;
};

}  // namespace

std::string input_record(const Scene& scene) {
  std::vector<std::string> paths;
  for (const std::string& file : scene.input_files) {
    paths.push_back(std::filesystem::absolute(file).lexically_normal().string());
  }
  return runfile::input_file_lines(paths);
}

runfile::Header run_header(const Scene& scene, double time_step, const RunOptions& options,
                           const std::string& inputs) {
  runfile::Header header;
  // Absolute, so that a resume from another folder finds the files the scene reads.
  header.scene_path = scene.source_path.empty()
                          ? std::string()
                          : std::filesystem::absolute(scene.source_path).lexically_normal().string();
  header.scene_text = scene.source_text;
  header.input_files = inputs;
  header.seed = scene.seed;
  header.time_step = time_step;
  header.thread_count = options.thread_count;
  header.parameters = options.parameters;
  header.labels = options.labels;
  return header;
}

RunSummary drive(const Scene& scene, Engine& engine, runfile::Writer& writer, const RunOptions& options,
                 const runfile::Checkpoint* resumed_from, RunWatch* watch) {
  const bool resuming = resumed_from != nullptr;
  const auto start = std::chrono::steady_clock::now();
  const Schedule schedule(scene, engine.time_step());
  const std::int64_t first_step = engine.step_count();
  // A resumed run already has the frames due at its checkpoint, and the wall time spent before it.
  const double first_due = resuming ? engine.time() + engine.time_step() : engine.time();
  std::int64_t next_regular = schedule.regular_index(first_due);
  std::int64_t next_high_speed = schedule.high_speed_index(first_due);
  double last_regular_time = resuming ? engine.time() : -std::numeric_limits<double>::infinity();
  double earlier_wall_seconds = 0.0;
  if (resuming) {
    if (const auto wall = resumed_from->reals.find(kWallSecondsKey);
        wall != resumed_from->reals.end() && wall->second.size() == 1) {
      earlier_wall_seconds = wall->second[0];
    }
    if (options.on_phase) options.on_phase({"resumed", engine.time(), scene.duration, engine.step_count()});
  }
  const auto wall_seconds = [&] {
    return earlier_wall_seconds +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto at_end = [&] {
    return engine.time() >= scene.duration - 0.5 * engine.time_step() ||
           (watch != nullptr && watch->finished());
  };

  // Particles deleted as lost go into the "lost" series as they leave; a resumed run has those before its
  // checkpoint already.
  std::size_t lost_written = resuming ? engine.lost_particles().size() : 0;
  const auto write_lost = [&] {
    const std::span<const LostParticle> lost = engine.lost_particles();
    for (; lost_written < lost.size(); ++lost_written) {
      const LostParticle& p = lost[lost_written];
      writer.append_series(
          "lost", lost_columns(), lost_units(),
          {p.time, static_cast<double>(p.id), p.mass, p.radius, p.position.x(), p.position.y(),
           p.position.z(), p.velocity.x(), p.velocity.y(), p.velocity.z(), p.energy});
    }
  };

  auto last_checkpoint = std::chrono::steady_clock::now() - std::chrono::hours(1);
  double output_seconds = 0.0;  // frames, series and checkpoints, written on this thread
  const auto timed = [&](auto&& write) {
    const auto begin = std::chrono::steady_clock::now();
    write();
    output_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  };
  const auto write_regular = [&] {
    timed([&] {
      writer.append_frame(runfile::Stream::regular, make_frame(engine));
      writer.append_series("energy", energy_columns(), energy_units(), energy_row(engine));
    });
    last_regular_time = engine.time();
  };
  const auto write_checkpoint = [&] {
    runfile::Checkpoint checkpoint = engine.checkpoint();
    if (watch != nullptr) watch->save(checkpoint);
    checkpoint.reals[kWallSecondsKey] = {wall_seconds()};
    timed([&] { writer.write_checkpoint(checkpoint); });
    last_checkpoint = std::chrono::steady_clock::now();
  };
  const auto write_due_frames = [&] {
    // One frame a step at most, even when several frame times fall within it (an interval below the step).
    const auto regular_due = [&] {
      return schedule.due(schedule.regular_time(next_regular), engine.time()) &&
             (next_regular == 0 ||
              schedule.regular_time(next_regular) > schedule.regular_time(next_regular - 1));
    };
    const bool wrote_regular = regular_due();
    if (wrote_regular) {
      write_regular();
      while (regular_due()) ++next_regular;
    }
    if (schedule.due(schedule.high_speed_time(next_high_speed), engine.time())) {
      timed([&] { writer.append_frame(runfile::Stream::highspeed, make_frame(engine)); });
      while (schedule.due(schedule.high_speed_time(next_high_speed), engine.time())) ++next_high_speed;
    }
    // Checkpoints go with regular frames (a resumed run restarts from the last one), spaced in wall time
    // because each costs the whole engine state.
    const double since =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count();
    if (wrote_regular && (at_end() || since >= options.checkpoint_interval_seconds)) write_checkpoint();
  };

  try {
    if (!resuming) {
      write_lost();  // any the lab's settling lost, with times on its own clock
      if (watch != nullptr) watch->observe(engine, writer);
      write_due_frames();
    }
    while (!at_end()) {
      if (options.stop_signal != nullptr && options.stop_signal->load() != 0) {
        write_checkpoint();
        writer.close();
        throw Interrupted(options.stop_signal->load(),
                          fmt::format("stopped by signal {} at t = {:.6g} s (step {}); {} keeps a checkpoint "
                                      "there: `debrislab simulate --resume {}` continues the run",
                                      options.stop_signal->load(), engine.time(), engine.step_count(),
                                      writer.path(), writer.path()));
      }
      engine.step();
      if (engine.lost_particles().size() > lost_written) write_lost();
      if (watch != nullptr) watch->observe(engine, writer);
      write_due_frames();
      if (options.on_progress && engine.step_count() % options.progress_interval_steps == 0)
        options.on_progress(engine);
    }
    // A run the watch ended between two regular frames still ends with one, and with its checkpoint.
    if (last_regular_time < engine.time()) {
      write_regular();
      write_checkpoint();
    }
  } catch (const RunError&) {
    // A blow-up keeps what was written: the frames so far, the time it stopped, and a sidecar to view them.
    // When the file itself failed (a full disk), that may fail too: the first error is the one to tell.
    try {
      writer.set_event("failed", engine.time());
      writer.close();
    } catch (const RunError&) {
    }
    throw;
  }
  writer.set_event("end", engine.time());
  writer.set_event("wall_time_s", wall_seconds());
  writer.close();  // and writes the XDMF sidecar

  RunSummary summary;
  summary.steps = engine.step_count() - first_step;
  summary.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.end_time = engine.time();
  summary.state_hash = engine.state_hash();
  summary.stage_times = engine.stage_times();
  summary.output_seconds = output_seconds;
  summary.energy = engine.energy();
  summary.lost_count = engine.lost_particles().size();
  for (const LostParticle& p : engine.lost_particles()) summary.lost_mass += p.mass;
  return summary;
}

}  // namespace detail

const std::vector<std::string>& energy_columns() {
  static const std::vector<std::string> columns = {"time",
                                                   "kinetic_translational",
                                                   "kinetic_rotational",
                                                   "potential",
                                                   "strain",
                                                   "dissipated_damping",
                                                   "dissipated_friction",
                                                   "dissipated_rolling",
                                                   "dissipated_local",
                                                   "removed_with_walls",
                                                   "wall_work"};
  return columns;
}

const std::vector<std::string>& energy_units() {
  static const std::vector<std::string> units = {"s", "J", "J", "J", "J", "J", "J", "J", "J", "J", "J"};
  return units;
}

const std::vector<std::string>& lost_columns() {
  static const std::vector<std::string> columns = {"time", "particle", "mass", "radius", "x",     "y",
                                                   "z",    "vx",       "vy",   "vz",     "energy"};
  return columns;
}

const std::vector<std::string>& lost_units() {
  static const std::vector<std::string> units = {"s", "1",   "kg",  "m",   "m", "m",
                                                 "m", "m/s", "m/s", "m/s", "J"};
  return units;
}

RunSummary run_scene(const Scene& scene, const RunOptions& options) {
  const std::string inputs = detail::input_record(scene);
  Engine engine(scene);
  runfile::Writer writer(options.output_path, detail::run_header(scene, engine.time_step(), options, inputs),
                         detail::particle_constants(scene), detail::facet_geometry(scene));
  return detail::drive(scene, engine, writer, options, nullptr, nullptr);
}

RunSummary resume_run(const std::string& path, const RunOptions& options) {
  runfile::Checkpoint checkpoint;
  std::string scene_text, scene_path;
  std::optional<std::string> recorded_inputs;
  runfile::Particles particles;
  runfile::Facets facets;
  {
    const runfile::Reader reader(path);
    if (!reader.has_checkpoint()) {
      throw InputError(
          fmt::format("{}: the run file has no checkpoint to resume from (it was killed before its "
                      "first regular frame): run it again from the start",
                      path));
    }
    checkpoint = reader.checkpoint();
    scene_text = reader.header().scene_text;
    scene_path = reader.header().scene_path;
    recorded_inputs = reader.header().input_files;
    particles = reader.particles();
    facets = reader.facets();
  }
  RunOptions resumed = options;
  resumed.output_path = path;
  if (is_lab_scene(scene_text)) {
    const LabScene lab = parse_lab_scene(scene_text, scene_path);
    const Scene scene = detail::lab_scene(lab);
    detail::check_resumed_scene(path, scene, particles, facets, recorded_inputs);
    return detail::resume_lab(lab, scene, checkpoint, resumed);
  }
  const Scene scene = parse_scene(scene_text, scene_path);
  detail::check_resumed_scene(path, scene, particles, facets, recorded_inputs);
  Engine engine(scene);
  engine.restore(checkpoint);
  runfile::Writer writer = runfile::Writer::reopen(path, checkpoint.time);
  return detail::drive(scene, engine, writer, resumed, &checkpoint, nullptr);
}

}  // namespace debrislab::sim
