// The DEM engine: rigid spheres and triangle walls with PFC's linear contact model and rolling resistance.
//
// Particles are stored along a space-filling curve (re-sorted every 1000 steps), so that spheres near in
// space are near in memory; the public arrays stay in the scene's order. One step:
//
//   rebuild neighbours   (only when a particle moved more than skin/2, or after a re-sort: hierarchical grid
//         |               -> half pair list, contact history carried over by merging the sorted old and new
//         lists)
//   boundary pairs       the particles are split into contiguous parts of about equal work, one or more a
//         |               thread; the contacts of pairs between two parts are evaluated first and kept
//   per part             gravity and wall contacts (one consistent contact per touching surface point:
//                        shared edges and vertices are not counted twice), then every pair of the part's
//                        spheres, each contact added to both spheres at once, then central differences
//                        (velocities at half steps) with optional local damping
//
// Nothing is summed across threads with atomics, and each sphere's force is summed in one order fixed by
// the stored indices (the pairs it is partner of by ascending owner, then the pairs it owns by ascending
// partner), which the parts do not change: the state is bitwise identical for any number of threads.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "debrislab/sim/checkpoint.hpp"
#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// Where the energy of the system is, and where it went [J]. `total()` is conserved up to the
/// integration error: a growing total with no source means the run is unstable.
struct EnergyBudget {
  double kinetic_translational = 0.0;
  double kinetic_rotational = 0.0;
  double potential = 0.0;            ///< -m g . x, relative to the origin
  double strain = 0.0;               ///< elastic energy in the contact springs
  double dissipated_damping = 0.0;   ///< by the normal and shear dashpots
  double dissipated_friction = 0.0;  ///< by Coulomb slip (and shear springs released when contacts end)
  double dissipated_rolling = 0.0;   ///< by rolling-resistance slip
  double dissipated_local = 0.0;     ///< by PFC local damping
  double removed_with_walls = 0.0;   ///< strain energy of contacts with walls at the moment they were removed
  double wall_work = 0.0;            ///< work done on the particles by moving walls (an energy source)
  double removed_with_particles = 0.0;  ///< kinetic and potential energy of particles deleted as lost

  double kinetic() const { return kinetic_translational + kinetic_rotational; }
  double dissipated() const {
    return dissipated_damping + dissipated_friction + dissipated_rolling + dissipated_local +
           removed_with_walls;
  }
  /// Conserved: constant but for what moving walls put in, which wall_work takes out again.
  double total() const {
    return kinetic() + potential + strain + dissipated() - wall_work + removed_with_particles;
  }
};

/// Wall-clock seconds spent in each stage since the engine was made, and the neighbour builds among them.
struct StageTimes {
  double neighbor_build = 0.0;
  std::int64_t neighbor_builds = 0;  ///< lists built: a sphere moved beyond half the skin, or a re-sort
  std::int64_t near_selections = 0;  ///< the near pairs a step scans selected again (more often than builds)
  double ball_contacts = 0.0;
  double wall_contacts = 0.0;
  double integration = 0.0;
};

/// A particle that left the domain and was deleted (Domain::lost = delete), as it was when it left.
struct LostParticle {
  std::int32_t id = 0;           ///< index in the scene's particles
  double time = 0.0;             ///< [s] of the step at which it left
  double mass = 0.0;             ///< [kg]
  double radius = 0.0;           ///< [m]
  Vec3 position = Vec3::Zero();  ///< where it left (outside the domain)
  Vec3 velocity = Vec3::Zero();
  double energy = 0.0;  ///< [J] its kinetic and potential energy then (EnergyBudget::removed_with_particles)
};

/// The critical time step of a scene: the stiffest contact of its lightest sphere.
struct CriticalStep {
  double seconds = 0.0;  ///< sqrt(min(m / kn, I / (ks r^2))) of the limiting sphere
  double radius = 0.0;   ///< radius of that sphere [m]
  int particle = -1;
};

/// The critical step over all particles and the contact rules that can apply to them.
CriticalStep critical_time_step(const Scene& scene);

/// The time step a scene runs with: its own, or safety_factor times the critical step. Throws InputError
/// when the scene's step exceeds safety_factor times the critical step, saying what to change.
double checked_time_step(const Scene& scene);

class Engine {
 public:
  /// Prepares a scene: validates contact rules and the time step (InputError when they are wrong).
  explicit Engine(const Scene& scene);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// Advances one time step. Throws RunError on a blow-up (NaN, energy growing with no source, a particle
  /// outside the domain when the domain's `lost` is stop), naming the particle, the time and the likely
  /// cause. With `lost` delete a particle outside the domain is taken out of the run: it no longer moves or
  /// touches anything, and lost_particles() lists it.
  void step();
  /// Steps until time() >= `time` (within half a step).
  void advance_to(double time);

  double time() const;
  std::int64_t step_count() const;
  double time_step() const;
  std::size_t particle_count() const;
  /// Number of touching ball-ball and ball-facet contacts at the last step.
  std::size_t contact_count() const;
  /// The largest overlap at the current positions, over the smaller sphere's radius (a sphere's own radius
  /// against a facet); 0 when nothing touches.
  double largest_relative_overlap() const;

  /// Per-particle state in the scene's particle order, valid until the next step or restore (copied from the
  /// stored order by the first call after a change; do not call from two threads at once).
  std::span<const Vec3> positions() const;  ///< a deleted particle's is where it left the domain
  /// Velocities at the last half step (central differences).
  std::span<const Vec3> velocities() const;
  std::span<const Vec3> angular_velocities() const;
  std::span<const double> radii() const;
  std::span<const double> masses() const;

  EnergyBudget energy() const;
  /// Translational plus rotational kinetic energy [J] (cheaper than energy(): no contact terms).
  double kinetic_energy() const;
  /// Mass [kg] of the particles whose centre lies beyond x = `x` (cheaper than positions() and masses():
  /// no copy into the scene order).
  double mass_beyond_x(double x) const;
  StageTimes stage_times() const;
  /// The particles deleted so far, in the order they left (Domain::lost = delete).
  std::span<const LostParticle> lost_particles() const;

  /// Checks, from now on, every neighbour build, part plan and step's near pairs against their definitions
  /// the slow way (every pair and every facet within reach listed, the parts and their boundary lists
  /// consistent, every pair that touches among the pairs a step scans) and throws RunError naming what is
  /// wrong; O(N^2) a build, for tests and debugging. On by default in a build configured with
  /// -DDEBRISLAB_VALIDATE=ON. The results do not change.
  void set_validation(bool on);

  /// PFC local damping coefficient (0 switches it off), e.g. for settling before release.
  void set_local_damping(double alpha);
  /// Moves the time at which wall `wall` (an index into the scene's walls) is removed; +inf keeps it.
  /// A wall already removed stays removed.
  void set_wall_removal_time(std::size_t wall, double time);
  /// Gives wall `wall` a new motion (WallMotion{} holds it still), e.g. to keep a gate closed while a fill
  /// settles. Its facets keep their scene position as the start of the motion.
  void set_wall_motion(std::size_t wall, const WallMotion& motion);
  /// Starts a new phase at the current state: time and step count back to zero, the energy bookkeeping
  /// restarted (dissipation so far is forgotten, the current total is the new reference). Positions,
  /// velocities and contact history are kept. The lab calls this at the release of its settled fill.
  void restart_clock();

  /// The full state, for a bitwise-identical restart.
  Checkpoint checkpoint() const;
  /// Restores a state written by checkpoint() of an engine made from the same scene.
  void restore(const Checkpoint& checkpoint);
  /// A hash of the bits of the dynamic state (positions, velocities, spins, contact history).
  std::uint64_t state_hash() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace debrislab::sim
