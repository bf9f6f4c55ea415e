// Verification of the engine against analytic answers (docs/design.md, "The physical model").
// Tolerances are stated per test; they cover the central-difference discretisation at the chosen steps.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "world.hpp"

using namespace debrislab;
using debrislab::sim::DashpotMode;
using debrislab::test::Vec3;

namespace {

constexpr double kG = 9.81;

struct Impact {
  double restitution = 0.0;
  double duration = 0.0;
  double energy_ratio = 0.0;  // kinetic energy after / before
};

/// Two equal spheres meeting head-on without gravity: restitution from the velocities after separation.
Impact head_on_impact(double damping, DashpotMode mode, double r1 = 0.01, double r2 = 0.01) {
  const double speed = 0.5;
  auto scene = test::make_world(test::law(damping, 0.0, mode), test::law(damping, 0.0, mode), 2.0e-7);
  test::add_sphere(scene, Vec3(0.0, 0.0, 0.0), r1, Vec3(speed, 0.0, 0.0));
  test::add_sphere(scene, Vec3(r1 + r2 + 1e-5, 0.0, 0.0), r2, Vec3(-speed, 0.0, 0.0));
  sim::Engine engine(scene);
  const double before = engine.energy().kinetic();
  int touching_steps = 0;
  bool touched = false;
  for (int s = 0; s < 200000; ++s) {
    engine.step();
    const bool now = engine.contact_count() > 0;
    touching_steps += now ? 1 : 0;
    touched = touched || now;
    if (touched && !now) break;
  }
  REQUIRE(touched);
  const auto v = engine.velocities();
  Impact result;
  result.restitution = (v[1].x() - v[0].x()) / (2.0 * speed);
  result.duration = touching_steps * engine.time_step();
  result.energy_ratio = engine.energy().kinetic() / before;
  return result;
}

double omega0(double r1, double r2) {
  const auto k = M_PI * std::min(r1, r2) * std::min(r1, r2) * 1.0e7 / (r1 + r2);
  const double m1 = test::sphere_mass(r1), m2 = test::sphere_mass(r2);
  return std::sqrt(k / (m1 * m2 / (m1 + m2)));
}

}  // namespace

TEST_CASE("normal impact with damping 0.4, tension allowed: e = exp(-pi b / sqrt(1 - b^2))", "[physics]") {
  const double b = 0.4;
  const double expected = std::exp(-M_PI * b / std::sqrt(1 - b * b));  // 0.254
  for (DashpotMode mode : {DashpotMode::full, DashpotMode::no_shear_dashpot_sliding}) {
    const Impact impact = head_on_impact(b, mode);
    // 0.5 %: the contact lasts about 3,000 steps here.
    CHECK(impact.restitution == Approx(expected).epsilon(0.005));
    CHECK(impact.duration == Approx(M_PI / (omega0(0.01, 0.01) * std::sqrt(1 - b * b))).epsilon(0.005));
  }
  CHECK(expected == Approx(0.254).margin(0.0005));
}

TEST_CASE("normal impact with damping 0.4, no tension: Schwager and Poeschel's e = 0.364", "[physics]") {
  const double b = 0.4;
  const double root = std::sqrt(1 - b * b);
  const double expected = std::exp(-(b / root) * (M_PI - std::atan(2 * b * root / (1 - 2 * b * b))));
  CHECK(expected == Approx(0.364).margin(0.0005));
  // The contact ends when the force reaches zero, before the overlap does.
  const double duration = (M_PI - std::atan(2 * b * root / (1 - 2 * b * b))) / (omega0(0.01, 0.01) * root);
  for (DashpotMode mode : {DashpotMode::no_tension, DashpotMode::no_tension_no_sliding_dashpot}) {
    const Impact impact = head_on_impact(b, mode);
    // With no tension the spheres separate after the force vanished while still overlapping, so the
    // measured touching time runs until the overlap closes: compare e (0.5 %) and bound the duration.
    CHECK(impact.restitution == Approx(expected).epsilon(0.005));
    CHECK(impact.duration >= duration * 0.995);
  }
}

TEST_CASE("normal impact without damping conserves energy and lasts pi / omega0", "[physics]") {
  const Impact impact = head_on_impact(0.0, DashpotMode::full);
  CHECK(impact.restitution == Approx(1.0).epsilon(1e-4));
  CHECK(impact.energy_ratio == Approx(1.0).epsilon(1e-4));
  CHECK(impact.duration == Approx(M_PI / omega0(0.01, 0.01)).epsilon(0.005));
}

TEST_CASE("unequal spheres use the deformability stiffness of the smaller one", "[physics]") {
  // r = 4 mm against r = 30 mm: k = pi (4 mm)^2 Ec / 34 mm; the duration of an undamped impact is pi /
  // omega0.
  const Impact impact = head_on_impact(0.0, DashpotMode::full, 0.004, 0.03);
  CHECK(impact.duration == Approx(M_PI / omega0(0.004, 0.03)).epsilon(0.005));
}

namespace {

/// A sphere resting on a large incline of `angle_deg` through the origin (descending along +x).
struct Incline {
  sim::Scene scene;
  Vec3 downslope;
  Vec3 normal;
};

Incline make_incline(double angle_deg, double friction, double rolling_friction, double radius) {
  const double a = angle_deg * M_PI / 180.0;
  Incline incline;
  incline.normal = Vec3(std::sin(a), 0.0, std::cos(a));
  incline.downslope = Vec3(std::cos(a), 0.0, -std::sin(a));
  const auto wall = test::law(0.4, friction, DashpotMode::no_tension_no_sliding_dashpot, rolling_friction);
  incline.scene = test::make_world(wall, wall, 1.0e-5);
  incline.scene.gravity = Vec3(0.0, 0.0, -kG);
  test::add_square(incline.scene, Vec3::Zero(), incline.normal, 2.0);
  // Start at the equilibrium overlap m g cos / kn, so that the sphere does not bounce.
  const double kn = M_PI * radius * 1.0e7;
  const double overlap = test::sphere_mass(radius) * kG * std::cos(a) / kn;
  test::add_sphere(incline.scene, (radius - overlap) * incline.normal - 1.0 * incline.downslope, radius);
  return incline;
}

/// Mean acceleration along `direction` between t1 and t2.
double acceleration(sim::Engine& engine, const Vec3& direction, double t1, double t2) {
  engine.advance_to(t1);
  const double v1 = engine.velocities()[0].dot(direction);
  const double time1 = engine.time();
  engine.advance_to(t2);
  return (engine.velocities()[0].dot(direction) - v1) / (engine.time() - time1);
}

}  // namespace

TEST_CASE("a sphere sliding on a 40 deg facet with friction 0.15 accelerates at g (sin - mu cos)",
          "[physics]") {
  // mu < 2/7 tan(40 deg) = 0.24: the sphere cannot roll without slipping, so it slides all the way.
  Incline incline = make_incline(40.0, 0.15, 0.0, 0.01);
  sim::Engine engine(incline.scene);
  const double a = 40.0 * M_PI / 180.0;
  // 0.5 %: the contact oscillation has decayed after 0.05 s.
  CHECK(acceleration(engine, incline.downslope, 0.05, 0.25) ==
        Approx(kG * (std::sin(a) - 0.15 * std::cos(a))).epsilon(0.005));
}

TEST_CASE("a sphere rolling without slip on a rough incline accelerates at 5/7 g sin", "[physics]") {
  Incline incline = make_incline(20.0, 0.6, 0.0, 0.01);
  sim::Engine engine(incline.scene);
  const double a = 20.0 * M_PI / 180.0;
  // 1 %: the shear spring oscillates about its mean while the sphere rolls.
  CHECK(acceleration(engine, incline.downslope, 0.05, 0.25) ==
        Approx(5.0 / 7.0 * kG * std::sin(a)).epsilon(0.01));
  const Vec3 v = engine.velocities()[0];
  const Vec3 w = engine.angular_velocities()[0];
  // Rolling: the contact point is at rest, |v| = |w| r.
  CHECK(v.norm() == Approx(w.norm() * 0.01).epsilon(0.01));
}

TEST_CASE("rolling resistance decelerates a rolling sphere at 5/7 mur g and stops it at v0^2 / (2 a)",
          "[physics]") {
  const double r = 0.01, mur = 0.1, v0 = 0.5;
  Incline flat = make_incline(0.0, 0.5, mur, r);
  flat.scene.particles[0].velocity = v0 * flat.downslope;
  flat.scene.particles[0].angular_velocity = Vec3(0.0, v0 / r, 0.0);
  sim::Engine engine(flat.scene);
  const double expected = 5.0 / 7.0 * mur * kG;
  const Vec3 start = engine.positions()[0];
  // 1 %: the rolling spring reaches its limit within a few milliseconds.
  CHECK(-acceleration(engine, flat.downslope, 0.05, 0.5) == Approx(expected).epsilon(0.01));
  engine.advance_to(1.2);
  CHECK(engine.velocities()[0].norm() < 1e-3);
  // 1 %: the distance travelled until rest.
  CHECK((engine.positions()[0] - start).dot(flat.downslope) ==
        Approx(v0 * v0 / (2.0 * expected)).epsilon(0.01));
}

TEST_CASE("the time step is checked against the critical step of the smallest sphere", "[physics]") {
  auto scene = test::make_world(test::law(0.4, 0.4, DashpotMode::no_tension_no_sliding_dashpot),
                                test::law(0.4, 0.4, DashpotMode::no_tension_no_sliding_dashpot), 1.0e-3);
  scene.safety_factor = 0.5;
  test::add_sphere(scene, Vec3::Zero(), 0.002);
  test::add_sphere(scene, Vec3(1.0, 0.0, 0.0), 0.03);
  const auto critical = sim::critical_time_step(scene);
  // sqrt(min(m / kn, I / (ks r^2))) = sqrt(0.4 m / (pi r Ec)) for kappa = 1, of the 2 mm sphere.
  const double m = test::sphere_mass(0.002);
  CHECK(critical.seconds == Approx(std::sqrt(0.4 * m / (M_PI * 0.002 * 1.0e7))).epsilon(1e-12));
  CHECK(critical.radius == 0.002);
  CHECK(critical.seconds == Approx(2.38e-5).epsilon(0.01));
  CHECK_THROWS_WITH(sim::Engine(scene),
                    Catch::Contains("exceeds safety_factor") && Catch::Contains("r = 2 mm"));
  scene.time_step = 0.0;
  CHECK(sim::checked_time_step(scene) == Approx(0.5 * critical.seconds));
}

TEST_CASE("local damping settles a bouncing sphere and books its work", "[physics]") {
  auto scene = test::make_world(test::law(0.0, 0.5, DashpotMode::full),
                                test::law(0.0, 0.5, DashpotMode::full), 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -kG);
  scene.local_damping = 0.7;
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.5);
  test::add_sphere(scene, Vec3(0.0, 0.0, 0.05), 0.01);
  sim::Engine engine(scene);
  const double start = engine.energy().total();
  engine.advance_to(0.5);
  const auto e = engine.energy();
  // No dashpots: everything the sphere lost went through local damping.
  CHECK(e.kinetic() < 1e-6);
  CHECK(e.dissipated_damping == 0.0);
  CHECK(e.dissipated_local > 0.9 * test::sphere_mass(0.01) * kG * 0.04);
  // 2 %: the budget is booked with half-step velocities.
  CHECK(e.total() == Approx(start).epsilon(0.02));
}

TEST_CASE("a blow-up stops the run with the particle, the time and the likely cause", "[physics]") {
  // A time step far above the critical one, allowed by a careless safety factor.
  auto scene = test::make_world(test::law(0.0, 0.5, DashpotMode::full),
                                test::law(0.0, 0.5, DashpotMode::full), 1.0e-3);
  scene.safety_factor = 100.0;
  scene.gravity = Vec3(0.0, 0.0, -kG);
  scene.domain.lower = Vec3::Constant(-1.0);
  scene.domain.upper = Vec3::Constant(1.0);
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.5);
  for (int k = 0; k < 20; ++k) test::add_sphere(scene, Vec3(0.0, 0.0, 0.0095 + 0.0195 * k), 0.01);
  sim::Engine engine(scene);
  try {
    engine.advance_to(1.0);
    FAIL("the unstable run was not stopped");
  } catch (const RunError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("particle") && Catch::Contains("t = "));
    CHECK_THAT(message, Catch::Contains("time step") || Catch::Contains("left the domain"));
  }
}

TEST_CASE("every shipped generic scene simulates", "[physics]") {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(DEBRISLAB_SOURCE_DIR "/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    std::ifstream in(entry.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (sim::is_lab_scene(text)) continue;
    INFO(entry.path().string());
    sim::Engine engine(sim::read_scene_file(entry.path().string()));
    for (int k = 0; k < 20; ++k) engine.step();
    CHECK(engine.step_count() == 20);
    for (const Vec3& x : engine.positions()) CHECK(x.allFinite());
    ++scenes;
  }
  CHECK(scenes >= 4);
}

TEST_CASE("the shipped incline scene: the sphere slips down 40 deg at g (sin 40 - 0.15 cos 40)",
          "[physics]") {
  // Rolling without slip needs friction >= 2/7 tan 40 = 0.24; at 0.15 the sphere rolls and slips, and its
  // centre takes the sliding acceleration whatever its spin.
  sim::Engine engine(sim::read_scene_file(DEBRISLAB_SOURCE_DIR "/scenes/incline_slide.toml"));
  engine.advance_to(0.2);
  const double angle = 40.0 * std::acos(-1.0) / 180.0;
  const Vec3 down_slope(std::cos(angle), 0.0, -std::sin(angle));
  const double expected = kG * (std::sin(angle) - 0.15 * std::cos(angle)) * engine.time();
  CHECK(engine.velocities()[0].dot(down_slope) == Approx(expected).epsilon(0.02));
}
