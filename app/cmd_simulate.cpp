// debrislab simulate: run one scene to a run file, or resume a run file from its last checkpoint.
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "run_stage.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

namespace {

struct SimulateOptions {
  std::string scene;
  std::string output;  ///< run file; default: the scene's name with .h5, in the working directory
  bool output_given = false;
  std::string resume;                  ///< run file to continue
  bool force = false;                  ///< replace an existing run file
  bool json = false;                   ///< the summary as JSON
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  /// plan_identity of the scene a lab or sweep planned for this run (its hidden --planned-scene-hash): the
  /// run is refused when the scene file or a file it reads changed since, rather than run with other input
  /// than planned.
  std::string planned_scene_hash;
};

namespace fs = std::filesystem;

/// Refuses an output that would destroy something: an existing file (unless `force`), anything that is not a
/// regular file, the scene itself, or a name whose XDMF sidecar would be the run file.
void check_output(const std::string& output, const std::string& scene, bool force) {
  if (output.empty()) throw InputError("simulate: -o is empty: expected a run file name such as run.h5");
  const fs::path path(output);
  if (path.extension() == ".xdmf") {
    throw InputError(
        fmt::format("simulate: -o {}: expected a run file name not ending in .xdmf (the run "
                    "file's XDMF sidecar gets that name beside it)",
                    output));
  }
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) return;
  if (fs::equivalent(path, scene, error)) {
    throw InputError(
        fmt::format("simulate: -o {} is the scene file itself: expected another name for the "
                    "run file",
                    output));
  }
  if (!fs::is_regular_file(status)) {
    throw InputError(
        fmt::format("simulate: -o {} exists and is not a regular file: expected a run file name", output));
  }
  if (!force) {
    throw InputError(fmt::format("simulate: {} exists: give another -o, or --force to replace it", output));
  }
}

void run_simulate(const SimulateOptions& options, const GlobalOptions& global) {
  if (!options.resume.empty() &&
      (!options.scene.empty() || options.output_given || !options.overrides.empty())) {
    throw InputError(
        fmt::format("simulate: --resume {} continues that run file as it is: expected no scene file, "
                    "no -o and no --set with it",
                    options.resume));
  }
  if (!options.resume.empty()) {
    if (fs::exists(options.resume)) {
      const auto events = runfile::Reader(options.resume).events();
      if (const auto end = events.find("end"); end != events.end()) {
        if (options.json) {
          const nlohmann::json j = {
              {"run_file", options.resume}, {"resumed", false}, {"events_s", {{"end", end->second}}}};
          fmt::print("{}\n", j.dump());
        } else if (!global.quiet) {
          fmt::print(
              "run file        {} finished at t = {:.6g} s: nothing to resume (the file is left as it is)\n",
              options.resume, end->second);
        }
        return;
      }
    }
    resume_run_file(options.resume, global.threads, {global.quiet, options.json});
    return;
  }
  if (options.scene.empty()) throw InputError("simulate: give a scene file, or --resume RUN.h5");
  const ScenePlan plan = plan_scene_file(options.scene, options.overrides);  // bad input ends here: exit 2
  if (!options.planned_scene_hash.empty() && plan_identity(plan) != options.planned_scene_hash) {
    const std::string what =
        plan.input_files.empty()
            ? std::string("the scene file")
            : fmt::format("the scene file, or a file it reads ({}),", fmt::join(plan.input_files, ", "));
    throw InputError(fmt::format(
        "{}: {} changed after the lab or sweep that runs it read it: a lab or sweep runs its scenes as they "
        "were when it started; run it again for the new contents",
        options.scene, what));
  }
  const std::string output =
      options.output_given ? options.output : fs::path(options.scene).stem().string() + ".h5";
  check_output(output, options.scene, options.force);
  simulate_scene_file(plan, output, global.threads, {global.quiet, options.json});
}

}  // namespace

void add_simulate_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command =
      parent.add_subcommand("simulate",
                            "Run a scene and write its run file (HDF5, with an XDMF sidecar for "
                            "ParaView), or continue an interrupted run");
  auto options = std::make_shared<SimulateOptions>();
  command->add_option("scene", options->scene, "scene file (.toml): a generic DEM scene or a lab scene");
  command->add_option("-o,--output", options->output, "run file to write (default: <scene name>.h5 here)")
      ->each([options](const std::string&) { options->output_given = true; });
  command->add_flag("--force", options->force, "replace the run file if it exists");
  command->add_flag("--json", options->json,
                    "print the run's summary as one JSON object on stdout (no progress display)");
  add_set_option(command, options->overrides);
  command->add_option("--resume", options->resume,
                      "continue RUN.h5 from its last checkpoint; the result is bitwise the same as an "
                      "uninterrupted run");
  // Given by lab and sweep to the runs they start as processes of their own; not for users (no help line).
  command->add_option("--planned-scene-hash", options->planned_scene_hash)->group("");
  command->callback([options, &global] { run_simulate(*options, global); });
}

}  // namespace debrislab::app
