// Contacts evaluated in batches, in structure-of-arrays form: ball-ball contacts and ball-facet contacts.
//
// The law of one contact (contact_law.hpp) is a chain of roots and divisions, each waiting for the one
// before: the stiffness, the rotation of the stored springs into the contact plane, their lengths, the
// Coulomb and rolling caps. Evaluated one contact after the other, a contact waited ~140 cycles on that
// chain. Here the contacts of a stretch of pairs (or of spheres, against walls) are gathered first, and each
// stage of the law runs as a loop over all of them: the iterations are independent, the processor overlaps
// them, and the compiler vectorises them (contact_batch.cpp, at -O3 in every build; -fno-trapping-math lets
// it compute both sides of a choice). Every contact still goes through exactly the operations, in exactly
// the order, of `contact::evaluate` with `make_contact_law`, so the results are the same bits (tested).
// What the scalar law decides with a branch is computed both ways here and chosen.
//
// The two kinds differ only in the contact's frame (where the contact point is, which stiffness and
// effective values the law takes) and in the moments the force has about the centres; the shear spring
// with its slider and dashpot and the rolling resistance are the same stages (ContactLanes).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "contact_law.hpp"

namespace debrislab::sim::contact {

/// What both batches share: up to kCapacity contacts' parameters, history, the quantities between the law's
/// stages, and the stages after the contact's frame (shear, rolling resistance).
struct ContactLanes {
  static constexpr std::size_t kCapacity = 32;
  template <typename T>
  using Lanes = std::array<T, kCapacity>;
  using Vec3Lanes = std::array<Lanes<double>, 3>;

  std::size_t size = 0;

  // The contact's parameters.
  Lanes<double> modulus, stiffness_ratio, normal_damping, shear_damping, friction, rolling_friction;
  // 0 or 1, from the dashpot mode (doubles, so that every lane has one width).
  Lanes<double> tension_allowed, dashpot_while_sliding;

  // The history: the shear spring force on i (in and out), the rolling moment on i (in, out).
  Vec3Lanes spring, moment, rolling_moment;

  // Outputs: the force on i (the partner gets the opposite), its moment on i about i's centre with the
  // rolling moment, the energy dissipated by the normal dashpot, the shear dashpot, the Coulomb slider and
  // the rolling slip.
  Vec3Lanes force, moment_i;
  Lanes<double> normal_dashpot_work, shear_dashpot_work, slip, rolling_slip;

  // Between the stages.
  Vec3Lanes normal, shear_velocity, relative_spin;
  Lanes<double> normal_spring, normal_force, shear_stiffness, shear_damper, rolling_stiffness, rolling_arm;

  bool full() const { return size == kCapacity; }

  History history(std::size_t s) const { return {lane(spring, s), lane(rolling_moment, s)}; }
  Vec3 force_on_i(std::size_t s) const { return lane(force, s); }
  Vec3 moment_on_i(std::size_t s) const { return lane(moment_i, s); }
  Vec3 normal_of(std::size_t s) const { return lane(normal, s); }

  /// Lane s of `v` as a vector.
  static Vec3 lane(const Vec3Lanes& v, std::size_t s) { return {v[0][s], v[1][s], v[2][s]}; }

 protected:
  /// Stores lane s's parameters and history.
  void add_law(std::size_t s, const ContactParams& params, const History& history) {
    for (int c = 0; c < 3; ++c) {
      spring[c][s] = history.shear_spring[c];
      moment[c][s] = history.rolling_moment[c];
    }
    modulus[s] = params.modulus;
    stiffness_ratio[s] = params.stiffness_ratio;
    normal_damping[s] = params.normal_damping;
    shear_damping[s] = params.shear_damping;
    friction[s] = params.friction;
    rolling_friction[s] = params.rolling_friction;
    tension_allowed[s] = allows_tension(params.dashpot_mode) ? 1.0 : 0.0;
    dashpot_while_sliding[s] = contact::dashpot_while_sliding(params.dashpot_mode) ? 1.0 : 0.0;
  }

  /// make_contact_law's coefficients from the stiffness, the effective radius and the effective mass, and
  /// the normal force (NormalSpringDashpot) with its dashpot's work; `n` the unit normal, `vc` the velocity
  /// of the partner relative to i at the contact point.
  void law_and_normal_force(std::size_t s, const Stiffness& k, double radius, double mass, double overlap,
                            const double n[3], const double vc[3], double dt) {
    const double kn = k.normal, ks = k.shear;
    const double cn = dashpot_coefficient(normal_damping[s], mass, kn);
    shear_stiffness[s] = ks;
    shear_damper[s] = dashpot_coefficient(shear_damping[s], mass, ks);
    rolling_stiffness[s] = ks * radius * radius;
    rolling_arm[s] = rolling_friction[s] * radius;

    const double vn = dot(vc, n);
    const double overlap_rate = -vn;
    const double spring_normal = kn * overlap;
    const double total = kn * overlap + cn * overlap_rate;
    const double fn = tension_allowed[s] != 0.0 ? total : clip_negative(total);
    normal_spring[s] = spring_normal;
    normal_force[s] = fn;
    normal_dashpot_work[s] = (fn - spring_normal) * overlap_rate * dt;
    for (int c = 0; c < 3; ++c) {
      normal[c][s] = n[c];
      shear_velocity[c][s] = vc[c] - vn * n[c];
    }
  }

  /// ShearSpringSlider::update: rotate, advance, cap, add the dashpot; then the total force.
  void shear(double dt) {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      const double ks = shear_stiffness[s];
      double f[3], vs[3], n[3];
      load(shear_velocity, s, vs);
      load(normal, s, n);
      rotate_into_plane(spring, s, n, f);
      for (int c = 0; c < 3; ++c) f[c] = f[c] + ks * dt * vs[c];
      const double limit = friction[s] * clip_negative(normal_spring[s]);
      const double trial = std::sqrt(dot(f, f));
      const bool sliding = trial > limit;
      const double excess_work = limit * (trial - limit) / ks;
      const double ratio = limit / trial;
      slip[s] = 0.0 + ((sliding & (ks > 0.0)) ? excess_work : 0.0);
      const double cap = trial > 0.0 ? ratio : 0.0;
      const bool dashpot_acts = !sliding | (dashpot_while_sliding[s] != 0.0);
      double dashpot[3];
      for (int c = 0; c < 3; ++c) {
        const double capped = f[c] * cap;
        f[c] = sliding ? capped : f[c];
        spring[c][s] = f[c];
        dashpot[c] = shear_damper[s] * vs[c];
      }
      const double dashpot_energy = dot(dashpot, vs) * dt;
      shear_dashpot_work[s] = dashpot_acts ? dashpot_energy : 0.0;
      for (int c = 0; c < 3; ++c) {
        const double with_dashpot = f[c] + dashpot[c];
        force[c][s] = (dashpot_acts ? with_dashpot : f[c]) - normal_force[s] * n[c];
      }
    }
  }

  /// RollingResistance::update: the new stored moment in rolling_moment, its slip's work in rolling_slip.
  void rolling(double dt) {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      const double kr = rolling_stiffness[s];
      double m[3], n[3], w[3], bending[3];
      load(normal, s, n);
      load(relative_spin, s, w);
      rotate_into_plane(moment, s, n, m);
      const double spin_normal = dot(w, n);
      for (int c = 0; c < 3; ++c) {
        bending[c] = w[c] - spin_normal * n[c];
        m[c] = m[c] + kr * dt * bending[c];
      }
      const double limit = rolling_arm[s] * clip_negative(normal_spring[s]);
      const double trial = std::sqrt(dot(m, m));
      const bool slipping = trial > limit;
      const double excess_work = limit * (trial - limit) / kr;
      const double ratio = limit / trial;
      rolling_slip[s] = 0.0 + (slipping ? excess_work : 0.0);
      const double cap = trial > 0.0 ? ratio : 0.0;
      for (int c = 0; c < 3; ++c) {
        const double capped = m[c] * cap;
        rolling_moment[c][s] = slipping ? capped : m[c];
      }
    }
    // Without a rolling spring (kr <= 0) the stored moment stays as it is, neither rotated nor capped.
    for (std::size_t s = 0; s < count; ++s) {
      if (!(rolling_stiffness[s] <= 0.0)) continue;  // the test of RollingResistance::update, NaN included
      for (int c = 0; c < 3; ++c) rolling_moment[c][s] = moment[c][s];
      rolling_slip[s] = 0.0 + 0.0;
    }
  }

  // a x b, in the order of Eigen's cross().
  static void cross(const double a[3], const double b[3], double out[3]) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
  }
  static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  static double clip_negative(double x) { return x < 0.0 ? 0.0 : x; }  // std::max(x, 0.0)

  static void load(const Vec3Lanes& v, std::size_t s, double out[3]) {
    for (int c = 0; c < 3; ++c) out[c] = v[c][s];
  }

  /// contact::rotate_into_plane of the stored vector v[.][s] about the unit normal n, into `out`.
  static void rotate_into_plane(const Vec3Lanes& v, std::size_t s, const double n[3], double out[3]) {
    double stored[3], projected_v[3];
    load(v, s, stored);
    const double before = dot(stored, stored);
    const double along = dot(stored, n);
    for (int c = 0; c < 3; ++c) projected_v[c] = stored[c] - along * n[c];
    const double projected = dot(projected_v, projected_v);
    const double scale = std::sqrt(before / projected);
    for (int c = 0; c < 3; ++c) {
      const double scaled = projected_v[c] * scale;
      const double rotated = projected > 0.0 ? scaled : projected_v[c];
      out[c] = before == 0.0 ? stored[c] : rotated;
    }
  }
};

/// Up to kCapacity touching ball-ball contacts: what `add` takes, what `evaluate` gives.
struct BallContactBatch : ContactLanes {
  Lanes<std::int32_t> pair;  ///< the caller's index of each contact

  // Inputs: i, j, their offset d = xj - xi with |d|^2 < (ri + rj)^2.
  Vec3Lanes d, vi, vj, wi, wj;
  Lanes<double> distance2, ri, rj, mi, mj;

  // Output besides the force and the moment on i: the moment on j.
  Vec3Lanes moment_j;
  // Between the stages: the lever arms of the contact point along the normal.
  Lanes<double> arm_i, arm_j;

  void add(std::int32_t k, const Vec3& offset, double offset2, double radius_i, double radius_j,
           double mass_i, double mass_j, const Vec3& velocity_i, const Vec3& velocity_j, const Vec3& spin_i,
           const Vec3& spin_j, const ContactParams& params, const History& history) {
    const std::size_t s = size++;
    pair[s] = k;
    for (int c = 0; c < 3; ++c) {
      d[c][s] = offset[c];
      vi[c][s] = velocity_i[c];
      vj[c][s] = velocity_j[c];
      wi[c][s] = spin_i[c];
      wj[c][s] = spin_j[c];
    }
    distance2[s] = offset2;
    ri[s] = radius_i;
    rj[s] = radius_j;
    mi[s] = mass_i;
    mj[s] = mass_j;
    add_law(s, params, history);
  }

  Vec3 moment_on_j(std::size_t s) const { return lane(moment_j, s); }
  /// What the contact dissipated, summed as `contact::evaluate` sums it into a fresh Dissipation.
  Dissipation dissipation(std::size_t s) const {
    return {0.0 + normal_dashpot_work[s] + shear_dashpot_work[s], slip[s], rolling_slip[s]};
  }

  /// Evaluates all contacts over the time step `dt`: forces, moments, dissipation, and the new history.
  void evaluate(double dt);

 private:
  /// The contact frame (the contact point midway through the overlap), the relative velocities, the law
  /// with ball_ball_stiffness, the effective radius and mass, and the normal force.
  void frame_and_normal_force(double dt) {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      const double distance = std::sqrt(distance2[s]);
      const double overlap = ri[s] + rj[s] - distance;
      arm_i[s] = ri[s] - 0.5 * overlap;
      arm_j[s] = -(rj[s] - 0.5 * overlap);
      double n[3], a_i[3], a_j[3], w_i[3], w_j[3];
      load(wi, s, w_i);
      load(wj, s, w_j);
      for (int c = 0; c < 3; ++c) {
        n[c] = d[c][s] / distance;
        a_i[c] = arm_i[s] * n[c];
        a_j[c] = arm_j[s] * n[c];
      }
      double spin_j_arm[3], spin_i_arm[3], vc[3];
      cross(w_j, a_j, spin_j_arm);
      cross(w_i, a_i, spin_i_arm);
      for (int c = 0; c < 3; ++c) {
        vc[c] = (vj[c][s] + spin_j_arm[c]) - (vi[c][s] + spin_i_arm[c]);
        relative_spin[c][s] = w_j[c] - w_i[c];
      }
      const Stiffness k = ball_ball_stiffness(ri[s], rj[s], modulus[s], stiffness_ratio[s]);
      const double radius = ri[s] * rj[s] / (ri[s] + rj[s]);
      const double mass = mi[s] * mj[s] / (mi[s] + mj[s]);
      law_and_normal_force(s, k, radius, mass, overlap, n, vc, dt);
    }
  }

  /// The moments on i and j of the contact force, acting at the contact point, and the rolling moment on i.
  void moments() {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      double f[3], minus_f[3], a_i[3], a_j[3], m[3];
      load(force, s, f);
      load(rolling_moment, s, m);
      for (int c = 0; c < 3; ++c) {
        minus_f[c] = -f[c];
        a_i[c] = arm_i[s] * normal[c][s];
        a_j[c] = arm_j[s] * normal[c][s];
      }
      double arm_i_force[3], arm_j_force[3];
      cross(a_i, f, arm_i_force);
      cross(a_j, minus_f, arm_j_force);
      for (int c = 0; c < 3; ++c) {
        moment_i[c][s] = arm_i_force[c] + m[c];
        moment_j[c][s] = arm_j_force[c] - m[c];
      }
    }
  }
};

/// Up to kCapacity touching ball-facet contacts of sphere i: the contact point is the facet's closest point
/// to the centre, the law takes ball_facet_stiffness, the sphere's radius and mass, and a moving facet's
/// velocity is the partner's velocity at the contact point (it does not spin).
struct WallContactBatch : ContactLanes {
  // Inputs: d = contact point - xi with |d| < ri, |d|^2 as Eigen's squaredNorm gives it, the normal when
  // d is zero (minus the facet's unit normal), the facet's velocity and whether it moves.
  Vec3Lanes d, vi, wi, facet_velocity, fallback_normal;
  Lanes<double> distance2, ri, mi, moving;

  void add(const Vec3& arm, double radius, double mass, const Vec3& velocity, const Vec3& spin,
           const Vec3& wall_velocity, const Vec3& facet_unit_normal, const ContactParams& params,
           const History& history) {
    const std::size_t s = size++;
    for (int c = 0; c < 3; ++c) {
      d[c][s] = arm[c];
      vi[c][s] = velocity[c];
      wi[c][s] = spin[c];
      facet_velocity[c][s] = wall_velocity[c];
      fallback_normal[c][s] = -facet_unit_normal[c];
    }
    distance2[s] = arm.squaredNorm();
    ri[s] = radius;
    mi[s] = mass;
    moving[s] = wall_velocity != Vec3::Zero() ? 1.0 : 0.0;
    add_law(s, params, history);
  }

  /// The velocity of lane s's facet, and whether it moves.
  Vec3 facet_velocity_of(std::size_t s) const { return lane(facet_velocity, s); }
  bool facet_moves(std::size_t s) const { return moving[s] != 0.0; }

  /// Evaluates all contacts over the time step `dt`: forces, moments, dissipation, and the new history.
  void evaluate(double dt);

 private:
  /// The contact frame (the normal towards the facet's closest point, the facet's when the centre lies on
  /// it), the velocity of the facet relative to the sphere there, the law with ball_facet_stiffness and the
  /// sphere's own radius and mass, and the normal force.
  void frame_and_normal_force(double dt) {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      const double distance = std::sqrt(distance2[s]);
      const double overlap = ri[s] - distance;
      double n[3], a[3], w[3], spin_arm[3], vc[3];
      load(d, s, a);
      load(wi, s, w);
      for (int c = 0; c < 3; ++c) {
        const double along = a[c] / distance;
        n[c] = distance > 0.0 ? along : fallback_normal[c][s];
      }
      cross(w, a, spin_arm);
      for (int c = 0; c < 3; ++c) {
        const double still = -(vi[c][s] + spin_arm[c]);
        const double carried = still + facet_velocity[c][s];
        vc[c] = moving[s] != 0.0 ? carried : still;
        relative_spin[c][s] = -w[c];
      }
      const Stiffness k = ball_facet_stiffness(ri[s], modulus[s], stiffness_ratio[s]);
      law_and_normal_force(s, k, ri[s], mi[s], overlap, n, vc, dt);
    }
  }

  /// The moment on i of the contact force at the facet's point, and the rolling moment.
  void moments() {
    const std::size_t count = size;
    for (std::size_t s = 0; s < count; ++s) {
      double f[3], a[3], m[3], arm_force[3];
      load(force, s, f);
      load(d, s, a);
      load(rolling_moment, s, m);
      cross(a, f, arm_force);
      for (int c = 0; c < 3; ++c) moment_i[c][s] = arm_force[c] + m[c];
    }
  }
};

}  // namespace debrislab::sim::contact
