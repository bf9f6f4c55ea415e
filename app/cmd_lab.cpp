// debrislab lab: every stage (simulate, render, report) for a set of scenes.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

void add_lab_command(CLI::App& parent, const GlobalOptions& /*global*/) {
  CLI::App* command = parent.add_subcommand(
      "lab", "Run every stage for a set of scenes: simulate each, render its figures, and write one report");
  auto scenes = std::make_shared<std::vector<std::string>>();
  auto output = std::make_shared<std::string>("lab-output");
  command->add_option("scenes", *scenes, "scene files (.toml), e.g. scenes/group*.toml")->required();
  command->add_option("-o,--output", *output, "folder for run files, figures and the report")
      ->capture_default_str();
  command->callback([scenes, output] {
    double particle_steps = 0.0;
    for (const std::string& scene : *scenes) {
      const ScenePlan plan = plan_scene_file(scene);  // validate them all before any long work
      particle_steps += plan.particle_count * static_cast<double>(plan.steps);
    }
    throw RunError(
        fmt::format("lab: {} scenes are valid (about {:.3g} particle-steps), but running them into "
                    "{} is not built yet: it needs the simulate, render and report stages",
                    scenes->size(), particle_steps, *output));
  });
}

}  // namespace debrislab::app
