// Sphere-facet contacts at faces, edges, vertices and seams.
#include <catch2/catch.hpp>

#include <cmath>

#include "world.hpp"

using namespace debrislab;
using debrislab::sim::DashpotMode;
using debrislab::test::Vec3;

namespace {

sim::Scene one_triangle_world() {
  const auto wall = test::law(0.0, 0.0, DashpotMode::full);
  auto scene = test::make_world(wall, wall, 1.0e-6);
  sim::WallSpec w;
  w.triangles.push_back({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)});
  scene.walls.push_back(w);
  return scene;
}

/// Velocity direction after one step from rest: the direction of the contact force.
Vec3 push_direction(sim::Scene scene, const Vec3& centre) {
  test::add_sphere(scene, centre, 0.01);
  sim::Engine engine(scene);
  engine.step();
  return engine.velocities()[0].normalized();
}

}  // namespace

TEST_CASE("a sphere over a facet's edge or corner is pushed radially from the closest point", "[walls]") {
  const auto scene = one_triangle_world();
  // Beside the edge y = 0: closest point (0.5, 0, 0), push along (0, -1, 1) / sqrt 2.
  const Vec3 edge = push_direction(scene, Vec3(0.5, -0.005, 0.005));
  CHECK(edge.isApprox(Vec3(0.0, -1.0, 1.0).normalized(), 1e-9));
  // Beyond the corner (0, 0, 0).
  const Vec3 corner = push_direction(scene, Vec3(-0.004, -0.004, 0.004));
  CHECK(corner.isApprox(Vec3(-1.0, -1.0, 1.0).normalized(), 1e-9));
  // Over the face: straight up.
  const Vec3 face = push_direction(scene, Vec3(0.2, 0.2, 0.005));
  CHECK(face.isApprox(Vec3::UnitZ(), 1e-12));
}

TEST_CASE("a sphere resting on the seam of two coplanar triangles feels one contact", "[walls]") {
  const double r = 0.01;
  const auto wall = test::law(0.7, 0.5, DashpotMode::no_tension_no_sliding_dashpot);
  auto scene = test::make_world(wall, wall, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -9.81);
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.5);  // its diagonal runs through the origin
  // Put the sphere on the diagonal seam between the two triangles.
  test::add_sphere(scene, Vec3(0.1, 0.1, r), r);
  sim::Engine engine(scene);
  engine.advance_to(0.05);
  const double kn = M_PI * r * 1.0e7;
  const double overlap = r - engine.positions()[0].z();
  // One contact: the overlap carries the weight alone (two counted contacts would halve it). 0.5 %.
  CHECK(overlap == Approx(test::sphere_mass(r) * 9.81 / kn).epsilon(0.005));
}

TEST_CASE("a sphere rolling across a seam between coplanar triangles feels no bump", "[walls]") {
  const double r = 0.01;
  const auto wall = test::law(0.4, 0.5, DashpotMode::no_tension_no_sliding_dashpot);
  auto scene = test::make_world(wall, wall, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -9.81);
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.5);
  const double kn = M_PI * r * 1.0e7;
  const double overlap = test::sphere_mass(r) * 9.81 / kn;
  // Rolling along +x at y = 0.05, it crosses the diagonal seam at x = 0.05.
  test::add_sphere(scene, Vec3(-0.05, 0.05, r - overlap), r, Vec3(0.5, 0.0, 0.0), Vec3(0.0, 0.5 / r, 0.0));
  sim::Engine engine(scene);
  double lowest = 1.0, highest = -1.0;
  while (engine.time() < 0.4) {
    engine.step();
    lowest = std::min(lowest, engine.positions()[0].z());
    highest = std::max(highest, engine.positions()[0].z());
  }
  REQUIRE(engine.positions()[0].x() > 0.1);  // it did cross the seam
  // The height stays within 1 % of the static overlap throughout.
  CHECK(highest - lowest < 0.01 * overlap);
  CHECK(std::abs(engine.velocities()[0].z()) < 1e-4);
}

TEST_CASE("a wall removed at a given time lets the sphere resting on it fall", "[walls]") {
  const double r = 0.01;
  const auto wall = test::law(0.7, 0.5, DashpotMode::no_tension_no_sliding_dashpot);
  auto scene = test::make_world(wall, wall, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -9.81);
  test::add_square(scene, Vec3::Zero(), Vec3::UnitZ(), 0.5);
  scene.walls.back().removal_time = 0.02;
  test::add_sphere(scene, Vec3(0.1, 0.1, r), r);
  sim::Engine engine(scene);
  engine.advance_to(0.019);
  const double resting = engine.positions()[0].z();
  CHECK(resting == Approx(r).margin(1e-4));
  engine.advance_to(0.12);
  // Free fall for 0.1 s after the removal: 9.81 * 0.1^2 / 2 = 49 mm (1 % for the step at which it goes).
  CHECK(resting - engine.positions()[0].z() == Approx(0.5 * 9.81 * 0.1 * 0.1).epsilon(0.01));
  CHECK(engine.contact_count() == 0);
}
