#include "run_stage.hpp"

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "openmp_environment.hpp"
#include "progress.hpp"
#include "stop_signals.hpp"

namespace debrislab::app {

void warn_unknown_parameters(const runfile::Reader& reader) {
  const std::vector<std::string>& unknown = reader.unknown_parameters();
  if (unknown.empty()) return;
  const bool one = unknown.size() == 1;
  fmt::print(
      stderr,
      "debrislab: warning: {}: parameter{} {} {} not known to this version of debrislab (written by a newer "
      "version or by hand) and {} not used\n",
      reader.path(), one ? "" : "s", fmt::join(unknown, ", "), one ? "is" : "are", one ? "is" : "are");
}

namespace {

/// The process's CPU time (user and system, all threads) [s].
double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// How much of its threads' cores a run had: its CPU time over wall time x threads, from construction to
/// share(). A run alone on idle cores has about 0.95 or more; a share far below means other processes
/// took the cores, and the run took about 1 / share times as long as it would have alone.
class CoreShare {
 public:
  double share(int threads) const {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    return wall > 0.0 && threads > 0 ? (cpu_seconds() - cpu_start_) / (wall * threads) : 1.0;
  }

 private:
  std::chrono::steady_clock::time_point wall_start_ = std::chrono::steady_clock::now();
  double cpu_start_ = cpu_seconds();
};

/// Below this share of its cores a run says that the machine's load slowed it.
constexpr double kBusyShare = 0.6;

/// Options that show the progress of every phase of a run on stderr.
class RunProgress {
 public:
  explicit RunProgress(sim::RunOptions& options, int threads, bool quiet) : quiet_(quiet) {
    options.thread_count = threads > 0 ? threads : omp_get_max_threads();
    options.on_phase = [this](const sim::RunPhase& phase) {
      if (display_) display_->finish(last_time_, last_steps_);
      if (quiet_) {
      } else if (phase.name == "packing") {
        // Its stages have no common clock to show: the message alone, and the time in the summary.
        std::fprintf(stderr, "packing the bin's fill under its lid (growing the spheres to their size)\n");
        display_.reset();
        return;
      } else if (phase.name == "settling") {
        std::fprintf(stderr, "settling the bin's fill with the gate closed (at most %.3g s)\n",
                     phase.end_time);
      } else if (phase.name == "flow") {
        std::fprintf(stderr, "flow from the release at t = 0\n");
      }
      start(phase.end_time, phase.start_time, phase.first_step);
    };
    options.on_progress = [this](const sim::Engine& engine) {
      last_time_ = engine.time();
      last_steps_ = engine.step_count() - first_step_;
      if (display_) display_->update(last_time_, last_steps_);
    };
  }

  /// `first_step`: the engine's step count where the run (or its resumption) starts.
  void start(double end_time, double start_time, std::int64_t first_step) {
    first_step_ = first_step;
    display_ = std::make_unique<ProgressDisplay>(
        stderr, end_time, quiet_ ? ProgressDisplay::Mode::off : ProgressDisplay::detect_mode(stderr), 10.0,
        start_time);
  }

  void finish(const sim::RunSummary& summary) {
    if (display_) display_->finish(summary.end_time, summary.steps);
  }

 private:
  bool quiet_ = false;
  std::unique_ptr<ProgressDisplay> display_;
  double last_time_ = 0.0;
  std::int64_t last_steps_ = 0;  // since first_step_
  std::int64_t first_step_ = 0;
};

/// The run's summary as one JSON object, in SI units: what --json prints and the text summary says.
nlohmann::json summary_json(const sim::RunSummary& summary, const std::string& path, int threads,
                            const CoreShare& cores) {
  const runfile::Reader reader(path);
  const runfile::Particles& spheres = reader.particles();
  const std::size_t particles = spheres.radius.size();
  const sim::StageTimes& t = summary.stage_times;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);  // ru_maxrss in KiB on Linux
  const sim::EnergyBudget& e = summary.energy;
  double total_mass = 0.0;
  for (std::size_t i = 0; i < particles; ++i)
    total_mass += 4.0 / 3.0 * std::numbers::pi * std::pow(spheres.radius[i], 3) * spheres.density[i];
  nlohmann::json j;
  j["run_file"] = path;
  j["particles"] = particles;
  j["settle_time_s"] = summary.settle_time;
  j["settle_wall_s"] = summary.settle_wall_seconds;
  j["simulated_s"] = summary.end_time;
  j["steps"] = summary.steps;
  j["wall_s"] = summary.wall_seconds;
  j["particle_steps_per_s"] =
      summary.wall_seconds > 0.0
          ? static_cast<double>(summary.steps) * static_cast<double>(particles) / summary.wall_seconds
          : 0.0;
  j["stages_s"] = {{"neighbours", t.neighbor_build},
                   {"ball_contacts", t.ball_contacts},
                   {"wall_contacts", t.wall_contacts},
                   {"integration", t.integration},
                   {"output", summary.output_seconds}};
  j["neighbour_builds"] = t.neighbor_builds;
  j["near_selections"] = t.near_selections;
  j["threads"] = threads;
  j["core_share"] = cores.share(threads);
  j["peak_memory_mib"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
  j["energy_j"] = {{"kinetic", e.kinetic()},
                   {"dissipated", e.dissipated()},
                   {"dashpots", e.dissipated_damping},
                   {"friction", e.dissipated_friction},
                   {"rolling", e.dissipated_rolling}};
  j["lost"] = {{"count", summary.lost_count},
               {"mass_kg", summary.lost_mass},
               {"share_of_mass", total_mass > 0.0 ? summary.lost_mass / total_mass : 0.0}};
  nlohmann::json events = nlohmann::json::object();
  for (const auto& [name, time] : reader.events()) {
    if (name != "wall_time_s") events[name] = time;
  }
  j["events_s"] = events;
  return j;
}

/// The summary `j` (summary_json) as aligned text lines.
void print_summary(const nlohmann::json& j) {
  const bool settled = j["settle_time_s"].get<double>() > 0.0;
  const nlohmann::json& t = j["stages_s"];
  const nlohmann::json& e = j["energy_j"];
  const int threads = j["threads"];
  fmt::print("run file        {}\n", j["run_file"].get<std::string>());
  if (settled) {
    fmt::print("settling        {:.4g} s simulated, {:.1f} s wall\n", j["settle_time_s"].get<double>(),
               j["settle_wall_s"].get<double>());
  }
  fmt::print("simulated       {:.4g} s in {} steps of {} particles, {:.1f} s wall, {:.3g} particle-steps/s\n",
             j["simulated_s"].get<double>(), j["steps"].get<std::int64_t>(),
             j["particles"].get<std::size_t>(), j["wall_s"].get<double>(),
             j["particle_steps_per_s"].get<double>());
  fmt::print(
      "stages          neighbours {:.1f} s in {} builds ({} near selections), ball contacts {:.1f} s, "
      "wall contacts {:.1f} s, integration {:.1f} s{}\n",
      t["neighbours"].get<double>(), j["neighbour_builds"].get<std::int64_t>(),
      j["near_selections"].get<std::int64_t>(), t["ball_contacts"].get<double>(),
      t["wall_contacts"].get<double>(), t["integration"].get<double>(),
      settled ? " (settling and flow)" : "");
  fmt::print("output          {:.1f} s writing frames and checkpoints; peak memory {:.0f} MiB\n",
             t["output"].get<double>(), j["peak_memory_mib"].get<double>());
  fmt::print("threads         {} (OpenMP waits: {}); the run had {:.0f}% of {} core{}\n", threads,
             wait_policy_description(), 100.0 * j["core_share"].get<double>(), threads,
             threads == 1 ? "" : "s");
  fmt::print(
      "energy          kinetic {:.4g} J, dissipated {:.4g} J (dashpots {:.3g}, friction {:.3g}, rolling "
      "{:.3g})\n",
      e["kinetic"].get<double>(), e["dissipated"].get<double>(), e["dashpots"].get<double>(),
      e["friction"].get<double>(), e["rolling"].get<double>());
  if (const std::size_t lost = j["lost"]["count"]; lost > 0) {
    fmt::print(
        "lost            {} particle{} ({:.4g} kg, {:.3g}% of the mass) left the domain and were deleted "
        "(the run file's series \"lost\" lists them)\n",
        lost, lost == 1 ? "" : "s", j["lost"]["mass_kg"].get<double>(),
        100.0 * j["lost"]["share_of_mass"].get<double>());
  }
  for (const auto& [name, time] : j["events_s"].items())
    fmt::print("event           {} at t = {:.4g} s\n", name, time.get<double>());
  std::fflush(stdout);
}

/// The summary as `say` asks: JSON, text, or nothing (a warning about a busy machine still on stderr).
void say_summary(const sim::RunSummary& summary, const std::string& path, int threads, const CoreShare& cores,
                 const RunOutput& say) {
  const nlohmann::json j = summary_json(summary, path, threads, cores);
  if (const double share = j["core_share"]; share < kBusyShare) {
    fmt::print(
        stderr,
        "debrislab: warning: the run's {} thread{} had only {:.0f}% of {} core{}: other processes were "
        "using them, so the run took about {:.1f} times as long as on idle cores\n",
        threads, threads == 1 ? "" : "s", 100.0 * share, threads, threads == 1 ? "" : "s", 1.0 / share);
  }
  if (const auto events = j["events_s"].get<std::map<std::string, double>>();
      runfile::ended_in_motion(events)) {
    fmt::print(stderr,
               "debrislab: warning: {}: the debris had not come to rest when the run reached its duration "
               "(t = {:.4g} s): its last frame may not be the final deposit; a longer [lab] duration lets it "
               "settle\n",
               path, events.at("end"));
  }
  if (say.json) {
    fmt::print("{}\n", j.dump());
    std::fflush(stdout);
  } else if (!say.quiet) {
    print_summary(j);
  }
}

}  // namespace

sim::RunSummary simulate_scene_file(const ScenePlan& plan, const std::string& output, int threads,
                                    const RunOutput& say) {
  const runfile::WriteLock lock(output);  // before a lab scene's settling: a second run is refused at once
  sim::RunOptions options;
  options.output_path = output;
  catch_stop_signals();
  options.stop_signal = stop_signal();
  const CoreShare cores;
  RunProgress progress(options, threads, say.quiet || say.json);
  sim::RunSummary summary;
  if (plan.is_lab) {
    summary = sim::run_lab(sim::parse_lab_scene(plan.text, plan.path), options);
  } else {
    const sim::Scene parsed = sim::parse_scene(plan.text, plan.path);
    progress.start(parsed.duration, 0.0, 0);
    summary = sim::run_scene(parsed, options);
  }
  progress.finish(summary);
  say_summary(summary, output, options.thread_count, cores, say);
  return summary;
}

sim::RunSummary resume_run_file(const std::string& path, int threads, const RunOutput& say) {
  const runfile::WriteLock lock(path);
  {
    const std::string last = runfile::last_writer_version(runfile::Reader(path).header());
    if (last != runfile::build_code_version()) {
      fmt::print(stderr,
                 "debrislab: warning: {}: written so far by debrislab {}, resumed by {}: the rest of the run "
                 "comes from another version, so the run is not what either version makes from its start "
                 "(the run file's label {} records the change)\n",
                 path, last, runfile::build_code_version(), runfile::resumed_by_label);
    }
  }
  sim::RunOptions options;
  options.output_path = path;
  catch_stop_signals();
  options.stop_signal = stop_signal();
  const CoreShare cores;
  RunProgress progress(options, threads, say.quiet || say.json);
  const sim::RunSummary summary = sim::resume_run(path, options);
  progress.finish(summary);
  say_summary(summary, path, options.thread_count, cores, say);
  return summary;
}

}  // namespace debrislab::app
