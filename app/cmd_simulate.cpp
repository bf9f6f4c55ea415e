// debrislab simulate: run one scene to a run file, or resume a run file from its last checkpoint.
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "run_stage.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

namespace {

struct SimulateOptions {
  std::string scene;
  std::string output;  ///< run file; default: the scene's name with .h5, in the working directory
  std::string resume;  ///< run file to continue
};

void run_simulate(const SimulateOptions& options, const GlobalOptions& global) {
  if (!options.resume.empty()) {
    resume_run_file(options.resume, global.threads);
    return;
  }
  if (options.scene.empty()) throw InputError("simulate: give a scene file, or --resume RUN.h5");
  const ScenePlan plan = plan_scene_file(options.scene);  // bad input ends here with exit code 2
  const std::string output =
      options.output.empty() ? std::filesystem::path(options.scene).stem().string() + ".h5" : options.output;
  simulate_scene_file(plan, output, global.threads);
}

}  // namespace

void add_simulate_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand("simulate",
                                            "Run a scene and write its run file (HDF5, with an XDMF sidecar for "
                                            "ParaView), or continue an interrupted run");
  auto options = std::make_shared<SimulateOptions>();
  command->add_option("scene", options->scene, "scene file (.toml): a generic DEM scene or a lab scene");
  command->add_option("-o,--output", options->output, "run file to write (default: <scene name>.h5 here)");
  command->add_option("--resume", options->resume,
                      "continue RUN.h5 from its last checkpoint; the result is bitwise the same as an "
                      "uninterrupted run");
  command->callback([options, &global] { run_simulate(*options, global); });
}

}  // namespace debrislab::app
