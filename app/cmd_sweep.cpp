// debrislab sweep: a parameter study. A sweep file names base scenes and axes (a list of values per scene
// key); every point (a base scene with one value of each axis: all combinations, or the axes side by side
// with `combine = "zip"`) is one run, named by its values, simulated as `lab` simulates (side by side with
// --jobs, resumable, a finished run kept), listed in DIR/sweep.csv with its status, and reported together:
// runs that differ only by seed are pooled in the claims.
//
//   [sweep]
//   title = "Start-up angle, three seeds"
//   scenes = ["../scenes/group2.toml"]      # relative to the sweep file
//   combine = "factorial"                   # or "zip"
//   [sweep.axes]
//   "lab.test_group" = [2, 5]
//   "lab.seed" = [1, 2, 3]
#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "debrislab/report/charts.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "debrislab/sim/run_file.hpp"
#include "lab_pipeline.hpp"
#include "mpi_queue.hpp"
#include "report_stage.hpp"
#include "scene_plan.hpp"
#include "stop_signals.hpp"

namespace debrislab::app {

namespace {

namespace fs = std::filesystem;
using report::csv_field;

struct SweepOptions {
  std::string file;
  std::string output = "sweep-output";
  int jobs = 1;
  bool retry_failed = false;
  bool figures = false;
};

struct Axis {
  std::string key;
  std::vector<std::string> values;  ///< as TOML value text, for --set
  std::vector<std::string> labels;  ///< as they name a run
};

struct Sweep {
  std::string title;
  std::vector<std::string> scenes;
  std::vector<Axis> axes;
  bool zip = false;
};

struct Point {
  std::string name;
  std::string scene;
  std::vector<std::string> values;  ///< one an axis, as TOML value text
  sim::SceneOverrides overrides;
  std::string status;   ///< complete, failed, invalid, not retried
  std::string message;  ///< why it failed
  std::string run_path;
  double wall_seconds = -1.0;
};

[[noreturn]] void fail(const std::string& path, const toml::node* node, const std::string& message) {
  const int line = node != nullptr ? static_cast<int>(node->source().begin.line) : 0;
  throw InputError(fmt::format("{}:{}: {}", path, line, message));
}

/// A value as --set takes it, and as it names a run ("2.5", "coarse", "0_1").
std::pair<std::string, std::string> value_text(const std::string& path, const toml::node& value) {
  std::ostringstream toml_text;
  std::string label;
  if (const auto* s = value.as_string()) {
    toml_text << toml::value<std::string>(s->get());
    label = s->get();
  } else if (const auto* a = value.as_array()) {
    toml_text << *a;
    for (std::size_t k = 0; k < a->size(); ++k)
      label += (k > 0 ? "_" : "") + value_text(path, *a->get(k)).second;
  } else if (const auto* i = value.as_integer()) {
    toml_text << *i;
    label = toml_text.str();
  } else if (const auto* f = value.as_floating_point()) {
    // The shortest text that reads back as the same double, and stays a TOML float.
    std::string text = fmt::format("{}", f->get());
    if (text.find_first_of(".eEni") == std::string::npos) text += ".0";
    toml_text << text;
    label = text;
  } else if (const auto* b = value.as_boolean()) {
    toml_text << *b;
    label = toml_text.str();
  } else {
    fail(path, &value, "an axis value is a number, a string, a boolean or an array of them");
  }
  return {toml_text.str(), label};
}

Sweep read_sweep(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& error) {
    throw InputError(fmt::format("{}:{}: {}", path, error.source().begin.line, error.description()));
  }
  const toml::table* sweep_table = root["sweep"].as_table();
  if (sweep_table == nullptr) fail(path, nullptr, "missing table [sweep]: expected scenes and [sweep.axes]");
  for (const auto& [key, node] : root) {
    if (key.str() != "sweep")
      fail(path, &node, fmt::format("unknown table or key '{}': expected [sweep] alone", key.str()));
  }
  Sweep sweep;
  const fs::path folder = fs::path(path).parent_path();
  for (const auto& [key, node] : *sweep_table) {
    const std::string name(key.str());
    if (name == "title") {
      if (!node.is_string()) fail(path, &node, "[sweep] key 'title': expected a string");
      sweep.title = node.as_string()->get();
    } else if (name == "scenes") {
      const toml::array* scenes = node.as_array();
      if (scenes == nullptr || scenes->empty())
        fail(path, &node, "[sweep] key 'scenes': expected a list of scene files");
      for (const toml::node& scene : *scenes) {
        if (!scene.is_string())
          fail(path, &scene, "[sweep] key 'scenes': expected scene file names (strings)");
        const fs::path file(scene.as_string()->get());
        sweep.scenes.push_back((file.is_absolute() ? file : folder / file).lexically_normal().string());
      }
    } else if (name == "combine") {
      const std::string combine = node.is_string() ? node.as_string()->get() : std::string();
      if (combine != "factorial" && combine != "zip") {
        fail(path, &node,
             "[sweep] key 'combine': expected \"factorial\" (every combination) or \"zip\" (side by side)");
      }
      sweep.zip = combine == "zip";
    } else if (name == "axes") {
      const toml::table* axes = node.as_table();
      if (axes == nullptr) fail(path, &node, "[sweep] key 'axes': expected a table [sweep.axes]");
      for (const auto& [axis_key, values] : *axes) {
        const toml::array* list = values.as_array();
        if (list == nullptr || list->empty()) {
          fail(path, &values,
               fmt::format("[sweep.axes] key '{}': expected a list of values", axis_key.str()));
        }
        Axis axis{std::string(axis_key.str()), {}, {}};
        for (const toml::node& value : *list) {
          auto [text, label] = value_text(path, value);
          axis.values.push_back(text);
          axis.labels.push_back(label);
        }
        sweep.axes.push_back(std::move(axis));
      }
      // In the file's order (a TOML table iterates by key).
      std::stable_sort(sweep.axes.begin(), sweep.axes.end(), [&](const Axis& a, const Axis& b) {
        return axes->get(a.key)->source().begin.line < axes->get(b.key)->source().begin.line;
      });
    } else {
      fail(path, &node,
           fmt::format("[sweep]: unknown key '{}': expected title, scenes, combine or axes", name));
    }
  }
  if (sweep.scenes.empty()) fail(path, sweep_table, "[sweep]: missing key 'scenes'");
  if (sweep.zip) {
    for (const Axis& axis : sweep.axes) {
      if (axis.values.size() != sweep.axes.front().values.size()) {
        fail(path, sweep_table,
             fmt::format("combine = \"zip\" pairs the axes value by value: '{}' has {} values, '{}' has {}",
                         axis.key, axis.values.size(), sweep.axes.front().key,
                         sweep.axes.front().values.size()));
      }
    }
  }
  return sweep;
}

std::string file_name_part(const std::string& text) {
  std::string part;
  for (const char c : text)
    part += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '_';
  return part;
}

/// The points of the sweep: each scene with each combination of the axes' values, named by the scene's stem
/// and each axis's last key part and value ("group2_start_angle_deg-50_seed-3").
std::vector<Point> sweep_points(const Sweep& sweep) {
  std::vector<std::vector<std::size_t>> combinations;
  if (sweep.axes.empty()) {
    combinations.emplace_back();
  } else if (sweep.zip) {
    for (std::size_t k = 0; k < sweep.axes.front().values.size(); ++k) {
      combinations.emplace_back(sweep.axes.size(), k);
    }
  } else {
    std::vector<std::size_t> index(sweep.axes.size(), 0);
    for (;;) {
      combinations.push_back(index);
      std::size_t a = sweep.axes.size();
      while (a > 0 && ++index[a - 1] == sweep.axes[a - 1].values.size()) index[--a] = 0;
      if (a == 0) break;
    }
  }
  std::vector<Point> points;
  for (const std::string& scene : sweep.scenes) {
    for (const auto& combination : combinations) {
      Point p;
      p.scene = scene;
      p.name = fs::path(scene).stem().string();
      for (std::size_t a = 0; a < sweep.axes.size(); ++a) {
        const Axis& axis = sweep.axes[a];
        const std::string& value = axis.values[combination[a]];
        p.values.push_back(value);
        p.overrides.push_back(axis.key + "=" + value);
        const std::string last = axis.key.substr(axis.key.rfind('.') + 1);
        p.name += "_" + file_name_part(last) + "-" + file_name_part(axis.labels[combination[a]]);
      }
      points.push_back(std::move(p));
    }
  }
  return points;
}

/// The fields of one CSV line (RFC 4180 quoting, no line breaks inside fields).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (c == '"' && quoted && k + 1 < line.size() && line[k + 1] == '"') {
      field += '"';
      ++k;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

/// The statuses an earlier sweep into the same folder recorded, by point name.
std::map<std::string, std::string> earlier_statuses(const fs::path& manifest) {
  std::map<std::string, std::string> statuses;
  std::ifstream in(manifest);
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = csv_fields(line);
    if (header.empty()) {
      header = fields;
      continue;
    }
    const auto status = std::find(header.begin(), header.end(), "status");
    if (status == header.end() || fields.size() != header.size()) continue;
    statuses[fields[0]] = fields[static_cast<std::size_t>(status - header.begin())];
  }
  return statuses;
}

void write_manifest(const fs::path& path, const Sweep& sweep, const std::vector<Point>& points) {
  std::string text = "point,scene";
  for (const Axis& axis : sweep.axes) text += fmt::format(",{}", csv_field(axis.key));
  text += ",run_file,status,wall_time_s,message\n";
  for (const Point& p : points) {
    text += fmt::format("{},{}", csv_field(p.name), csv_field(p.scene));
    for (const std::string& value : p.values) text += fmt::format(",{}", csv_field(value));
    text +=
        fmt::format(",{},{},{},{}\n", csv_field(p.run_path), p.status,
                    p.wall_seconds >= 0.0 ? fmt::format("{:.1f}", p.wall_seconds) : "", csv_field(p.message));
  }
  write_output_file(path.string(), text, "sweep manifest");
}

/// A sweep's points and the plans of those to run (the others invalid, or failed before and not retried).
struct Study {
  std::string title;  ///< of the report
  Sweep sweep;
  std::vector<Point> points;
  std::vector<ScenePlan> plans;
  std::vector<Point*> planned;  ///< the point of each plan
  fs::path manifest;
};

/// Reads the sweep and plans its points; messages about invalid points only when `speak`.
Study plan_study(const SweepOptions& options, bool speak) {
  Study study;
  study.sweep = read_sweep(options.file);
  study.title = study.sweep.title.empty() ? "debrislab sweep " + fs::path(options.file).stem().string()
                                          : study.sweep.title;
  study.points = sweep_points(study.sweep);
  const fs::path root(options.output);
  study.manifest = root / "sweep.csv";
  const std::map<std::string, std::string> earlier = earlier_statuses(study.manifest);
  std::map<std::string, std::string> names;
  for (Point& p : study.points) {
    if (const auto [it, fresh] = names.emplace(p.name, p.scene); !fresh) {
      throw InputError(fmt::format("{}: two points are both named {}: give the scenes different names",
                                   options.file, p.name));
    }
    p.run_path = (root / "runs" / (p.name + ".h5")).string();
    if (const auto before = earlier.find(p.name);
        before != earlier.end() && before->second == "failed" && !options.retry_failed) {
      p.status = "failed";
      p.message = "failed in an earlier sweep; not run again without --retry-failed";
      continue;
    }
    try {
      ScenePlan plan = plan_scene_file(p.scene, p.overrides);
      plan.run_name = p.name;
      study.plans.push_back(std::move(plan));
      study.planned.push_back(&p);
    } catch (const InputError& error) {
      p.status = "invalid";  // a point with a bad value fails alone
      p.message = error.what();
      if (speak) fmt::print(stderr, "debrislab sweep: {}: {}\n", p.name, error.what());
    }
  }
  return study;
}

LabPipelineOptions report_options(const SweepOptions& options, const GlobalOptions& global,
                                  const Study& study) {
  LabPipelineOptions lab;
  lab.output = options.output;
  lab.threads = global.threads;
  lab.jobs = options.jobs;
  lab.title = study.title;
  lab.render = options.figures;
  lab.report_without_failed = true;
  return lab;
}

/// Each complete point's metrics as the report's metrics.csv has them: column "id [unit]" -> value text.
struct Results {
  std::vector<std::string> columns;                                  ///< in the report's order
  std::map<std::string, std::map<std::string, std::string>> by_run;  ///< run file -> column -> value
  std::map<std::string, std::string> seeds;                          ///< run file -> seed
};

/// OUT/results.csv: one row a complete point (its name, run file, every swept value, seed) with every metric
/// of the report's metrics.csv as a column "id [unit]".
Results write_results(const Study& study, const std::string& report_index) {
  Results results;
  const fs::path metrics = fs::path(report_index).parent_path() / "metrics.csv";
  std::ifstream in(metrics);
  std::string line;
  if (!std::getline(in, line)) return results;
  const std::vector<std::string> header = csv_fields(line);
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t run_file = column("run_file"), seed = column("seed"), metric = column("metric"),
                    unit = column("unit"), value = column("value");
  std::vector<std::string>& metric_columns = results.columns;
  auto& by_run = results.by_run;
  auto& seeds = results.seeds;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = csv_fields(line);
    if (f.size() != header.size()) continue;
    const std::string name = f[metric] + " [" + f[unit] + "]";
    if (std::find(metric_columns.begin(), metric_columns.end(), name) == metric_columns.end()) {
      metric_columns.push_back(name);
    }
    by_run[f[run_file]][name] = f[value];
    seeds[f[run_file]] = f[seed];
  }
  std::string text = "point,run_file";
  for (const Axis& axis : study.sweep.axes) text += fmt::format(",{}", csv_field(axis.key));
  text += ",seed";
  for (const std::string& name : metric_columns) text += fmt::format(",{}", csv_field(name));
  text += "\n";
  for (const Point& p : study.points) {
    const auto run = by_run.find(p.run_path);
    if (p.status != "complete" || run == by_run.end()) continue;
    text += fmt::format("{},{}", csv_field(p.name), csv_field(p.run_path));
    for (const std::string& v : p.values) text += fmt::format(",{}", csv_field(v));
    text += fmt::format(",{}", seeds[p.run_path]);
    for (const std::string& name : metric_columns) {
      const auto found = run->second.find(name);
      text += fmt::format(",{}", found == run->second.end() ? std::string() : found->second);
    }
    text += "\n";
  }
  const fs::path path = study.manifest.parent_path() / "results.csv";
  write_output_file(path.string(), text, "sweep results");
  fmt::print("results         {}\n", path.string());
  return results;
}

/// The metrics worth plotting against a swept parameter.
constexpr std::array<const char*, 9> kChartedMetrics = {"time_enter_valley_s",
                                                        "time_accumulation_complete_s",
                                                        "centroid_x_m",
                                                        "opposite_bank_reach_m",
                                                        "max_thickness_m",
                                                        "deposit_width_m",
                                                        "front_back_diameter_ratio",
                                                        "surface_bottom_diameter_ratio",
                                                        "beyond_mass_share"};

bool is_seed_axis(const Axis& axis) {
  return axis.key == "seed" || axis.key.ends_with(".seed");
}

/// For each numeric swept parameter with two values or more, each charted metric against it: the mean over
/// the seeds with their sample standard deviation as error bars, one line for each combination of the other
/// swept parameters (and scene). Written into `folder`; returns how many.
int draw_sweep_charts(const Study& study, const Results& results, const fs::path& folder) {
  int drawn = 0;
  for (std::size_t a = 0; a < study.sweep.axes.size(); ++a) {
    const Axis& axis = study.sweep.axes[a];
    if (is_seed_axis(axis)) continue;
    std::vector<double> xs;
    bool numeric = true;
    for (const std::string& v : axis.values) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      numeric = numeric && end != v.c_str() && *end == '\0';
      xs.push_back(x);
    }
    if (!numeric || std::set<double>(xs.begin(), xs.end()).size() < 2) continue;
    for (const char* metric : kChartedMetrics) {
      const std::string prefix = std::string(metric) + " [";
      const auto column = std::find_if(results.columns.begin(), results.columns.end(),
                                       [&](const std::string& c) { return c.starts_with(prefix); });
      if (column == results.columns.end()) continue;
      // series (the scene and the other non-seed values) -> x -> the seeds' values
      std::map<std::string, std::map<double, std::vector<double>>> samples;
      for (const Point& p : study.points) {
        const auto run = results.by_run.find(p.run_path);
        if (p.status != "complete" || run == results.by_run.end()) continue;
        const auto value = run->second.find(*column);
        if (value == run->second.end() || value->second.empty()) continue;
        std::string series = fs::path(p.scene).stem().string();
        for (std::size_t b = 0; b < study.sweep.axes.size(); ++b) {
          if (b == a || is_seed_axis(study.sweep.axes[b])) continue;
          series += fmt::format(", {}={}", study.sweep.axes[b].key, p.values[b]);
        }
        samples[series][std::strtod(p.values[a].c_str(), nullptr)].push_back(
            std::strtod(value->second.c_str(), nullptr));
      }
      if (samples.empty()) continue;
      report::LineChart chart{
          fmt::format("{} against {}", metric, axis.key), axis.key, *column, {}, {}, false, false};
      for (const auto& [label, by_x] : samples) {
        report::Series line{label, {}, {}, false, {}};
        for (const auto& [x, values] : by_x) {
          double mean = 0.0;
          for (const double v : values) mean += v / static_cast<double>(values.size());
          double squares = 0.0;
          for (const double v : values) squares += (v - mean) * (v - mean);
          line.x.push_back(x);
          line.y.push_back(mean);
          line.error.push_back(values.size() > 1 ? std::sqrt(squares / static_cast<double>(values.size() - 1))
                                                 : 0.0);
        }
        chart.series.push_back(std::move(line));
      }
      report::draw_line_chart(
          chart, (folder / file_name_part(fmt::format("sweep-{}-{}", metric, axis.key))).string(), 1000, 560);
      ++drawn;
    }
  }
  return drawn;
}

/// A complete run's wall time: its flow (and resumes) and, for a lab run, the settling before its release;
/// negative when the file does not say.
double run_wall_seconds(const std::string& run_path) {
  const runfile::Reader reader(run_path);
  const auto events = reader.events();
  const auto wall = events.find("wall_time_s");
  if (wall == events.end()) return -1.0;
  const auto& parameters = reader.header().parameters;
  const auto settle = parameters.find("settle_wall_s");
  return wall->second + (settle != parameters.end() ? settle->second : 0.0);
}

/// Statuses from the pipeline's outcome (one a plan), wall times from the run files; the manifest written,
/// the report named, and a RunError when a point did not complete.
void finish_study(Study& study, const LabOutcome& outcome, const std::vector<std::string>& failures) {
  for (std::size_t k = 0; k < study.planned.size(); ++k) {
    Point& p = *study.planned[k];
    const std::string failure = k < failures.size() ? failures[k] : outcome.scenes.at(k).failure;
    p.status = failure.empty() ? "complete" : "failed";
    p.message = failure;
    if (p.status == "complete") p.wall_seconds = run_wall_seconds(p.run_path);
  }
  write_manifest(study.manifest, study.sweep, study.points);
  if (!outcome.report_index.empty()) {
    const Results results = write_results(study, outcome.report_index);
    // The charts across the points join the report as figures across runs: the report is written again.
    const fs::path figures = study.manifest.parent_path() / "figures";
    fs::create_directories(figures);
    if (draw_sweep_charts(study, results, figures) > 0) {
      std::vector<std::string> complete;
      for (const Point& p : study.points) {
        if (p.status == "complete") complete.push_back(p.run_path);
      }
      write_report_stage(complete, fs::path(outcome.report_index).parent_path().string(),
                         {figures.string(), study.title});
    }
  }
  const auto failed = std::count_if(study.points.begin(), study.points.end(),
                                    [](const Point& p) { return p.status != "complete"; });
  fmt::print("manifest        {}\n", study.manifest.string());
  if (!outcome.report_index.empty()) fmt::print("report          {}\n", outcome.report_index);
  if (failed > 0) {
    throw RunError(
        fmt::format("sweep: {} of {} points did not complete (statuses and messages in {}); the same "
                    "command keeps the complete runs, resumes the interrupted ones, and runs the failed "
                    "ones again with --retry-failed",
                    failed, study.points.size(), study.manifest.string()));
  }
}

/// What the run files of the planned points hold, for a manifest written when the pipeline stopped before
/// its end (a signal, an error of the pipeline itself): complete, interrupted (a checkpoint to resume from),
/// failed, or not run.
void statuses_from_run_files(Study& study, const std::string& why) {
  for (std::size_t k = 0; k < study.planned.size(); ++k) {
    Point& p = *study.planned[k];
    p.status = "not run";
    p.message = why;
    switch (run_file_state(p.run_path, study.plans[k])) {
      case RunFileState::complete:
        p.status = "complete";
        p.message.clear();
        p.wall_seconds = run_wall_seconds(p.run_path);
        break;
      case RunFileState::failed:
        p.status = "failed";
        break;
      case RunFileState::resumable:
        p.status = "interrupted";
        p.message += "; the same command resumes it from its checkpoint";
        break;
      case RunFileState::none:
        break;
    }
  }
}

void run_sweep(const SweepOptions& options, const GlobalOptions& global) {
  Study study = plan_study(options, true);
  fs::create_directories(options.output);
  fmt::print("sweep           {} points ({} to run or keep) into {}\n", study.points.size(),
             study.plans.size(), options.output);
  std::fflush(stdout);
  write_manifest(study.manifest, study.sweep, study.points);
  LabOutcome outcome;
  try {
    if (!study.plans.empty()) outcome = run_lab_pipeline(study.plans, report_options(options, global, study));
  } catch (const Interrupted& stop) {
    statuses_from_run_files(study, fmt::format("the sweep was stopped by signal {}", stop.signal()));
    write_manifest(study.manifest, study.sweep, study.points);
    throw;
  } catch (const std::exception& error) {
    statuses_from_run_files(study, fmt::format("the sweep stopped: {}", error.what()));
    write_manifest(study.manifest, study.sweep, study.points);
    throw;
  }
  finish_study(study, outcome, {});
}

/// The sweep as one rank of an MPI job: rank 0 hands the points out (a work queue) and then writes the
/// manifest and the report; every other rank simulates the points it is handed, each on its OpenMP threads.
/// SIGINT or SIGTERM (mpirun and srun pass them to every rank): the ranks checkpoint the runs under way and
/// take no more points, and rank 0 writes the manifest from the run files, as a stopped serial sweep does.
void run_sweep_over_ranks(const SweepOptions& options, const GlobalOptions& global) {
  const MpiSession session;
  catch_stop_signals();
  Study study = plan_study(options, session.rank() == 0);
  if (session.rank() == 0) {
    fs::create_directories(options.output);
    fmt::print("sweep           {} points ({} to run or keep) into {}, over {} ranks\n", study.points.size(),
               study.plans.size(), options.output, session.size() - 1);
    std::fflush(stdout);
    write_manifest(study.manifest, study.sweep, study.points);
  }
  const std::vector<TaskResult> results = run_task_queue(
      session, static_cast<int>(study.plans.size()),
      [&](int task) -> TaskResult {
        const auto k = static_cast<std::size_t>(task);
        if (stop_signal()->load() != 0) return std::nullopt;  // stopped between two points
        fmt::print("rank {}          {}\n", session.rank(), study.planned[k]->name);
        std::fflush(stdout);
        try {
          return simulate_or_keep(study.plans[k], study.planned[k]->run_path, global.threads);
        } catch (const Interrupted& stop) {
          fmt::print("rank {}          {}: {}\n", session.rank(), study.planned[k]->name, stop.what());
          std::fflush(stdout);
          return std::nullopt;
        }
      },
      stop_signal());
  // A rank that was stopped ends normally: its runs keep their checkpoints, and rank 0, which mpirun or srun
  // stopped as well, says so and exits with the signal's code (a rank exiting with it first would make mpirun
  // kill rank 0 before its message).
  if (session.rank() != 0) return;
  const int signal = stop_signal()->load();
  const bool all_done =
      std::all_of(results.begin(), results.end(), [](const TaskResult& r) { return r.has_value(); });
  if (signal != 0 || !all_done) {
    statuses_from_run_files(study, signal != 0
                                       ? fmt::format("the sweep was stopped by signal {}", signal)
                                       : std::string("a rank was stopped before this point was done"));
    write_manifest(study.manifest, study.sweep, study.points);
    fmt::print("manifest        {}\n", study.manifest.string());
    const std::string why = signal != 0
                                ? fmt::format("sweep stopped by signal {}", signal)
                                : std::string("sweep: a rank was stopped before every point was done");
    // Said here too, before MPI_Finalize: a signal to mpirun itself reaches the ranks, and Open MPI kills
    // them a second later, which may be before main() prints the error.
    fmt::print(
        "stopped         {}: the same command keeps the complete points and resumes the interrupted "
        "ones\n",
        why);
    std::fflush(stdout);
    if (signal != 0) throw Interrupted(signal, why);
    throw RunError(why);
  }
  std::vector<std::string> failures;
  for (const TaskResult& r : results) failures.push_back(*r);
  // The report over the complete points: their run files are kept as they are.
  std::vector<ScenePlan> complete;
  for (std::size_t k = 0; k < study.plans.size(); ++k) {
    if (failures[k].empty()) complete.push_back(study.plans[k]);
  }
  LabOutcome outcome;
  if (!complete.empty()) outcome = run_lab_pipeline(complete, report_options(options, global, study));
  finish_study(study, outcome, failures);
}

}  // namespace

void add_sweep_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand("sweep",
                                            "Run a parameter study: every point of a sweep file (base scenes "
                                            "x axes of scene keys) as one run, listed in "
                                            "DIR/sweep.csv and reported together; the same command again "
                                            "keeps finished runs and resumes interrupted ones");
  auto options = std::make_shared<SweepOptions>();
  command->add_option("sweep", options->file, "sweep file (.toml): [sweep] scenes, combine and [sweep.axes]")
      ->required()
      ->check(CLI::ExistingFile);
  command->add_option("-o,--output", options->output, "folder for the runs, the manifest and the report")
      ->capture_default_str();
  command->add_option("-j,--jobs", options->jobs, "points simulated at once, each in its own process")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  command->add_flag("--retry-failed", options->retry_failed,
                    "run again the points an earlier sweep recorded as failed");
  command->add_flag("--figures", options->figures, "render each point's figure set too");
  command->callback([options, &global] {
    if (launched_as_mpi_ranks()) {
      run_sweep_over_ranks(*options, global);
    } else {
      run_sweep(*options, global);
    }
  });
}

}  // namespace debrislab::app
