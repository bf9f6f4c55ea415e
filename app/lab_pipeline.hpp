// `debrislab lab` and `debrislab demo`: every stage for a set of scenes, into one folder.
//
//   OUTPUT/runs/<run>.h5 (+ .xdmf)     the run files (<run>: ScenePlan::run_name, or the scene's name)
//   OUTPUT/figures/<scene>/...          each run's figure set (render_stage.hpp)
//   OUTPUT/report/index.html, report.pdf, metrics.json, metrics.csv
//
// A run file that is already complete for the same scene text (its SHA-256) is kept, one with a checkpoint
// is resumed, anything else is run again: an interrupted `lab` picks up where it stopped.
//
// With jobs > 1 the scenes to simulate run side by side first, each in a child process (`debrislab
// simulate`) on threads / jobs threads, its output in OUTPUT/runs/<scene>.log; rendering and the report
// follow. A run is bitwise the same for any thread count, so the run files are those of jobs = 1.
//
// A scene whose simulation fails (a RunError, or an InputError met only once it runs) does not stop the
// others: they are simulated and rendered, and then the lab fails (RunError naming each failed scene and its
// log) without a report, which compares every scene. A new `lab` keeps the complete run files and simulates
// only the failed scenes again.
#pragma once

#include <string>
#include <vector>

#include "render_stage.hpp"
#include "scene_plan.hpp"

namespace debrislab::app {

struct LabPipelineOptions {
  std::string output;
  int threads = 0;  ///< in all; 0: OpenMP's default
  int jobs = 1;     ///< scenes simulated at once
  std::string title;
  FigureSetOptions figures;
  bool render = true;  ///< render each run's figure set
  /// When scenes fail: report the others and return, instead of failing without a report (a sweep).
  bool report_without_failed = false;
};

struct SceneOutcome {
  std::string run_path;
  std::string failure;  ///< empty when its run file is complete
};

struct LabOutcome {
  std::string report_index;          ///< the report's index.html ("" when none was written)
  std::vector<SceneOutcome> scenes;  ///< in the order of the plans
};

/// What a run file holds for a scene: nothing usable (no file, an unreadable one, the run of another scene
/// text, or of other contents of a file the scene reads), a complete run, a run that failed, or one that
/// stopped with a checkpoint to resume from.
enum class RunFileState { none, complete, failed, resumable };

/// The state of the run file at `run_path` for `plan`: its scene text (after the overrides) and the contents
/// of the files it reads (a run file from before they were recorded is judged by its text alone).
RunFileState run_file_state(const std::string& run_path, const ScenePlan& plan);

/// Makes `run_path` a complete run of `plan` in this process: kept when it is one already, resumed from its
/// checkpoint, or simulated. Returns why it failed, "" when it did not.
std::string simulate_or_keep(const ScenePlan& plan, const std::string& run_path, int threads);

/// Runs, renders and reports `scenes` (validated plans; each run is named by ScenePlan::run_name or the
/// scene file's stem).
LabOutcome run_lab_pipeline(const std::vector<ScenePlan>& scenes, const LabPipelineOptions& options);

}  // namespace debrislab::app
