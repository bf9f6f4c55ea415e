// debrislab simulate: run one scene to a run file, or resume a run file from its last checkpoint.
#include <omp.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "progress.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

namespace {

struct SimulateOptions {
  std::string scene;
  std::string output;  ///< run file; default: the scene's name with .h5, in the working directory
  std::string resume;  ///< run file to continue
};

void print_summary(const sim::RunSummary& summary, std::size_t particles, const std::string& path) {
  const sim::StageTimes& t = summary.stage_times;
  const double rate = summary.wall_seconds > 0.0 ? static_cast<double>(summary.steps) * static_cast<double>(particles) /
                                                       summary.wall_seconds
                                                 : 0.0;
  std::printf("run file        %s\n", path.c_str());
  std::printf("simulated       %.4g s in %lld steps, %.1f s wall, %.3g particle-steps/s\n", summary.end_time,
              static_cast<long long>(summary.steps), summary.wall_seconds, rate);
  std::printf("stages          neighbours %.1f s, ball contacts %.1f s, wall contacts %.1f s, integration %.1f s\n",
              t.neighbor_build, t.ball_contacts, t.wall_contacts, t.integration);
  const sim::EnergyBudget& e = summary.energy;
  std::printf("energy          kinetic %.4g J, dissipated %.4g J (dashpots %.3g, friction %.3g, rolling %.3g)\n",
              e.kinetic(), e.dissipated(), e.dissipated_damping, e.dissipated_friction, e.dissipated_rolling);
}

void run_simulate(const SimulateOptions& options, const GlobalOptions& global) {
  sim::RunOptions run;
  run.thread_count = global.threads > 0 ? global.threads : omp_get_max_threads();
  std::unique_ptr<ProgressDisplay> progress;
  double end_time = 0.0;
  run.on_progress = [&](const sim::Engine& engine) { progress->update(engine.time(), engine.step_count()); };

  if (!options.resume.empty()) {
    run.output_path = options.resume;
    {
      const runfile::Reader reader(options.resume);
      end_time = sim::parse_scene(reader.header().scene_text, reader.header().scene_path).duration;
    }
    progress = std::make_unique<ProgressDisplay>(stderr, end_time, ProgressDisplay::detect_mode(stderr));
    const sim::RunSummary summary = sim::resume_run(options.resume, run);
    progress->finish(summary.end_time, summary.steps);
    print_summary(summary, runfile::Reader(options.resume).particles().radius.size(), options.resume);
    return;
  }

  if (options.scene.empty()) throw InputError("simulate: give a scene file, or --resume RUN.h5");
  const ScenePlan plan = plan_scene_file(options.scene);  // bad input ends here with exit code 2
  if (plan.is_lab) {
    throw RunError(fmt::format("simulate {}: lab scenes are planned by `debrislab check`, but the flume builder "
                               "that turns them into particles and walls is not part of this version",
                               options.scene));
  }
  const sim::Scene scene = sim::read_scene_file(options.scene);
  run.output_path =
      options.output.empty() ? std::filesystem::path(options.scene).stem().string() + ".h5" : options.output;
  progress = std::make_unique<ProgressDisplay>(stderr, scene.duration, ProgressDisplay::detect_mode(stderr));
  const sim::RunSummary summary = sim::run_scene(scene, run);
  progress->finish(summary.end_time, summary.steps);
  print_summary(summary, scene.particles.size(), run.output_path);
}

}  // namespace

void add_simulate_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand("simulate",
                                            "Run a scene and write its run file (HDF5, with an XDMF sidecar for "
                                            "ParaView), or continue an interrupted run");
  auto options = std::make_shared<SimulateOptions>();
  command->add_option("scene", options->scene, "scene file (.toml)");
  command->add_option("-o,--output", options->output, "run file to write (default: <scene name>.h5 here)");
  command->add_option("--resume", options->resume,
                      "continue RUN.h5 from its last checkpoint; the result is bitwise the same as an "
                      "uninterrupted run");
  command->callback([options, &global] { run_simulate(*options, global); });
}

}  // namespace debrislab::app
