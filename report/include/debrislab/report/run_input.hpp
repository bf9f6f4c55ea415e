// From a run file to the report's plain data. A template over the reader, so that the report library does not
// link the simulator: the command line instantiates it with debrislab::runfile::Reader, the tests with a
// reader of synthetic frames.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "debrislab/report/claims.hpp"
#include "debrislab/report/metrics.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::report {

/// A frame of the run file as the metrics' ParticleState (float32 widened to float64), with the particles
/// whose `kept` entry is 0 left out (all kept when `kept` is empty).
inline ParticleState to_state(const runfile::Frame& frame, const std::vector<std::uint8_t>& kept = {}) {
  ParticleState state;
  state.time = frame.time;
  state.position.reserve(frame.position.size());
  state.velocity.reserve(frame.velocity.size());
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    if (!kept.empty() && !kept[i]) continue;
    state.position.push_back({frame.position[i][0], frame.position[i][1], frame.position[i][2]});
    if (i < frame.velocity.size()) {
      state.velocity.push_back({frame.velocity[i][0], frame.velocity[i][1], frame.velocity[i][2]});
    }
  }
  return state;
}

/// The particles a run deleted as they left the domain (runfile::Reader::lost_particles); none for a reader
/// that cannot tell.
template <class RunReader>
std::vector<runfile::LostRecord> lost_particles(const RunReader& reader) {
  if constexpr (requires { reader.lost_particles(); }) {
    return reader.lost_particles();
  } else {
    return {};
  }
}

/// Reads what the metrics need: constants, first and last regular frame, a summary of every regular frame and
/// of the high-speed frames inside crossing_windows, the events; the geometry from the header's parameters.
/// Particles the run deleted as lost are left out of everything (and counted). Throws InputError if the run
/// has no frames.
template <class RunReader>
RunInput read_run_input(const RunReader& reader, const std::string& path) {
  RunInput run;
  run.name = std::filesystem::path(path).stem().string();
  run.geometry = LabGeometry::from_parameters(reader.header().parameters, path);
  const std::vector<double>& radius = reader.particles().radius;
  const std::vector<double>& density = reader.particles().density;
  std::vector<std::uint8_t> kept;
  if (const std::vector<runfile::LostRecord> lost = lost_particles(reader); !lost.empty()) {
    kept.assign(radius.size(), 1);
    for (const runfile::LostRecord& record : lost) kept[record.particle] = 0;
  }
  for (std::size_t i = 0; i < radius.size() && i < density.size(); ++i) {
    const double mass = 4.0 / 3.0 * std::numbers::pi * radius[i] * radius[i] * radius[i] * density[i];
    run.total_mass += mass;
    if (!kept.empty() && !kept[i]) {
      ++run.lost_count;
      run.lost_mass += mass;
      continue;
    }
    run.particles.radius.push_back(radius[i]);
    run.particles.density.push_back(density[i]);
  }
  const auto times = reader.frame_times(runfile::Stream::regular);
  if (times.empty()) {
    std::string why = "expected a run that wrote frames";
    if constexpr (requires { reader.why_no_frames(); }) why = reader.why_no_frames();
    throw InputError("run file '" + path + "': /frames/regular holds no frame: " + why);
  }
  const auto read_state = [&](runfile::Stream stream, std::size_t k) {
    const runfile::Frame frame = reader.frame(stream, k);
    if (frame.position.size() != radius.size()) {
      throw InputError(
          fmt::format("run file '{}': {} frame {} has {} positions; expected {} (one per particle)", path,
                      runfile::to_string(stream), k, frame.position.size(), radius.size()));
    }
    return to_state(frame, kept);
  };
  for (std::size_t k = 0; k < times.size(); ++k) {
    ParticleState state = read_state(runfile::Stream::regular, k);
    run.history.push_back(summarize_frame(run.geometry, run.particles, state));
    if (k == 0) run.initial = state;
    if (k + 1 == times.size()) run.final = std::move(state);
  }
  run.events = reader.events();
  // A run file that does not record front_mass_share followed a different front (its leading particle):
  // its front_at_outlet event is left out and the time is taken from the frames.
  if (!reader.header().parameters.contains("front_mass_share")) run.events.erase("front_at_outlet");
  // The high-speed frames around the crossings the metrics time from frames, and only those, each read once
  // (two windows may overlap) and in ascending time.
  const std::vector<TimeWindow> windows = crossing_windows(run);
  const auto fast_times = reader.frame_times(runfile::Stream::highspeed);
  for (std::size_t k = 0; k < fast_times.size(); ++k) {
    const bool inside = std::any_of(windows.begin(), windows.end(), [&](const TimeWindow& w) {
      return fast_times[k] >= w.from - 1e-9 && fast_times[k] <= w.to + 1e-9;
    });
    if (inside) {
      run.high_speed.push_back(
          summarize_frame(run.geometry, run.particles, read_state(runfile::Stream::highspeed, k)));
    }
  }
  return run;
}

/// A run's section of the report: identity (group number, start-up angle, gradation from the header's
/// parameters "group", "start_angle_deg" and labels "gradation", "title"), provenance and metrics.
template <class RunReader>
RunReport read_run_report(const RunReader& reader, const std::string& path) {
  const RunInput input = read_run_input(reader, path);
  const auto& header = reader.header();
  RunReport report;
  report.parameters = header.parameters;
  report.geometry = input.geometry;
  report.labels = header.labels;
  report.metrics = compute_metrics(input);
  GroupMetrics& identity = report.identity;
  identity.label = input.name;
  if (const auto title = header.labels.find("title"); title != header.labels.end())
    identity.label = title->second;
  for (const char* key : {"group", "test_group"}) {  // the lab scene's name for it is test_group
    if (const auto group = header.parameters.find(key); group != header.parameters.end()) {
      identity.group = static_cast<int>(group->second);
    }
  }
  // 0: no start-up zone (a generic scene); a lab run records its angle.
  if (const auto angle = header.parameters.find("start_angle_deg"); angle != header.parameters.end()) {
    identity.start_angle_deg = angle->second;
  }
  if (const auto gradation = header.labels.find("gradation"); gradation != header.labels.end()) {
    identity.gradation = sim::parse_gradation_name(gradation->second);
  }
  RunProvenance& p = report.provenance;
  p.run_path = path;
  p.code_version = header.code_version;
  if (const auto resumed = header.labels.find(runfile::resumed_by_label); resumed != header.labels.end()) {
    p.resumed_by = resumed->second;
  }
  p.scene_path = header.scene_path;
  p.scene_hash = header.scene_hash;
  p.input_files = header.input_files;
  p.seed = header.seed;
  p.thread_count = header.thread_count;
  p.time_step = header.time_step;
  p.simulated_time = input.final.time;
  p.lost_count = input.lost_count;
  p.lost_mass = input.lost_mass;
  p.total_mass = input.total_mass;
  if (const auto wall = header.parameters.find("wall_time_s"); wall != header.parameters.end())
    p.wall_time = wall->second;
  if (const auto wall = input.events.find("wall_time_s"); wall != input.events.end())
    p.wall_time = wall->second;
  if (const auto failed = input.events.find("failed"); failed != input.events.end()) {
    p.incomplete = fmt::format("the run failed at t = {:.4g} s", failed->second);
  } else if (!input.events.contains("end")) {
    p.incomplete = fmt::format(
        "the run stopped at t = {:.4g} s before its end (killed, or still running: debrislab simulate "
        "--resume "
        "continues it)",
        input.final.time);
  } else if (runfile::ended_in_motion(input.events)) {
    p.not_at_rest = fmt::format(
        "the debris had not come to rest when the run reached its end at t = {:.4g} s (no event "
        "accumulation_complete: the kinetic energy never stayed below its rest share), so its last frame "
        "may not be the final deposit; a longer [lab] duration lets it settle",
        input.final.time);
  }
  return report;
}

}  // namespace debrislab::report
