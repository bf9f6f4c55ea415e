// Running a scene to a run file: frames on schedule, and a resumed run that ends bitwise identical.
#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene_file.hpp"

using namespace debrislab;

namespace {

/// A scene file text: a 6 x 6 x 5 lattice of spheres of three sizes falling into a box, 0.12 s.
std::string pile_scene_text() {
  std::ostringstream s;
  s << "[simulation]\nduration = 0.12\ntime_step = 1e-5\noutput_interval = 0.02\nseed = 3\n"
       "[simulation.high_speed]\nstart = 0.0\nend = 0.05\nrate = 179\n"
       "[groups]\nparticles = [\"grain\"]\nfacets = [\"box\"]\n"
       "[[contact]]\nbetween = [\"grain\", \"grain\"]\nfriction = 0.4\nrolling_friction = 0.1\n"
       "[[contact]]\nbetween = [\"grain\", \"box\"]\nfriction = 0.15\nrolling_friction = 0.1\n"
       "[[wall]]\ntype = \"box\"\nlower = [0.0, 0.0, 0.0]\nupper = [0.2, 0.2, 0.3]\ngroup = \"box\"\n";
  const double radii[3] = {0.004, 0.007, 0.011};
  for (int k = 0; k < 180; ++k) {
    const int ix = k % 6, iy = (k / 6) % 6, iz = k / 36;
    s << "[[particle]]\nposition = [" << 0.025 + 0.03 * ix << ", " << 0.025 + 0.03 * iy << ", "
      << 0.02 + 0.03 * iz << "]\nvelocity = [" << 0.01 * (k % 7) << ", 0.0, 0.0]\nradius = " << radii[k % 3]
      << "\ngroup = \"grain\"\n";
  }
  return s.str();
}

std::string write_scene(const std::string& name, const std::string& text = pile_scene_text()) {
  const auto dir = std::filesystem::path(DEBRISLAB_BINARY_DIR) / "test_run";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

struct Crashed : std::runtime_error {
  Crashed() : std::runtime_error("crashed") {}
};

/// Options for a run into `output` that checkpoints at every regular frame and throws Crashed at step
/// `step`, as a crash would.
sim::RunOptions interrupted_at(const std::string& output, std::int64_t step) {
  sim::RunOptions options;
  options.output_path = output;
  options.progress_interval_steps = 100;
  options.checkpoint_interval_seconds = 0.0;
  options.on_progress = [step](const sim::Engine& engine) {
    if (engine.step_count() == step) throw Crashed();
  };
  return options;
}

}  // namespace

TEST_CASE("a run writes regular and high-speed frames on schedule and an energy series", "[run]") {
  const std::string scene_path = write_scene("pile.toml");
  const sim::Scene scene = sim::read_scene_file(scene_path);
  sim::RunOptions options;
  options.output_path = scene_path + ".h5";
  const sim::RunSummary summary = sim::run_scene(scene, options);
  CHECK(summary.steps == 12000);
  const runfile::Reader reader(options.output_path);
  const auto regular = reader.frame_times(runfile::Stream::regular);
  REQUIRE(regular.size() == 7);  // t = 0, 0.02, ..., 0.12
  for (std::size_t k = 0; k < regular.size(); ++k) CHECK(regular[k] == Approx(0.02 * k).margin(1e-5));
  const auto fast = reader.frame_times(runfile::Stream::highspeed);
  REQUIRE(fast.size() == 9);  // 179 per second over 0.05 s: frames 0 .. 8
  CHECK(fast[1] == Approx(1.0 / 179.0).margin(1e-5));
  CHECK(sim::count_frames(scene).regular == static_cast<std::int64_t>(regular.size()));
  CHECK(sim::count_frames(scene).high_speed == static_cast<std::int64_t>(fast.size()));
  CHECK(reader.series("energy").size() == regular.size());
  CHECK(reader.header().scene_text == scene.source_text);
  CHECK(reader.events().at("end") == Approx(0.12));
  CHECK(std::filesystem::exists(std::filesystem::path(options.output_path).replace_extension(".xdmf")));
}

TEST_CASE("an output interval that does not divide the duration: the run still ends with a frame, as counted",
          "[run]") {
  std::string text = pile_scene_text();
  const std::string interval = "output_interval = 0.02";
  text.replace(text.find(interval), interval.size(), "output_interval = 0.05");
  const std::string scene_path = write_scene("pile_uneven.toml", text);
  const sim::Scene scene = sim::read_scene_file(scene_path);
  sim::RunOptions options;
  options.output_path = scene_path + ".h5";
  sim::run_scene(scene, options);
  const auto regular = runfile::Reader(options.output_path).frame_times(runfile::Stream::regular);
  REQUIRE(regular.size() == 4);  // t = 0, 0.05, 0.10 and the end, 0.12
  CHECK(regular.back() == Approx(0.12).margin(1e-5));
  CHECK(sim::count_frames(scene).regular == 4);
}

TEST_CASE("a run interrupted after a checkpoint resumes to the same final state, bit for bit", "[run]") {
  const std::string scene_path = write_scene("pile_resume.toml");
  const sim::Scene scene = sim::read_scene_file(scene_path);

  sim::RunOptions whole;
  whole.output_path = scene_path + ".whole.h5";
  const sim::RunSummary reference = sim::run_scene(scene, whole);

  // Stop between two checkpoints, as a crash would: t = 0.0713 s, after the frame at 0.06.
  const sim::RunOptions broken = interrupted_at(scene_path + ".broken.h5", 7100);
  CHECK_THROWS_AS(sim::run_scene(scene, broken), Crashed);
  {
    const runfile::Reader reader(broken.output_path);
    REQUIRE(reader.has_checkpoint());
    CHECK(reader.checkpoint().time == Approx(0.06));
  }
  sim::RunOptions resume;
  const sim::RunSummary resumed = sim::resume_run(broken.output_path, resume);
  CHECK(resumed.steps == 6000);
  CHECK(resumed.state_hash == reference.state_hash);

  const runfile::Reader a(whole.output_path), b(broken.output_path);
  CHECK(a.frame_times(runfile::Stream::regular) == b.frame_times(runfile::Stream::regular));
  CHECK(a.frame_times(runfile::Stream::highspeed) == b.frame_times(runfile::Stream::highspeed));
  const auto last_a = a.frame(runfile::Stream::regular, 6);
  const auto last_b = b.frame(runfile::Stream::regular, 6);
  CHECK(last_a.position == last_b.position);
  CHECK(last_a.velocity == last_b.velocity);
  // The checkpoints agree but for the wall-clock time the runs took.
  auto reals_a = a.checkpoint().reals, reals_b = b.checkpoint().reals;
  CHECK(reals_a.erase("run_wall_seconds") == 1);
  CHECK(reals_b.erase("run_wall_seconds") == 1);
  CHECK(reals_a == reals_b);
}

TEST_CASE("a resume refuses a scene whose mesh changed since the run started", "[run][bad_input]") {
  const auto write_floor = [](const std::filesystem::path& path, double far_z) {
    std::ofstream(path) << "solid floor\n"
                        << "facet normal 0 0 1\nouter loop\nvertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 "
                        << far_z << "\nendloop\nendfacet\n"
                        << "facet normal 0 0 1\nouter loop\nvertex -1 -1 0\nvertex 1 1 " << far_z
                        << "\nvertex -1 1 0\nendloop\nendfacet\nendsolid floor\n";
  };
  const std::string scene_path =
      write_scene("mesh_resume.toml",
                  "[simulation]\nduration = 0.05\ntime_step = 1e-5\noutput_interval = 0.01\n"
                  "[groups]\nparticles = [\"grain\"]\nfacets = [\"floor\"]\n"
                  "[[particle]]\nposition = [0.0, 0.0, 0.05]\nradius = 0.01\n"
                  "[[wall]]\ntype = \"stl\"\npath = \"mesh_resume_floor.stl\"\n"
                  "[[contact]]\nbetween = [\"grain\", \"floor\"]\n");
  const auto floor = std::filesystem::path(scene_path).parent_path() / "mesh_resume_floor.stl";
  write_floor(floor, 0.0);
  const sim::RunOptions broken = interrupted_at(scene_path + ".h5", 2500);
  CHECK_THROWS_AS(sim::run_scene(sim::read_scene_file(scene_path), broken), Crashed);
  write_floor(floor, 0.1);  // the floor tilted since
  CHECK_THROWS_WITH(
      sim::resume_run(broken.output_path, {}),
      Catch::Contains(broken.output_path + ": cannot resume") &&
          Catch::Contains("gives other walls than the run's") &&
          Catch::Contains("The file " + std::filesystem::absolute(floor).lexically_normal().string() +
                          " is not the one the run read (SHA-256 "));
  // The run recorded the mesh it read, as sha256sum writes it.
  CHECK_THAT(*runfile::Reader(broken.output_path).header().input_files,
             Catch::EndsWith("  " + std::filesystem::absolute(floor).lexically_normal().string() + "\n"));
  write_floor(floor, 0.0);  // as it was: the run resumes to its end
  CHECK(sim::resume_run(broken.output_path, {}).end_time == Approx(0.05));
}

TEST_CASE("a run that blows up keeps its frames and records when it failed", "[run]") {
  const std::string scene_path = write_scene("unstable.toml");
  sim::Scene scene = sim::read_scene_file(scene_path);
  // About twenty times the critical step of the 4 mm spheres; a scene file cannot ask for this (its safety
  // factor is at most 1), a program building its own scene can.
  scene.time_step = 1.0e-3;
  scene.safety_factor = 100.0;
  scene.domain.lower = sim::Vec3::Constant(-1.0);
  scene.domain.upper = sim::Vec3::Constant(1.0);
  sim::RunOptions options;
  options.output_path = scene_path + ".h5";
  CHECK_THROWS_AS(sim::run_scene(scene, options), RunError);
  const runfile::Reader reader(options.output_path);
  CHECK(reader.frame_times(runfile::Stream::regular).size() >= 1);
  CHECK(reader.events().count("failed") == 1);
}
