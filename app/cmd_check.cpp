// debrislab check: validate scene files and print what each would run, without running anything.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

void add_check_command(CLI::App& parent, const GlobalOptions& /*global*/) {
  CLI::App* command = parent.add_subcommand(
      "check",
      "Validate scene files and print what each would run: particle count, walls, the time step and "
      "the critical step, steps, frames and an estimate of the run time. Exit 2 if any is invalid.");
  auto scenes = std::make_shared<std::vector<std::string>>();
  command->add_option("scenes", *scenes, "scene files (.toml), generic or lab scenes")->required();
  auto overrides = std::make_shared<std::vector<std::string>>();
  add_set_option(command, *overrides);
  command->callback([scenes, overrides] {
    std::size_t failed = 0;
    for (std::size_t i = 0; i < scenes->size(); ++i) {
      const std::string& path = (*scenes)[i];
      try {
        const ScenePlan plan = plan_scene_file(path, *overrides);
        fmt::print("{}{}", i > 0 ? "\n" : "", format_plan(plan));
      } catch (const InputError& error) {
        ++failed;
        fmt::print(stderr, "debrislab check: {}\n", error.what());
      }
    }
    std::fflush(stdout);
    if (failed > 0) {
      throw InputError(fmt::format("{} of {} scene files are invalid (see above)", failed, scenes->size()));
    }
  });
}

}  // namespace debrislab::app
