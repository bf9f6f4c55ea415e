// debrislab check: validate scene files and print what each would run, without running anything.
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

namespace {

/// A plan as JSON: what the text plan says, in SI units.
nlohmann::json plan_json(const ScenePlan& plan) {
  return {{"scene", plan.path},
          {"valid", true},
          {"lab", plan.is_lab},
          {"particles", plan.particle_count},
          {"particles_estimated", plan.is_lab},
          {"critical_step_s", plan.critical_step},
          {"critical_radius_m", plan.critical_radius},
          {"time_step_s", plan.time_step},
          {"time_step_automatic", plan.time_step_automatic},
          {"safety_factor", plan.safety_factor},
          {"duration_s", plan.duration},
          {"steps", plan.steps},
          {"settle_steps", plan.settle_steps},
          {"regular_frames", plan.regular_frames},
          {"high_speed_frames", plan.high_speed_frames},
          {"estimated_run_s", plan.estimated_run_seconds},
          {"gradation_curve",
           plan.gradation_curve.empty() ? nlohmann::json() : nlohmann::json(plan.gradation_curve)}};
}

}  // namespace

void add_check_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand(
      "check",
      "Validate scene files and print what each would run: particle count, walls, the time step and "
      "the critical step, steps, frames and an estimate of the run time. Exit 2 if any is invalid.");
  auto scenes = std::make_shared<std::vector<std::string>>();
  command->add_option("scenes", *scenes, "scene files (.toml), generic or lab scenes")->required();
  auto overrides = std::make_shared<std::vector<std::string>>();
  add_set_option(command, *overrides);
  auto json = std::make_shared<bool>(false);
  command->add_flag(
      "--json", *json,
      "print one JSON object a line: per scene its plan, or its error (exit 2 if any is invalid)");
  command->callback([scenes, overrides, json, &global] {
    std::size_t failed = 0;
    for (std::size_t i = 0; i < scenes->size(); ++i) {
      const std::string& path = (*scenes)[i];
      try {
        const ScenePlan plan = plan_scene_file(path, *overrides);
        if (*json) {
          fmt::print("{}\n", plan_json(plan).dump());
        } else if (!global.quiet) {
          fmt::print("{}{}", i > 0 ? "\n" : "", format_plan(plan));
        }
      } catch (const InputError& error) {
        ++failed;
        if (*json)
          fmt::print("{}\n",
                     nlohmann::json{{"scene", path}, {"valid", false}, {"error", error.what()}}.dump());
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
