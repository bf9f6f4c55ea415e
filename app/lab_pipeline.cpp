#include "lab_pipeline.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "report_stage.hpp"
#include "run_stage.hpp"

namespace debrislab::app {

namespace {

namespace fs = std::filesystem;

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

enum class Existing { none, complete, resumable };

/// What an existing run file at `run_path` holds for the scene `scene_path`.
Existing existing_run(const std::string& run_path, const std::string& scene_path) {
  if (!fs::exists(run_path)) return Existing::none;
  try {
    const runfile::Reader reader(run_path);
    if (reader.header().scene_hash != runfile::sha256_hex(file_text(scene_path))) return Existing::none;
    const auto events = reader.events();
    if (events.contains("end")) return Existing::complete;
    if (events.contains("failed")) return Existing::none;
    return reader.has_checkpoint() ? Existing::resumable : Existing::none;
  } catch (const InputError&) {
    return Existing::none;  // not a readable run file: run again
  }
}

}  // namespace

std::string run_lab_pipeline(const std::vector<ScenePlan>& scenes, const LabPipelineOptions& options) {
  const fs::path root(options.output);
  const fs::path runs = root / "runs";
  const fs::path figures = root / "figures";
  fs::create_directories(runs);
  std::vector<std::string> run_paths;
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    const ScenePlan& plan = scenes[k];
    const std::string stem = fs::path(plan.path).stem().string();
    const std::string run_path = (runs / (stem + ".h5")).string();
    fmt::print("[{}/{}] {}\n", k + 1, scenes.size(), plan.path);
    std::fflush(stdout);
    switch (existing_run(run_path, plan.path)) {
      case Existing::complete:
        fmt::print("run file        {} is complete for this scene: kept\n", run_path);
        break;
      case Existing::resumable:
        fmt::print("run file        {} was interrupted: resuming from its checkpoint\n", run_path);
        resume_run_file(run_path, options.threads);
        break;
      case Existing::none:
        simulate_scene_file(plan, run_path, options.threads);
        break;
    }
    const fs::path run_figures = figures / stem;
    fs::remove_all(run_figures);
    render_figure_set(run_path, run_figures.string(), options.figures);
    run_paths.push_back(run_path);
  }
  const fs::path report = root / "report";
  write_report_stage(run_paths, report.string(), figures.string(), options.title);
  return (report / "index.html").string();
}

}  // namespace debrislab::app
