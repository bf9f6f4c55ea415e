// debrislab lab: every stage (simulate, render, report) for a set of scenes.
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lab_pipeline.hpp"

namespace debrislab::app {

void add_lab_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand(
      "lab", "Run every stage for a set of scenes: simulate each, render its figures, and write one report");
  auto scenes = std::make_shared<std::vector<std::string>>();
  auto options = std::make_shared<LabPipelineOptions>();
  options->output = "lab-output";
  options->title = "debrislab experiment report";
  command->add_option("scenes", *scenes, "scene files (.toml), e.g. scenes/group*.toml")->required();
  command->add_option("-o,--output", options->output, "folder for run files, figures and the report")
      ->capture_default_str();
  command->add_option("--title", options->title, "title of the report")->capture_default_str();
  command
      ->add_option(
          "-j,--jobs", options->jobs,
          "scenes simulated at once, each in its own process on --threads / jobs threads, with its log "
          "in OUTPUT/runs/<scene>.log; the run files are the same as with one job")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  auto overrides = std::make_shared<std::vector<std::string>>();
  add_set_option(command, *overrides);
  command->callback([scenes, options, overrides, &global] {
    std::vector<ScenePlan> plans;
    for (const std::string& scene : *scenes)
      plans.push_back(plan_scene_file(scene, *overrides));  // all valid first
    LabPipelineOptions run = *options;
    run.threads = global.threads;
    run_lab_pipeline(plans, run);
  });
}

}  // namespace debrislab::app
