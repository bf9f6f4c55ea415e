// Walls with a prescribed motion (WallMotion) against analytic answers: the wall's velocity enters the
// contact law, its work enters the energy budget, and a resumed motion continues bit for bit.
#include <catch2/catch.hpp>

#include <cmath>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "world.hpp"

using namespace debrislab;
using debrislab::sim::DashpotMode;
using debrislab::test::Vec3;

namespace {

constexpr double kG = 9.81;

/// A sphere at rest, no gravity, and a square wall below it moving up at `speed` from t = 0 to `end`.
sim::Scene struck_sphere(double damping, DashpotMode mode, double speed, double end) {
  const auto wall_law = test::law(damping, 0.0, mode);
  sim::Scene scene = test::make_world(wall_law, wall_law, 2.0e-7);
  test::add_sphere(scene, Vec3(0.0, 0.0, 0.01 + 1e-5), 0.01);
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.1);
  scene.walls[0].motion.velocity = Vec3(0.0, 0.0, speed);
  scene.walls[0].motion.end = end;
  return scene;
}

/// A sphere of radius kRadius resting (at its equilibrium overlap) on a level square plate centred on
/// `centre` with half side `half_size`, friction 0.3, that moves at `velocity` from t = 0 to t = 1 s; gravity
/// on.
constexpr double kRadius = 0.01;
sim::Scene sphere_on_plate(const Vec3& centre, double half_size, const Vec3& velocity) {
  const auto wall_law = test::law(0.4, 0.3, DashpotMode::no_tension_no_sliding_dashpot);
  sim::Scene scene = test::make_world(wall_law, wall_law, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -kG);
  const double overlap = test::sphere_mass(kRadius) * kG / (M_PI * kRadius * 1.0e7);
  test::add_sphere(scene, Vec3(0.0, 0.0, kRadius - overlap), kRadius);
  test::add_square(scene, centre, Vec3::UnitZ(), half_size);
  scene.walls[0].motion.velocity = velocity;
  scene.walls[0].motion.end = 1.0;
  return scene;
}

}  // namespace

TEST_CASE("a sphere struck by a wall moving at V leaves at (1 + e) V", "[physics][moving-walls]") {
  // In the wall's frame the sphere meets a still wall at V and leaves at e V: in the lab frame at (1 + e) V.
  // The wall keeps moving past the impact, so it acts as an infinite mass.
  const double b = 0.4;
  const double root = std::sqrt(1 - b * b);
  struct Case {
    DashpotMode mode;
    double restitution;
  };
  const Case cases[] = {
      {DashpotMode::full, std::exp(-M_PI * b / root)},
      {DashpotMode::no_tension, std::exp(-(b / root) * (M_PI - std::atan(2 * b * root / (1 - 2 * b * b))))},
  };
  for (const Case& c : cases) {
    const double speed = 0.5;
    sim::Engine engine(struck_sphere(b, c.mode, speed, 1.0));
    bool touched = false;
    for (int s = 0; s < 200000; ++s) {
      engine.step();
      const bool now = engine.contact_count() > 0;
      touched = touched || now;
      if (touched && !now) break;
    }
    REQUIRE(touched);
    CHECK(engine.velocities()[0].z() == Approx((1.0 + c.restitution) * speed).epsilon(0.005));
    // The wall's work is what the sphere gained plus what the dashpot took: the total stays put.
    const sim::EnergyBudget e = engine.energy();
    CHECK(e.wall_work > e.kinetic());
    // Central differences book the wall's work to first order in the step: 1e-3 of it over the contact.
    CHECK(e.total() == Approx(0.0).margin(1e-3 * e.wall_work));
  }
}

TEST_CASE("a sphere resting on a plate that drops away falls freely until it catches the plate",
          "[physics][moving-walls]") {
  // The plate moves down at v from t = 0: the sphere, no longer carried, falls at g (no tension in mode 3)
  // and meets the plate again at t = 2 v / g.
  const double v = 0.2;
  const sim::Scene scene = sphere_on_plate(Vec3::Zero(), 0.2, Vec3(0.0, 0.0, -v));
  sim::Engine engine(scene);
  const double z0 = engine.positions()[0].z();
  const double t = 0.03;  // well before the catch at 2 v / g = 0.041 s
  engine.advance_to(t);
  CHECK(engine.contact_count() == 0);
  CHECK(engine.velocities()[0].z() == Approx(-kG * t).epsilon(0.01));
  CHECK(engine.positions()[0].z() - z0 == Approx(-0.5 * kG * t * t).epsilon(0.02));
  engine.advance_to(0.2);  // carried down again at the plate's speed
  CHECK(engine.contact_count() == 1);
  CHECK(engine.velocities()[0].z() == Approx(-v).epsilon(0.02));
}

TEST_CASE("a plate sliding under a sphere drags it by friction until it rolls with the plate",
          "[physics][moving-walls]") {
  // A plate moving at V under a sphere at rest: friction mu m g accelerates the centre and spins it up until
  // the contact point moves with the plate, at v = 2/7 V (angular momentum about the contact point).
  const double speed = 0.7;
  const double r = kRadius;
  const sim::Scene scene = sphere_on_plate(Vec3(-0.3, 0.0, 0.0), 0.5, Vec3(speed, 0.0, 0.0));
  sim::Engine engine(scene);
  engine.advance_to(0.02);  // sliding: a = mu g until 2/7 V / (mu g) = 0.068 s
  CHECK(engine.velocities()[0].x() == Approx(0.3 * kG * 0.02).epsilon(0.02));
  engine.advance_to(0.3);
  CHECK(engine.velocities()[0].x() == Approx(2.0 / 7.0 * speed).epsilon(0.01));
  // At t = 1 s the plate stops under the rolling sphere. Its angular momentum about the contact point,
  // m r (2/7 V) + 2/5 m r^2 (-5/7 V / r), is zero: friction brings it to rest.
  engine.advance_to(1.3);
  CHECK(std::abs(engine.velocities()[0].x()) < 0.01 * speed);
  CHECK(engine.angular_velocities()[0].norm() * r < 0.01 * speed);
}

TEST_CASE("a run resumed during a wall's motion continues bit for bit", "[moving-walls]") {
  sim::Scene scene = struck_sphere(0.4, DashpotMode::full, 0.5, 1.0);
  scene.time_step = 1.0e-6;
  sim::Engine straight(scene);
  straight.advance_to(0.002);
  const Checkpoint cp = straight.checkpoint();
  straight.advance_to(0.004);
  sim::Engine resumed(scene);
  resumed.restore(cp);
  resumed.advance_to(0.004);
  CHECK(resumed.state_hash() == straight.state_hash());
  CHECK(resumed.energy().wall_work == straight.energy().wall_work);
}

TEST_CASE("a wall's motion in a scene file", "[moving-walls][scene]") {
  const std::string head = R"([simulation]
duration = 0.1

[groups]
particles = ["grain"]
facets = ["floor"]

[[particle]]
position = [0.0, 0.0, 0.05]
radius = 0.01

[[contact]]
between = ["grain", "floor"]

[[wall]]
type = "plane"
group = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = [0.5, 0.5]
)";
  const sim::Scene scene = sim::parse_scene(
      head + "motion = { velocity = [0.0, 0.0, 0.5], start = 0.01, end = 0.03 }\n", "s.toml");
  REQUIRE(scene.walls.size() == 1);
  const sim::WallMotion& m = scene.walls[0].motion;
  CHECK(m.velocity == Vec3(0.0, 0.0, 0.5));
  CHECK(m.start == 0.01);
  CHECK(m.end == 0.03);
  CHECK(m.displacement(0.0) == Vec3::Zero());
  CHECK(m.displacement(0.02).z() == Approx(0.005));
  CHECK(m.displacement(1.0).z() == Approx(0.01));
  CHECK(m.velocity_at(0.02) == Vec3(0.0, 0.0, 0.5));
  CHECK(m.velocity_at(0.05) == Vec3::Zero());

  const auto message = [&](const std::string& motion) {
    try {
      sim::parse_scene(head + motion, "s.toml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message("motion = { velocity = [0.0, 0.0, 0.5] }\n"), Catch::Contains("'end'"));
  CHECK_THAT(message("motion = { velocity = [0.0, 0.0, 0.5], start = 0.2, end = 0.1 }\n"),
             Catch::Contains("an end time after start = 0.2 s"));
  CHECK_THAT(message("motion = { velocity = [0.0, 0.5], end = 0.1 }\n"), Catch::Contains("velocity"));
  CHECK_THAT(message("motion = { velocity = [0.0, 0.0, 0.5], end = 0.1, speed = 2 }\n"),
             Catch::Contains("speed"));
}

TEST_CASE("a lab gate lifted at a given speed moves in its own plane and goes once clear",
          "[moving-walls][lab]") {
  const sim::LabScene lab =
      sim::parse_lab_scene("[lab]\nscale = 2.5\n[lab.bin]\ngate_lift_speed = 0.5\n", "lab.toml");
  CHECK(lab.gate_lift_speed == 0.5);
  const sim::Scene scene = sim::build_flume(lab);
  const sim::WallSpec* gate = nullptr;
  for (const auto& w : scene.walls) {
    if (w.name == "bin_gate") gate = &w;
  }
  REQUIRE(gate != nullptr);
  const double start = lab.start_angle_deg * M_PI / 180.0;
  CHECK(gate->motion.velocity.x() == Approx(0.5 * std::sin(start)));
  CHECK(gate->motion.velocity.z() == Approx(0.5 * std::cos(start)));
  CHECK(gate->motion.start == 0.0);
  CHECK(gate->motion.end == Approx(sim::bin_frame(lab).column_height / 0.5));
  CHECK(gate->removal_time == gate->motion.end);
  // The gate's plane contains its velocity: it slides past the fill, it does not push it.
  const Vec3 n =
      (gate->triangles[0].b - gate->triangles[0].a).cross(gate->triangles[0].c - gate->triangles[0].a);
  CHECK(std::abs(n.normalized().dot(gate->motion.velocity)) < 1e-12);

  const sim::LabScene instant = sim::parse_lab_scene("[lab]\nscale = 2.5\n", "lab.toml");
  for (const auto& w : sim::build_flume(instant).walls) {
    if (w.name == "bin_gate") CHECK((w.removal_time == 0.0 && !w.motion.moves()));
  }
  try {
    sim::parse_lab_scene("[lab]\n[lab.bin]\ngate_lift_speed = -1\n", "lab.toml");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()),
               Catch::Contains("gate_lift_speed") && Catch::Contains("a lifting speed in m/s"));
  }
}
