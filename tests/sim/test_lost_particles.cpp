// Particles that leave the domain: with `lost = "stop"` the run stops naming the particle, with "delete" the
// particle is taken out of the run, counted, and the others go on exactly as if it had never been there.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "world.hpp"

using namespace debrislab;
using debrislab::sim::DashpotMode;
using debrislab::test::Vec3;

namespace {

constexpr double kG = 9.81;

/// Under gravity, a sphere that rests on a plate and one shot sideways out of the domain (|x| < 0.5 m). With
/// `with_runaway` false only the resting sphere: the reference the other must match.
sim::Scene plate_and_runaway(sim::LostParticles lost, bool with_runaway) {
  const auto wall_law = test::law(0.4, 0.3, DashpotMode::full, 0.1);
  sim::Scene scene = test::make_world(wall_law, wall_law, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -kG);
  scene.duration = 0.4;
  scene.output_interval = 0.05;
  scene.domain.lower = Vec3(-0.5, -0.5, -0.5);
  scene.domain.upper = Vec3(0.5, 0.5, 0.5);
  scene.domain.lost = lost;
  test::add_sphere(scene, Vec3(0.0, 0.0, 0.011), 0.01, Vec3(0.01, 0.0, 0.0));
  if (with_runaway)
    test::add_sphere(scene, Vec3(0.3, 0.0, 0.05), 0.008, Vec3(4.0, 0.0, 1.0), Vec3(0.0, 20.0, 0.0));
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.2);
  return scene;
}

std::string output_path(const std::string& name) {
  const auto dir = std::filesystem::path(DEBRISLAB_BINARY_DIR) / "test_lost";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::filesystem::remove(path);
  return path.string();
}

}  // namespace

TEST_CASE("a particle leaving the domain stops the run when lost is stop", "[physics][lost]") {
  sim::Engine engine(plate_and_runaway(sim::LostParticles::stop, true));
  try {
    engine.advance_to(0.4);
    FAIL("the run went on past a particle that left the domain");
  } catch (const RunError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("particle 1") && Catch::Contains("left the domain"));
  }
}

TEST_CASE("a deleted particle is counted as it left, and the others go on as if it had never been there",
          "[physics][lost]") {
  sim::Engine engine(plate_and_runaway(sim::LostParticles::delete_, true));
  sim::Engine reference(plate_and_runaway(sim::LostParticles::delete_, false));
  engine.advance_to(0.1);
  const double total_after_loss = engine.energy().total();
  engine.advance_to(0.4);
  reference.advance_to(0.4);

  REQUIRE(engine.lost_particles().size() == 1);
  const sim::LostParticle& lost = engine.lost_particles()[0];
  CHECK(lost.id == 1);
  // Thrown from x = 0.3 m at 4 m/s: out through x = 0.5 m after 0.05 s, at 4 m/s along x still.
  CHECK(lost.time == Approx(0.2 / 4.0).margin(2e-5));
  CHECK(lost.position.x() > 0.5);
  CHECK(lost.position.x() < 0.5 + 4.0 * 2e-5);
  CHECK(lost.velocity.x() == Approx(4.0));
  CHECK(lost.mass == Approx(test::sphere_mass(0.008)));
  CHECK(lost.radius == 0.008);
  // Its energy left with it, and the budget still closes: the total stays what it was after the loss (the
  // resting sphere's own integration error, about 2e-6 J, came before).
  const sim::EnergyBudget e = engine.energy();
  CHECK(e.removed_with_particles == lost.energy);
  CHECK(lost.energy > 0.5 * lost.mass * 16.0);
  CHECK(e.total() == Approx(total_after_loss).margin(1e-10));
  CHECK(e.potential == Approx(reference.energy().potential).margin(1e-12));
  // It stays where it left, at rest, in the public arrays.
  CHECK(engine.positions()[1].isApprox(lost.position));
  CHECK(engine.velocities()[1].norm() == 0.0);
  // The resting sphere never met it: bitwise the trajectory of a run without it.
  CHECK(engine.positions()[0] == reference.positions()[0]);
  CHECK(engine.velocities()[0] == reference.velocities()[0]);
  CHECK(engine.angular_velocities()[0] == reference.angular_velocities()[0]);
}

TEST_CASE("a run file lists deleted particles, and a resume after the loss ends bit for bit", "[run][lost]") {
  // The same set-up as a scene file, which a resume reads back from the run file.
  const std::string scene_path = output_path("runaway.toml");
  std::ofstream(scene_path)
      << "[simulation]\nduration = 0.4\ntime_step = 1e-5\noutput_interval = 0.05\n"
         "[simulation.domain]\nlower = [-0.5, -0.5, -0.5]\nupper = [0.5, 0.5, 0.5]\nlost = \"delete\"\n"
         "[groups]\nparticles = [\"grain\"]\nfacets = [\"wall\"]\n"
         "[[contact]]\nbetween = [\"grain\", \"grain\"]\nfriction = 0.3\n"
         "[[contact]]\nbetween = [\"grain\", \"wall\"]\nfriction = 0.3\nrolling_friction = 0.1\n"
         "[[wall]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nsize = [0.4, 0.4]\n"
         "group = \"wall\"\n"
         "[[particle]]\nposition = [0.0, 0.0, 0.011]\nvelocity = [0.01, 0.0, 0.0]\nradius = 0.01\n"
         "group = \"grain\"\n"
         "[[particle]]\nposition = [0.3, 0.0, 0.05]\nvelocity = [4.0, 0.0, 1.0]\n"
         "angular_velocity = [0.0, 20.0, 0.0]\nradius = 0.008\ngroup = \"grain\"\n";
  const sim::Scene scene = sim::read_scene_file(scene_path);
  REQUIRE(scene.domain.lost == sim::LostParticles::delete_);
  sim::RunOptions options;
  options.output_path = output_path("runaway.h5");
  options.checkpoint_interval_seconds = 0.0;
  const sim::RunSummary whole = sim::run_scene(scene, options);
  CHECK(whole.lost_count == 1);
  CHECK(whole.lost_mass == Approx(test::sphere_mass(0.008)));
  {
    const runfile::Reader reader(options.output_path);
    const auto rows = reader.series("lost");
    REQUIRE(rows.size() == 1);
    CHECK(reader.series_columns("lost") == sim::lost_columns());
    CHECK(rows[0][1] == 1.0);
    CHECK(rows[0][0] == Approx(0.05).margin(2e-5));
    CHECK(reader.events().count("end") == 1);
  }

  // Killed after the loss (at 0.2 s, past the checkpoint of 0.15 s), then resumed.
  sim::RunOptions killed = options;
  killed.output_path = output_path("runaway_killed.h5");
  killed.progress_interval_steps = 1000;
  killed.on_progress = [](const sim::Engine& engine) {
    if (engine.step_count() == 20000) throw std::runtime_error("killed");
  };
  CHECK_THROWS_AS(sim::run_scene(scene, killed), std::runtime_error);
  sim::RunOptions resume;
  const sim::RunSummary resumed = sim::resume_run(killed.output_path, resume);
  CHECK(resumed.state_hash == whole.state_hash);
  CHECK(resumed.lost_count == 1);
  const runfile::Reader reader(killed.output_path);
  CHECK(reader.series("lost").size() == 1);  // written once, not again by the resume
}

TEST_CASE("the domain's lost key: stop by default, delete for lab scenes, anything else an error",
          "[scene][lost][bad_input]") {
  const std::string base =
      "[simulation]\nduration = 0.1\n[groups]\nparticles = [\"grain\"]\nfacets = []\n"
      "[[contact]]\nbetween = [\"grain\", \"grain\"]\n"
      "[[particle]]\nposition = [0.0, 0.0, 0.0]\nradius = 0.01\ngroup = \"grain\"\n";
  CHECK(sim::parse_scene(base, "a.toml").domain.lost == sim::LostParticles::stop);
  const std::string with_domain = base + "[simulation.domain]\nlower = [-1, -1, -1]\nupper = [1, 1, 1]\n";
  // [simulation.domain] comes after [[particle]] here; TOML keeps it a sub-table of [simulation].
  CHECK(sim::parse_scene(with_domain + "lost = \"delete\"\n", "a.toml").domain.lost ==
        sim::LostParticles::delete_);
  try {
    sim::parse_scene(with_domain + "lost = \"remove\"\n", "a.toml");
    FAIL("lost = \"remove\" was accepted");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("a.toml") && Catch::Contains("lost") && Catch::Contains("remove") &&
                            Catch::Contains("\"delete\""));
  }
  const sim::LabScene lab = sim::parse_lab_scene("[lab]\n", "lab.toml");
  CHECK(lab.lost == sim::LostParticles::delete_);
  CHECK(sim::build_flume(lab).domain.lost == sim::LostParticles::delete_);
  CHECK(sim::build_flume(sim::parse_lab_scene("[lab]\nlost = \"stop\"\n", "lab.toml")).domain.lost ==
        sim::LostParticles::stop);
}

TEST_CASE("the laboratory floor catches a sphere thrown over the chute's side wall", "[flume][lost]") {
  const sim::LabScene lab = sim::parse_lab_scene("[lab]\n", "lab.toml");
  sim::Scene scene = sim::build_flume(lab);
  const auto floor = std::find_if(scene.walls.begin(), scene.walls.end(),
                                  [](const sim::WallSpec& w) { return w.name == "boundary_floor"; });
  REQUIRE(floor != scene.walls.end());
  CHECK(floor == scene.walls.end() - 1);  // last: the other facets keep their indices
  // One sphere, dropped beside the chute's side wall, 1 m above the ground, where the valley's ground does
  // not reach (x < ground_near_x).
  scene.particles.clear();
  sim::ParticleSpec p;
  p.radius = 0.01;
  p.density = lab.density;
  p.position = Vec3(-1.5, 0.5, lab.valley_depth + 1.0);
  scene.particles.push_back(p);
  scene.time_step = 0.0;
  sim::Engine engine(scene);
  engine.advance_to(1.0);
  CHECK(engine.lost_particles().empty());
  CHECK(engine.positions()[0].z() == Approx(lab.valley_depth + 0.01).margin(1e-3));
  CHECK(engine.velocities()[0].norm() < 0.05);
}
