// One-line set-ups of small scenes for the engine's tests.
#pragma once

#include <cmath>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::test {

using sim::Vec3;

/// A scene with one particle group "grain" and one facet group "wall", no gravity, the given laws.
inline sim::Scene make_world(const sim::ContactParams& ball_ball, const sim::ContactParams& ball_wall,
                             double time_step) {
  sim::Scene scene;
  scene.source_path = "test";
  scene.particle_groups = {"grain"};
  scene.facet_groups = {"wall"};
  scene.gravity = Vec3::Zero();
  scene.time_step = time_step;
  scene.safety_factor = 1.0;
  scene.contacts.push_back({0, 0, false, ball_ball});
  scene.contacts.push_back({0, 0, true, ball_wall});
  return scene;
}

inline int add_sphere(sim::Scene& scene, const Vec3& position, double radius,
                      const Vec3& velocity = Vec3::Zero(), const Vec3& spin = Vec3::Zero()) {
  sim::ParticleSpec p;
  p.position = position;
  p.velocity = velocity;
  p.angular_velocity = spin;
  p.radius = radius;
  scene.particles.push_back(p);
  return static_cast<int>(scene.particles.size()) - 1;
}

/// A square of side 2 * half_size centred on `centre`, facing `normal`, as two triangles of one wall.
inline void add_square(sim::Scene& scene, const Vec3& centre, const Vec3& normal, double half_size) {
  const Vec3 n = normal.normalized();
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 u = n.cross(helper).normalized() * half_size;
  const Vec3 v = n.cross(u).normalized() * half_size;
  sim::WallSpec wall;
  wall.name = "square";
  wall.triangles.push_back({centre - u - v, centre + u - v, centre + u + v});
  wall.triangles.push_back({centre - u - v, centre + u + v, centre - u + v});
  scene.walls.push_back(wall);
}

/// A contact law with the paper's stiffness and the given damping ratio, friction and mode.
inline sim::ContactParams law(double damping, double friction, sim::DashpotMode mode,
                              double rolling_friction = 0.0) {
  sim::ContactParams p;
  p.normal_damping = damping;
  p.shear_damping = damping;
  p.friction = friction;
  p.rolling_friction = rolling_friction;
  p.dashpot_mode = mode;
  return p;
}

inline double sphere_mass(double radius, double density = 2650.0) {
  return 4.0 / 3.0 * M_PI * radius * radius * radius * density;
}

}  // namespace debrislab::test
