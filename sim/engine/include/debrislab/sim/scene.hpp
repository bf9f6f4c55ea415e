// A DEM scene: everything a run needs, in SI units. Built from a scene file (scene_file.hpp) or by a
// scene builder (the lab flume), consumed by the engine. Plain data; no behaviour beyond lookups and the
// rule coverage both producers and the engine check.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products of Vec3

namespace debrislab::sim {

using Vec3 = Eigen::Vector3d;

/// PFC's dp_mode for the linear model's dashpots (PFC 5.0 manual, "Linear Model", dashpot modes).
enum class DashpotMode : int {
  full = 0,                           ///< normal and shear dashpots always on, tension allowed
  no_tension = 1,                     ///< total normal force clipped at zero
  no_shear_dashpot_sliding = 2,       ///< shear dashpot off while the contact slides
  no_tension_no_sliding_dashpot = 3,  ///< 1 and 2 (generic scenes; lab scenes use 0: docs/design.md)
};

/// Contact parameters of one pair of groups (ball-ball or ball-facet). Defaults: the paper's Table 2.
struct ContactParams {
  double modulus = 1.0e7;         ///< Ec [Pa], deformability method: kn = pi rmin^2 Ec / L
  double stiffness_ratio = 1.0;   ///< kappa = kn / ks
  double normal_damping = 0.4;    ///< bn, critical damping ratio of the normal dashpot
  double shear_damping = 0.2;     ///< bs, critical damping ratio of the shear dashpot
  double friction = 0.4;          ///< mu, Coulomb sliding friction
  double rolling_friction = 0.0;  ///< mur, rolling-resistance coefficient
  DashpotMode dashpot_mode = DashpotMode::no_tension_no_sliding_dashpot;
};

/// A sphere's initial state.
struct ParticleSpec {
  Vec3 position = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
  Vec3 angular_velocity = Vec3::Zero();
  double radius = 0.0;
  double density = 2650.0;
  int group = 0;        ///< index into Scene::particle_groups
  int size_class = -1;  ///< gradation size class, -1 where the scene has none
};

/// One triangle of a wall.
struct Triangle {
  Vec3 a, b, c;
};

/// A prescribed translation of a wall (as LIGGGHTS's `fix move/mesh linear` or a PFC wall velocity): the wall
/// moves at `velocity` from time `start` to time `end` and stands still before and after. Spheres touching it
/// see its velocity in the contact law; the work it does on them is booked in the energy budget.
struct WallMotion {
  Vec3 velocity = Vec3::Zero();                          ///< [m/s]
  double start = 0.0;                                    ///< [s]
  double end = std::numeric_limits<double>::infinity();  ///< [s]

  bool moves() const { return velocity != Vec3::Zero() && end > start; }
  /// How far the wall is from its scene position at time `t`.
  Vec3 displacement(double t) const {
    const double moving = t <= start ? 0.0 : (t < end ? t - start : end - start);
    return moving * velocity;
  }
  /// The wall's velocity at time `t`.
  Vec3 velocity_at(double t) const { return t >= start && t < end ? velocity : Vec3::Zero(); }
  /// How far the wall still travels after time `t`.
  double remaining_travel(double t) const {
    return moves() ? velocity.norm() * std::max(0.0, end - std::max(t, start)) : 0.0;
  }
};

/// A wall: one surface made of triangles, all in one facet group. Facets of one wall (and of touching
/// walls) give a sphere one consistent contact across shared edges and vertices.
struct WallSpec {
  std::string name;
  int facet_group = 0;  ///< index into Scene::facet_groups
  std::vector<Triangle> triangles;
  double removal_time = std::numeric_limits<double>::infinity();  ///< the wall is gone from this time on
  WallMotion motion;  ///< still unless set; triangles are its position before the motion starts
};

/// Contact parameters for a pair of named groups. `second_is_facet_group` selects ball-facet.
struct ContactRule {
  int first_group = 0;   ///< particle group
  int second_group = 0;  ///< particle group (ball-ball) or facet group (ball-facet)
  bool second_is_facet_group = false;
  ContactParams params;
};

/// Overrides of scene keys from the command line (`--set KEY=VALUE`, applied in order): KEY is the key's TOML
/// path ("lab.flume.start_angle_deg", "simulation.duration"; an element of an array of tables by its number
/// from 1, as messages count them: "particle.2.radius"), VALUE a TOML value ("50", "[0.0, 1.0, 0.0]", "true",
/// "\"coarse\""; a bare word is taken as a string). Tables on the path that are missing are made. The scene
/// is then checked exactly as if the file said so.
using SceneOverrides = std::vector<std::string>;

/// What becomes of a particle that leaves the domain.
enum class LostParticles {
  stop,    ///< the run stops with an error naming it (a blow-up, or a wall missing)
  delete_  ///< it is taken out of the run and counted (PFC's and LIGGGHTS's way): Engine::lost_particles()
};

/// Axis-aligned box outside which a particle counts as lost.
struct Domain {
  Vec3 lower = Vec3::Constant(-1.0e3);
  Vec3 upper = Vec3::Constant(1.0e3);
  LostParticles lost = LostParticles::stop;
};

/// The high-speed camera window: frames at `rate` per second between `start` and `end`.
struct HighSpeedWindow {
  double start = 0.0;
  double end = 0.0;
  double rate = 179.0;
};

struct Scene {
  std::string source_path;  ///< the scene file, for messages and provenance
  std::string source_text;  ///< its full text, stored in the run file
  /// The files the scene read besides its text (STL meshes, particle data files, a lab's gradation curve),
  /// in reading order: the run file records their SHA-256, so that a run is known to be of these contents.
  std::vector<std::string> input_files;

  std::vector<std::string> particle_groups;
  std::vector<std::string> facet_groups;
  std::vector<ParticleSpec> particles;
  /// The diameter range of each size class (ParticleSpec::size_class k: [edges[k], edges[k + 1])) [m], for
  /// the run file; empty without a gradation. The engine does not use it.
  std::vector<double> size_class_edges;
  std::vector<WallSpec> walls;
  std::vector<ContactRule> contacts;  ///< a pair without a rule is an input error when it can touch

  Vec3 gravity = Vec3(0.0, 0.0, -9.81);
  double time_step = 0.0;        ///< [s]; 0 means: safety_factor times the critical step
  double safety_factor = 0.5;    ///< largest allowed time_step / critical step
  double duration = 0.0;         ///< [s] simulated time
  double output_interval = 0.0;  ///< [s] between regular frames; 0: only the first and last frame
  std::optional<HighSpeedWindow> high_speed;
  double local_damping = 0.0;  ///< PFC local damping coefficient alpha (0: off)
  double neighbor_skin = 0.0;  ///< [m] skin added to contact range; 0: the smallest diameter. Speed only:
                               ///< results do not depend on it
  std::uint64_t seed = 0;
  Domain domain;
};

/// Two groups whose members can touch each other: two particle groups, or a particle group and a facet group.
struct GroupPair {
  int first_group = 0;   ///< particle group
  int second_group = 0;  ///< particle group or facet group
  bool second_is_facet_group = false;

  /// The groups' names in `scene`.
  const std::string& first_name(const Scene& scene) const;
  const std::string& second_name(const Scene& scene) const;
};

/// The pairs of groups that can touch and have no rule in `scene.contacts`, in group order: particle groups
/// that both have members (a group with itself needs two), a particle group with members and a facet group
/// with triangles. A run needs a rule for every pair that can touch: the scene reader and the engine refuse
/// a scene with any of these.
std::vector<GroupPair> uncovered_group_pairs(const Scene& scene);

}  // namespace debrislab::sim
