// debrislab demo: one test group at reduced scale through simulate, render and report.
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/sim/shipped_data.hpp"
#include "lab_pipeline.hpp"

namespace debrislab::app {

void add_demo_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand(
      "demo", "Run the demo: test group 2 of the paper at reduced scale through simulate, render and report");
  auto scene = std::make_shared<std::string>((sim::shipped_scenes_directory() / "demo.toml").string());
  auto output = std::make_shared<std::string>("demo-output");
  command->add_option("--scene", *scene, "the demo scene")->capture_default_str();
  command->add_option("-o,--output", *output, "folder for the run file, figures and the report")
      ->capture_default_str();
  auto overrides = std::make_shared<std::vector<std::string>>();
  add_set_option(command, *overrides);
  command->callback([scene, output, overrides, &global] {
    const ScenePlan plan = plan_scene_file(*scene, *overrides);
    fmt::print("{}", format_plan(plan));
    std::fflush(stdout);
    LabPipelineOptions options;
    options.output = *output;
    options.threads = global.threads;
    options.title = "debrislab demo: test group 2 at reduced scale";
    const std::string index = run_lab_pipeline({plan}, options).report_index;
    fmt::print("demo done: open {}\n", index);
  });
}

}  // namespace debrislab::app
