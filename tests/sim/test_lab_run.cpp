// A lab run at reduced scale: settling, release, the events, no leaks through the walls, resume.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"

using namespace debrislab;
using namespace debrislab::sim;

namespace {

/// tests/data/small_lab.toml: a small bin of the coarse gradation at scale 2.5, about 360 spheres.
const std::string small_lab_path = DEBRISLAB_SOURCE_DIR "/tests/data/small_lab.toml";

std::string small_lab_text() {
  std::ifstream in(small_lab_path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(DEBRISLAB_BINARY_DIR) / "test_lab_run";
  std::filesystem::create_directories(dir);
  return dir / name;
}

LabScene small_lab() {
  return read_lab_scene_file(small_lab_path);
}

struct Crashed : std::runtime_error {
  Crashed() : std::runtime_error("crashed") {}
};

double radians(double degrees) {
  return degrees * M_PI / 180.0;
}

/// Height of a centre above the chute's bed (the sliding zone up to the knee, then the start-up zone), along
/// the bed's normal [m].
double bed_height(const LabScene& lab, const std::map<std::string, double>& g, double x, double z) {
  const double slide = radians(lab.slide_angle_deg), start = radians(lab.start_angle_deg);
  return x >= g.at("knee_x")
             ? (z - g.at("outlet_z")) * std::cos(slide) + (x - g.at("outlet_x")) * std::sin(slide)
             : (z - g.at("knee_z")) * std::cos(start) + (x - g.at("knee_x")) * std::sin(start);
}

/// Distance of a centre inside the chute's side walls [m] (negative: beside the chute).
double inside_side_walls(const LabScene& lab, const std::map<std::string, double>& g, double y) {
  return 0.5 * lab.chute_width - std::abs(y - g.at("chute_centre_y"));
}

/// How far a sphere centre at `p` lies inside the lab's walls [m] (negative: through one). Upslope of the
/// outlet, within the chute's width: its height above the bed and, below their top, its distance to the
/// side walls; beside the chute (a sphere that flew over a side wall): its height above the floor of the
/// lab. Over the valley and the ground: its height above the surface and its distance to the fence.
double clearance(const LabScene& lab, const std::map<std::string, double>& g, const std::array<float, 3>& p) {
  const double x = p[0], y = p[1], z = p[2];
  const double fence = std::min({x - lab.ground_near_x, lab.ground_far_x - x, y, lab.valley_length - y});
  if (x < g.at("outlet_x") && z > lab.valley_depth + 0.01) {
    const double side = inside_side_walls(lab, g, y);
    const double bed = bed_height(lab, g, x, z);
    if (side < 0.0) return z - lab.valley_depth;
    return bed < lab.side_wall_height ? std::min(bed, side) : bed;  // above the walls' top: the bed only
  }
  const double crest = g.at("crest_half_width");
  const double surface =
      std::abs(x) < crest ? std::abs(x) * std::tan(radians(lab.bank_angle_deg)) : lab.valley_depth;
  // Height above a 45 deg bank, measured along its normal; above the ground, vertically.
  const double above =
      std::abs(x) < crest ? (z - surface) * std::cos(radians(lab.bank_angle_deg)) : z - surface;
  return std::min(above, fence);
}

}  // namespace

TEST_CASE("a lab run settles the fill, releases it at t = 0 and stops once accumulation is complete",
          "[lab]") {
  const LabScene lab = small_lab();
  RunOptions options;
  options.output_path = scratch("small.h5").string();
  std::vector<std::string> phases;
  options.on_phase = [&](const RunPhase& phase) { phases.emplace_back(phase.name); };
  const RunSummary summary = run_lab(lab, options);
  CHECK(phases == std::vector<std::string>{"settling", "flow"});
  CHECK(summary.settle_time > 0.2);
  CHECK(summary.settle_time < lab.settle.max_time);

  const runfile::Reader reader(options.output_path);
  const auto events = reader.events();
  CHECK(events.at("release") == 0.0);
  REQUIRE(events.contains("front_at_outlet"));
  REQUIRE(events.contains("accumulation_complete"));
  CHECK(events.at("front_at_outlet") > 0.2);
  CHECK(events.at("accumulation_complete") > events.at("front_at_outlet"));
  // The run stops hold_time after the energy fell below its share, well before the duration.
  CHECK(events.at("end") == Approx(events.at("accumulation_complete") + lab.rest.hold_time).margin(0.006));
  CHECK(events.at("end") < lab.duration);

  const auto& p = reader.header().parameters;
  CHECK(p.at("settle_rms_speed") < lab.settle.rms_speed);
  CHECK(p.at("test_group") == 0.0);
  CHECK(p.at("scale") == 2.5);
  CHECK(reader.header().labels.at("gradation") == "coarse");
  CHECK(reader.header().labels.at("title") == "small lab");

  // At release the settled fill lies in the bin: between its walls, above the bed, below the column top.
  const BinFrame bin = bin_frame(lab);
  const runfile::Frame first = reader.frame(runfile::Stream::regular, 0);
  CHECK(first.time == 0.0);
  for (std::size_t i = 0; i < first.position.size(); ++i) {
    const Vec3 x(first.position[i][0], first.position[i][1], first.position[i][2]);
    const Vec3 d = x - bin.origin;
    const double r = reader.particles().radius[i];
    INFO("particle " << i);
    CHECK(d.dot(bin.along) > r * 0.9);
    CHECK(d.dot(bin.along) < bin.length - r * 0.9);
    CHECK(d.dot(bin.across) > r * 0.9);
    CHECK(d.dot(bin.across) < bin.width - r * 0.9);
    CHECK(d.dot(bin.normal) > r * 0.9);
  }
  // The gate is gone after t = 0 and the debris went down the chute.
  const runfile::Frame last =
      reader.frame(runfile::Stream::regular, reader.frame_times(runfile::Stream::regular).size() - 1);
  std::size_t beyond_outlet = 0;
  for (const auto& x : last.position) beyond_outlet += x[0] > p.at("outlet_x") ? 1 : 0;
  CHECK(beyond_outlet > last.position.size() / 2);
  // The size classes' diameter ranges are stored: every sphere lies in its class's range.
  const runfile::Particles& constants = reader.particles();
  REQUIRE(!constants.size_class_lower_diameter.empty());
  for (std::size_t i = 0; i < constants.radius.size(); ++i) {
    const auto k = static_cast<std::size_t>(constants.size_class[i]);
    CHECK(2.0 * constants.radius[i] >= constants.size_class_lower_diameter.at(k) * (1 - 1e-12));
    CHECK(2.0 * constants.radius[i] <= constants.size_class_upper_diameter.at(k) * (1 + 1e-12));
  }

  // At rest before its high-speed window ends, a run goes on to the window's end (the paper's frames up to
  // 2.0 s lie in it), with the same accumulation_complete.
  LabScene longer = lab;
  longer.high_speed.end = events.at("end") + 0.2;
  longer.duration = events.at("end") + 0.4;
  longer.high_speed.rate = 20.0;
  RunOptions longer_options;
  longer_options.output_path = scratch("small_longer.h5").string();
  run_lab(longer, longer_options);
  const auto longer_events = runfile::Reader(longer_options.output_path).events();
  CHECK(longer_events.at("accumulation_complete") == events.at("accumulation_complete"));
  CHECK(longer_events.at("end") == Approx(longer.high_speed.end).margin(0.006));
}

TEST_CASE("a packed fill grows in the lidded bin, settles in it and is released with its lid", "[lab]") {
  // The small bin holds few, large spheres (up to 150 mm in 0.3 m): packed looser than a full-scale fill.
  LabScene lab = small_lab();
  lab.fill = BinFill::packed;
  lab.packed_fraction = 0.5;
  lab.duration = 0.2;
  RunOptions options;
  options.output_path = scratch("packed.h5").string();
  std::vector<std::string> phases;
  options.on_phase = [&](const RunPhase& phase) { phases.emplace_back(phase.name); };
  const RunSummary summary = run_lab(lab, options);
  CHECK(phases == std::vector<std::string>{"packing", "settling", "flow"});

  const runfile::Reader reader(options.output_path);
  const auto& p = reader.header().parameters;
  CHECK(p.at("packing_time_s") > 0.0);
  CHECK(p.at("packing_time_s") < p.at("settle_time_s"));
  CHECK(summary.settle_time == p.at("settle_time_s"));
  CHECK(p.at("settle_rms_speed") < lab.settle.rms_speed);
  // No overlap at release larger than the poured fill's of the same spheres.
  LabScene poured_lab = lab;
  poured_lab.fill = BinFill::poured;
  RunOptions poured_options;
  poured_options.output_path = scratch("poured.h5").string();
  run_lab(poured_lab, poured_options);
  const double poured_overlap =
      runfile::Reader(poured_options.output_path).header().parameters.at("settle_largest_overlap");
  CHECK(p.at("settle_largest_overlap") > 0.0);
  CHECK(p.at("settle_largest_overlap") <= poured_overlap);

  // At release the fill lies in the bin under its lid, with the radii of the scene's spheres.
  const BinFrame bin = bin_frame(lab);
  const runfile::Frame first = reader.frame(runfile::Stream::regular, 0);
  const auto placed = fill_bin(lab, load_gradation(lab), lab.seed);
  REQUIRE(placed.size() == first.position.size());
  for (std::size_t i = 0; i < first.position.size(); ++i) {
    const Vec3 x(first.position[i][0], first.position[i][1], first.position[i][2]);
    const double r = reader.particles().radius[i];
    INFO("particle " << i);
    CHECK(r == Approx(placed[i].radius).epsilon(1e-6));
    CHECK(x.z() < bin.lid_z);
  }
  // The lid's facets are removed at t = 0, with the gate's.
  const runfile::Facets& facets = reader.facets();
  std::size_t lid_facets = 0;
  for (std::size_t f = 0; f < facets.wall.size(); ++f) {
    const std::string& name = facets.wall_names.at(static_cast<std::size_t>(facets.wall[f]));
    if (name == "bin_lid" || name == "bin_gate") CHECK(facets.removal_time[f] == 0.0);
    lid_facets += name == "bin_lid" ? 1 : 0;
  }
  CHECK(lid_facets >= 2);
}

TEST_CASE("no sphere of a lab run passes through a wall while settling or flowing", "[lab]") {
  const LabScene lab = small_lab();
  RunOptions options;
  options.output_path = scratch("small_leaks.h5").string();
  run_lab(lab, options);
  const runfile::Reader reader(options.output_path);
  const auto g = flume_parameters(lab);
  const auto& radius = reader.particles().radius;
  for (const runfile::Stream stream : {runfile::Stream::regular, runfile::Stream::highspeed}) {
    const auto times = reader.frame_times(stream);
    REQUIRE(!times.empty());
    runfile::Frame previous;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const runfile::Frame frame = reader.frame(stream, k);
      double worst = 1.0;
      std::size_t worst_particle = 0, through_side_wall = 0;
      for (std::size_t i = 0; i < frame.position.size(); ++i) {
        // A centre closer to a wall than half its radius would mean the wall was crossed or badly overlapped.
        const double c = clearance(lab, g, frame.position[i]) / radius[i];
        if (c < worst) worst = c, worst_particle = i;
        // Leaving the chute sideways is flying over a side wall, never passing below its top.
        if (k > 0) {
          const auto& a = previous.position[i];
          const auto& b = frame.position[i];
          const bool left = inside_side_walls(lab, g, a[1]) >= 0.0 && inside_side_walls(lab, g, b[1]) < 0.0;
          const bool below_top = bed_height(lab, g, a[0], a[2]) < lab.side_wall_height &&
                                 bed_height(lab, g, b[0], b[2]) < lab.side_wall_height;
          if (left && below_top && b[0] < g.at("outlet_x")) ++through_side_wall;
        }
      }
      INFO("t = " << frame.time << " s, particle " << worst_particle);
      CHECK(worst > 0.5);
      CHECK(through_side_wall == 0);
      previous = frame;
    }
  }
}

TEST_CASE("an interrupted lab run resumes to the same final state, bit for bit", "[lab]") {
  const LabScene lab = small_lab();
  RunOptions whole;
  whole.output_path = scratch("small_whole.h5").string();
  const RunSummary reference = run_lab(lab, whole);

  RunOptions broken;
  broken.output_path = scratch("small_broken.h5").string();
  broken.checkpoint_interval_seconds = 0.0;
  broken.progress_interval_steps = 100;
  bool flowing = false;
  broken.on_phase = [&](const RunPhase& phase) { flowing = phase.name == "flow"; };
  // Stop in the flow phase between two frames, as a crash would.
  broken.on_progress = [&](const Engine& engine) {
    if (flowing && engine.time() > 0.73) throw Crashed();
  };
  CHECK_THROWS_AS(run_lab(lab, broken), Crashed);
  {
    const runfile::Reader reader(broken.output_path);
    REQUIRE(reader.has_checkpoint());
    CHECK(reader.checkpoint().time == Approx(0.70).margin(1e-4));
  }
  // The resumed run reports where it starts again, so that a progress display counts from there.
  RunOptions again;
  std::vector<RunPhase> phases;
  again.on_phase = [&](const RunPhase& phase) { phases.push_back(phase); };
  const RunSummary resumed = resume_run(broken.output_path, again);
  REQUIRE(phases.size() == 1);
  CHECK(phases[0].name == "resumed");
  CHECK(phases[0].start_time == Approx(0.70).margin(1e-4));
  CHECK(phases[0].first_step > 0);
  CHECK(phases[0].end_time == lab.duration);
  CHECK(resumed.state_hash == reference.state_hash);
  CHECK(resumed.end_time == reference.end_time);

  const runfile::Reader a(whole.output_path), b(broken.output_path);
  CHECK(a.events().size() == b.events().size());
  for (const char* event : {"release", "front_at_outlet", "accumulation_complete", "end"}) {
    INFO(event);
    CHECK(a.events().at(event) == b.events().at(event));
  }
  const auto times = a.frame_times(runfile::Stream::regular);
  REQUIRE(times == b.frame_times(runfile::Stream::regular));
  CHECK(a.frame(runfile::Stream::regular, times.size() - 1).position ==
        b.frame(runfile::Stream::regular, times.size() - 1).position);
  CHECK(a.header().parameters.at("settle_time_s") == b.header().parameters.at("settle_time_s"));
}

TEST_CASE(
    "a lab run stopped while its fill grows or settles resumes there and ends bit for bit as the "
    "whole run",
    "[lab]") {
  // The scene text itself is packed and short: a resume rebuilds the scene from the run file's copy of it.
  std::string text = small_lab_text();
  text.replace(text.find("duration = 2.5"), 14, "duration = 0.2");
  text.replace(text.find("[lab.bin]"), 9, "[lab.bin]\nfill = \"packed\"\npacked_fraction = 0.5");
  const LabScene lab = parse_lab_scene(text, scratch("prerelease.toml").string());
  REQUIRE(lab.fill == BinFill::packed);
  RunOptions whole;
  whole.output_path = scratch("prerelease_whole.h5").string();
  const RunSummary reference = run_lab(lab, whole);

  // A stop signal in the given phase after `calls` progress calls of it.
  const std::string path = scratch("prerelease_stopped.h5").string();
  std::atomic<int> signal{0};
  const auto stopping = [&](const std::string& phase, int calls) {
    RunOptions options;
    options.output_path = path;
    options.progress_interval_steps = 50;
    options.stop_signal = &signal;
    auto current = std::make_shared<std::string>();
    auto seen = std::make_shared<int>(0);
    options.on_phase = [current](const RunPhase& p) { *current = p.name; };
    options.on_progress = [=, &signal](const Engine&) {
      if (*current == phase && ++*seen == calls) signal = 15;
    };
    return options;
  };
  const auto state_before_release = [&] {
    const runfile::Reader reader(path);
    REQUIRE(reader.has_checkpoint());
    CHECK(reader.frame_times(runfile::Stream::regular).empty());
    CHECK(reader.events().empty());
    CHECK(!reader.header().parameters.contains("settle_time_s"));
    return reader.checkpoint().reals.at("lab_pre_release");
  };

  CHECK_THROWS_WITH(
      run_lab(lab, stopping("packing", 30)),
      Catch::Contains("while the bin's fill grew (stage") && Catch::Contains("--resume " + path));
  const std::vector<double> growing = state_before_release();
  CHECK(growing.at(0) >= 1.0);  // a growth stage, past its first steps
  signal = 0;
  CHECK_THROWS_WITH(resume_run(path, stopping("settling", 20)),
                    Catch::Contains("while the bin's fill settled"));
  const std::vector<double> settling = state_before_release();
  CHECK(settling.at(0) == 0.0);
  CHECK(settling.at(1) > 0.0);  // the growth's simulated time, all stages done

  signal = 0;
  std::vector<std::string> phases;
  RunOptions again;
  again.on_phase = [&](const RunPhase& p) { phases.emplace_back(p.name); };
  const RunSummary resumed = resume_run(path, again);
  CHECK(phases == std::vector<std::string>{"settling", "flow"});
  CHECK(resumed.state_hash == reference.state_hash);
  CHECK(resumed.end_time == reference.end_time);
  CHECK(resumed.settle_time == reference.settle_time);

  const runfile::Reader a(whole.output_path), b(path);
  auto events = a.events(), resumed_events = b.events();
  events.erase("wall_time_s");
  resumed_events.erase("wall_time_s");
  CHECK(events == resumed_events);
  CHECK(events.contains("release"));
  const auto times = a.frame_times(runfile::Stream::regular);
  REQUIRE(times == b.frame_times(runfile::Stream::regular));
  CHECK(a.frame(runfile::Stream::regular, 0).position == b.frame(runfile::Stream::regular, 0).position);
  for (const char* name : {"settle_time_s", "packing_time_s", "settle_rms_speed", "settle_largest_overlap",
                           "release_top_x", "release_top_z"}) {
    INFO(name);
    CHECK(a.header().parameters.at(name) == b.header().parameters.at(name));
  }
  CHECK(!b.header().labels.contains(runfile::resumed_by_label));  // one version wrote all of it
}

TEST_CASE("a lab run whose fill cannot settle records its failure in the run file", "[lab]") {
  const LabScene lab = parse_lab_scene(small_lab_text() + "\n[lab.settle]\nmax_time = 0.05\n",
                                       scratch("unsettled_recorded.toml").string());
  RunOptions options;
  options.output_path = scratch("unsettled_recorded.h5").string();
  CHECK_THROWS_AS(run_lab(lab, options), RunError);
  const auto events = runfile::Reader(options.output_path).events();
  CHECK(events.contains("failed"));
  CHECK(!events.contains("release"));
}

TEST_CASE("lab scene settling and rest keys are read and checked", "[lab]") {
  const std::string text =
      small_lab_text() +
      "\n[lab.settle]\nlocal_damping = 0.6\nrms_speed = 0.02\nhold_time = 0.1\nmax_time = 2.0\n"
      "[lab.rest]\nenergy_share = 0.02\nhold_time = 0.3\n";
  const LabScene lab = parse_lab_scene(text, "settle.toml");
  CHECK(lab.settle.local_damping == 0.6);
  CHECK(lab.settle.rms_speed == 0.02);
  CHECK(lab.settle.hold_time == 0.1);
  CHECK(lab.settle.max_time == 2.0);
  CHECK(lab.rest.energy_share == 0.02);
  CHECK(lab.rest.hold_time == 0.3);
  CHECK_THROWS_WITH(parse_lab_scene(small_lab_text() + "\n[lab.rest]\nenergy_share = 1.5\n", "bad.toml"),
                    Catch::Contains("bad.toml") && Catch::Contains("energy_share") &&
                        Catch::Contains("1.5") && Catch::Contains("(0, 1)"));
  CHECK_THROWS_WITH(parse_lab_scene(small_lab_text() + "\n[lab.settle]\nrms_sped = 0.01\n", "typo.toml"),
                    Catch::Contains("typo.toml") && Catch::Contains("rms_sped"));
}

TEST_CASE("the ball-landslide contacts may have a dashpot mode of their own", "[lab]") {
  const LabScene plain = parse_lab_scene(small_lab_text(), "plain.toml");
  CHECK_FALSE(plain.landslide_dashpot_mode.has_value());
  for (const ContactRule& rule : lab_contact_rules(plain))
    CHECK(rule.params.dashpot_mode == DashpotMode::full);
  const LabScene chute =
      parse_lab_scene(small_lab_text() + "\n[lab.material]\ndashpot_mode_ball_landslide = 3\n", "chute.toml");
  const std::vector<ContactRule> rules = lab_contact_rules(chute);
  REQUIRE(rules.size() == 3);
  CHECK(rules[0].params.dashpot_mode == DashpotMode::full);                           // ball-ball
  CHECK(rules[1].params.dashpot_mode == DashpotMode::no_tension_no_sliding_dashpot);  // ball-landslide
  CHECK(rules[2].params.dashpot_mode == DashpotMode::full);                           // ball-valley
  CHECK_THROWS_WITH(
      parse_lab_scene(small_lab_text() + "\n[lab.material]\ndashpot_mode_ball_landslide = 4\n", "bad.toml"),
      Catch::Contains("bad.toml") && Catch::Contains("dashpot_mode_ball_landslide") && Catch::Contains("4"));
}

TEST_CASE("a fill that cannot settle in max_time stops the run with a message saying what to change",
          "[lab]") {
  const LabScene lab = parse_lab_scene(small_lab_text() + "\n[lab.settle]\nmax_time = 0.05\n",
                                       scratch("unsettled.toml").string());
  RunOptions options;
  options.output_path = scratch("unsettled.h5").string();
  CHECK_THROWS_WITH(run_lab(lab, options), Catch::Contains("has not settled after 0.05 s") &&
                                               Catch::Contains("max_time") &&
                                               Catch::Contains("unsettled.toml"));
}
