#include "lab_pipeline.hpp"

#include <fcntl.h>
#include <omp.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "report_stage.hpp"
#include "run_stage.hpp"
#include "stop_signals.hpp"

namespace debrislab::app {

namespace {

namespace fs = std::filesystem;

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

enum class Existing { none, complete, resumable, simulated_side_by_side };

/// What lab does with an existing run file: keeps a complete one, resumes one with a checkpoint, runs the
/// scene again otherwise (a failed run included).
Existing existing_run(const std::string& run_path, const ScenePlan& plan) {
  switch (run_file_state(run_path, plan)) {
    case RunFileState::complete:
      return Existing::complete;
    case RunFileState::resumable:
      return Existing::resumable;
    case RunFileState::none:
    case RunFileState::failed:
      break;
  }
  return Existing::none;
}

/// One scene of the lab: where its run file goes and what is there already.
struct LabScene {
  const ScenePlan* plan = nullptr;
  std::string stem;
  std::string run_path;
  Existing existing = Existing::none;
  std::string failure;  // why its simulation failed; empty while it has not
};

/// The command line of a child process that simulates (or resumes) one scene on `threads` threads; its
/// first word names the program for the messages (spawn_logged runs this very program).
std::vector<std::string> simulate_command(const LabScene& scene, int threads) {
  std::error_code unnamed;
  std::string program = fs::read_symlink("/proc/self/exe", unnamed).string();
  if (program.empty()) program = "debrislab";
  std::vector<std::string> argv = {program, "--threads", std::to_string(threads), "simulate"};
  if (scene.existing == Existing::resumable) {
    argv.insert(argv.end(), {"--resume", scene.run_path});
  } else {
    // lab decided to simulate the scene again: its old run file, if any, is replaced.
    argv.insert(argv.end(), {scene.plan->path, "-o", scene.run_path, "--force"});
    for (const std::string& o : scene.plan->overrides) argv.insert(argv.end(), {"--set", o});
    // The child reads the scene file and the files it reads again: it must find them as this process
    // planned them.
    argv.insert(argv.end(), {"--planned-scene-hash", plan_identity(*scene.plan)});
  }
  return argv;
}

/// Starts this program again with the arguments `argv` (argv[0] names it), its stdout and stderr going to
/// the file `log`; returns its process id. It executes /proc/self/exe, the program this process runs: a
/// build that replaced the file meanwhile (whose path then names a deleted file) does not stop a lab, and
/// all its runs are simulated by one program.
pid_t spawn_logged(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) throw RunError(fmt::format("lab: cannot start '{}': {}", args[0], std::strerror(error)));
  return pid;
}

/// The summary a `simulate` child printed (from its "run file" line on), without its progress lines.
std::string summary_in_log(const std::string& log) {
  const std::string text = file_text(log);
  const std::size_t line = text.rfind("\nrun file ");
  if (line != std::string::npos) return text.substr(line + 1);
  return text.starts_with("run file ") ? text : std::string();
}

/// The last line of `log` that is not empty: a failed child's error.
std::string last_line(const std::string& log) {
  std::string text = file_text(log);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text.substr(text.rfind('\n') + 1);
}

/// Simulates `pending` in child processes, `jobs` at a time with `threads_per_job` threads each, longest
/// (estimated) first so that the last to start are the short ones. Each child's output goes to
/// runs/<scene>.log; its summary is printed when it ends. A scene that fails gets its failure; the others
/// run on to the end.
void simulate_side_by_side(std::vector<LabScene*> pending, int jobs, int threads_per_job,
                           const fs::path& runs) {
  std::stable_sort(pending.begin(), pending.end(), [](const LabScene* a, const LabScene* b) {
    return a->plan->estimated_run_seconds > b->plan->estimated_run_seconds;
  });
  fmt::print("simulating {} scenes, {} at a time on {} thread{} each; logs in {}\n", pending.size(), jobs,
             threads_per_job, threads_per_job == 1 ? "" : "s", runs.string());
  std::fflush(stdout);
  using Clock = std::chrono::steady_clock;
  struct Running {
    LabScene* scene;
    std::string log;
    Clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::size_t next = 0;
  // SIGINT or SIGTERM: no new run starts, the running ones get the signal too (a Ctrl-C at the terminal
  // reached them already) and checkpoint, and once all have ended the lab stops, resumable.
  catch_stop_signals();
  int forwarded = 0;
  while (next < pending.size() || !running.empty()) {
    const int stop = stop_signal()->load();
    if (stop != 0 && forwarded == 0) {
      for (const auto& [pid, run] : running) kill(pid, stop);
      forwarded = stop;
      next = pending.size();
    }
    if (stop != 0 && running.empty()) break;
    while (next < pending.size() && running.size() < static_cast<std::size_t>(jobs)) {
      LabScene& scene = *pending[next++];
      const std::string log = (runs / (scene.stem + ".log")).string();
      pid_t pid = 0;
      try {
        pid = spawn_logged(simulate_command(scene, threads_per_job), log);
      } catch (const RunError& error) {  // this scene fails; the running ones and the rest go on
        scene.failure = fmt::format("{} ({})", scene.plan->path, error.what());
        fmt::print("failed          {}: {}\n", scene.plan->path, error.what());
        std::fflush(stdout);
        continue;
      }
      running.emplace(pid, Running{&scene, log, Clock::now()});
      fmt::print("started         {}{} (log {})\n", scene.plan->path,
                 scene.existing == Existing::resumable ? ", resuming its run file" : "", log);
      std::fflush(stdout);
    }
    // Polled, so that a signal is seen while the children run (the handler restarts a blocking wait).
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw RunError(fmt::format("lab: waiting for the simulations: {}", std::strerror(errno)));
    }
    const auto found = running.find(pid);
    if (found == running.end()) continue;
    const Running done = found->second;
    running.erase(found);
    LabScene& scene = *done.scene;
    const double minutes = std::chrono::duration<double>(Clock::now() - done.start).count() / 60.0;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      scene.existing = Existing::simulated_side_by_side;
      fmt::print("finished        {} in {:.1f} min\n{}", scene.plan->path, minutes, summary_in_log(done.log));
    } else if (forwarded != 0 && WIFEXITED(status) && WEXITSTATUS(status) == 128 + forwarded) {
      fmt::print("interrupted     {} after {:.1f} min: {}\n", scene.plan->path, minutes, last_line(done.log));
    } else {
      const std::string how = WIFEXITED(status) ? fmt::format("exit code {}", WEXITSTATUS(status))
                                                : fmt::format("signal {}", WTERMSIG(status));
      scene.failure =
          fmt::format("{} ({}: {}; see {})", scene.plan->path, how, last_line(done.log), done.log);
      fmt::print("failed          {} after {:.1f} min: {}; its log: {}\n", scene.plan->path, minutes, how,
                 done.log);
    }
    std::fflush(stdout);
  }
  if (forwarded != 0) {
    throw Interrupted(forwarded, fmt::format("lab stopped by signal {}: the runs it interrupted keep their "
                                             "checkpoints, and the same command resumes them",
                                             forwarded));
  }
}

// The figures a lab renders into a folder are listed in a manifest there, and only those are removed before
// the folder is rendered again: files a user put there stay.
constexpr const char* kManifest = ".debrislab-made";

std::set<fs::path> files_under(const fs::path& folder) {
  std::set<fs::path> files;
  std::error_code error;
  for (auto it = fs::recursive_directory_iterator(folder, error); !error && it != fs::end(it);
       it.increment(error)) {
    if (it->is_regular_file(error)) files.insert(fs::relative(it->path(), folder, error));
  }
  return files;
}

/// Lists the files under `folder` that were not there `before`: those the lab made.
void write_manifest(const fs::path& folder, const std::set<fs::path>& before) {
  std::ofstream out(folder / kManifest, std::ios::trunc);
  for (const fs::path& file : files_under(folder)) {
    if (!before.contains(file) && file != kManifest) out << file.string() << '\n';
  }
  out.close();
  if (!out) throw RunError(fmt::format("lab: cannot write {}", (folder / kManifest).string()));
}

/// Removes the files the manifest of `folder` lists (each inside the folder), the manifest, and the folder
/// when nothing else is left in it.
void remove_made_files(const fs::path& folder) {
  std::ifstream in(folder / kManifest);
  if (!in) return;
  const fs::path root = fs::weakly_canonical(folder);
  std::string line;
  std::error_code error;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const fs::path file = fs::weakly_canonical(folder / line, error);
    const auto [end, inside] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
    if (!error && end == root.end() && inside != file.end()) fs::remove(file, error);
  }
  fs::remove(folder / kManifest, error);
  if (fs::is_empty(folder, error)) fs::remove(folder, error);
}

/// Simulates or resumes `scene` in this process; a run that fails gets its failure.
void simulate_here(LabScene& scene, int threads) {
  try {
    if (scene.existing == Existing::resumable) {
      fmt::print("run file        {} was interrupted: resuming from its checkpoint\n", scene.run_path);
      resume_run_file(scene.run_path, threads);
    } else {
      simulate_scene_file(*scene.plan, scene.run_path, threads);
    }
  } catch (const std::runtime_error& error) {  // RunError, or InputError (a child's exit 2 with --jobs)
    scene.failure = fmt::format("{} ({})", scene.plan->path, error.what());
    fmt::print("failed          {}\n", error.what());
  }
}

}  // namespace

RunFileState run_file_state(const std::string& run_path, const ScenePlan& plan) {
  if (!fs::exists(run_path)) return RunFileState::none;
  try {
    const runfile::Reader reader(run_path);
    const runfile::Header& header = reader.header();
    if (header.scene_hash != runfile::sha256_hex(plan.text)) return RunFileState::none;
    if (header.input_files && !runfile::same_input_contents(*header.input_files, plan.input_record)) {
      return RunFileState::none;
    }
    const auto events = reader.events();
    if (events.contains("end")) return RunFileState::complete;
    if (events.contains("failed")) return RunFileState::failed;
    return reader.has_checkpoint() ? RunFileState::resumable : RunFileState::none;
  } catch (const InputError&) {
    return RunFileState::none;  // not a readable run file
  }
}

std::string simulate_or_keep(const ScenePlan& plan, const std::string& run_path, int threads) {
  LabScene scene;
  scene.plan = &plan;
  scene.run_path = run_path;
  scene.existing = existing_run(run_path, plan);
  if (scene.existing == Existing::complete) {
    fmt::print("run file        {} is complete for this scene: kept\n", run_path);
    return {};
  }
  fs::create_directories(fs::path(run_path).parent_path());
  simulate_here(scene, threads);
  return scene.failure;
}

LabOutcome run_lab_pipeline(const std::vector<ScenePlan>& scenes, const LabPipelineOptions& options) {
  const fs::path root(options.output);
  const fs::path runs = root / "runs";
  const fs::path figures = root / "figures";
  std::vector<LabScene> lab(scenes.size());
  std::map<std::string, std::string>
      stems;  // run files are named by the scene's stem: two must not share one
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    if (!scenes[k].is_lab) {
      throw InputError(fmt::format(
          "{}: a generic scene, not a lab scene (no [lab] table): the lab's figures, metrics and the paper's "
          "claims are defined for the flume; run it with `debrislab simulate` and look at it with `debrislab "
          "render` or in ParaView",
          scenes[k].path));
    }
    lab[k].plan = &scenes[k];
    lab[k].stem = scenes[k].run_name.empty() ? fs::path(scenes[k].path).stem().string() : scenes[k].run_name;
    if (lab[k].stem.empty() || lab[k].stem == "." || lab[k].stem == "..") {
      throw InputError(
          fmt::format("lab: the scene {} has the name '{}', which cannot name its run file and its "
                      "figure folder: expected a scene file name such as group2.toml",
                      scenes[k].path, lab[k].stem));
    }
    lab[k].run_path = (runs / (lab[k].stem + ".h5")).string();
    lab[k].existing = existing_run(lab[k].run_path, scenes[k]);
    const auto [it, fresh] = stems.emplace(lab[k].stem, scenes[k].path);
    if (!fresh) {
      throw InputError(
          fmt::format("lab: the scenes {} and {} would both write {}: give scene files different names",
                      it->second, scenes[k].path, lab[k].run_path));
    }
  }

  fs::create_directories(runs);
  const int jobs = std::max(1, options.jobs);
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  std::vector<LabScene*> pending;
  for (LabScene& scene : lab) {
    if (scene.existing != Existing::complete) pending.push_back(&scene);
  }
  if (jobs > 1 && pending.size() > 1) {
    const int side_by_side = std::min(jobs, static_cast<int>(pending.size()));
    simulate_side_by_side(pending, side_by_side, std::max(1, threads / side_by_side), runs);
  }

  LabOutcome outcome;
  std::vector<std::string> run_paths, failures;
  for (std::size_t k = 0; k < lab.size(); ++k) {
    LabScene& scene = lab[k];
    fmt::print("[{}/{}] {}{}\n", k + 1, lab.size(), scene.plan->path,
               scene.plan->run_name.empty() ? "" : " as " + scene.plan->run_name);
    std::fflush(stdout);
    switch (scene.existing) {
      case Existing::complete:
        fmt::print("run file        {} is complete for this scene: kept\n", scene.run_path);
        break;
      case Existing::simulated_side_by_side:
        fmt::print("run file        {} (simulated above)\n", scene.run_path);
        break;
      case Existing::resumable:
      case Existing::none:
        if (scene.failure.empty()) simulate_here(scene, options.threads);
        break;
    }
    outcome.scenes.push_back({scene.run_path, scene.failure});
    const fs::path run_figures = figures / scene.stem;
    remove_made_files(run_figures);  // a failed run's old figures would show another run
    if (!scene.failure.empty()) {
      fmt::print("not rendered    its simulation failed\n");
      failures.push_back(scene.failure);
      continue;
    }
    run_paths.push_back(scene.run_path);
    if (!options.render) continue;
    const std::set<fs::path> before = files_under(run_figures);
    render_figure_set(scene.run_path, run_figures.string(), options.figures);
    write_manifest(run_figures, before);
  }
  if (!failures.empty() && options.report_without_failed) {
    if (!run_paths.empty()) {
      const fs::path report = root / "report";
      write_report_stage(run_paths, report.string(),
                         {options.render ? figures.string() : std::string(), options.title});
      outcome.report_index = (report / "index.html").string();
    }
    return outcome;
  }
  if (!failures.empty()) {
    std::string list;
    for (const std::string& f : failures) list += (list.empty() ? "" : "; ") + f;
    throw RunError(
        fmt::format("lab: {} of {} scenes failed: {}. The others' run files are complete and their "
                    "figures are in {}; no report was written (it compares every scene). A new `lab` "
                    "keeps the complete run files and simulates the failed scenes again",
                    failures.size(), lab.size(), list, figures.string()));
  }
  const fs::path report = root / "report";
  write_report_stage(run_paths, report.string(),
                     {options.render ? figures.string() : std::string(), options.title});
  outcome.report_index = (report / "index.html").string();
  return outcome;
}

}  // namespace debrislab::app
