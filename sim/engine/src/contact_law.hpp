// PFC's linear contact model with rolling resistance ("rrlinear"), split into its parts.
//
// Sources: Itasca, PFC 5.0 documentation, "Linear Model" and "Rolling Resistance Linear Model"
// (force-displacement law, dashpot modes dp_mode 0-3, deformability method kn = A Ec / L);
// Ai, Chen, Rotter and Ooi (2011), "Assessment of rolling resistance models in discrete element
// simulations", Powder Technology 206, model type C (the elastic-plastic spring-dashpot torque that PFC's
// rrlinear and LIGGGHTS's epsd2 implement).
//
// Sign convention: a contact is between particle i and partner j (another ball or a facet). The normal `n`
// is the unit vector from i towards j. Every force and moment returned acts on i; j receives the opposite.
// Relative velocities are those of j with respect to i at the contact point.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "debrislab/sim/scene.hpp"

namespace debrislab::sim::contact {

/// Normal and shear stiffness of a contact by PFC's deformability method.
struct Stiffness {
  double normal = 0.0;  ///< kn [N/m]
  double shear = 0.0;   ///< ks [N/m]
};

/// kn = pi rmin^2 Ec / (ri + rj), ks = kn / kappa (PFC 5.0, "Linear Model", deformability method).
inline Stiffness ball_ball_stiffness(double ri, double rj, double modulus, double stiffness_ratio) {
  const double rmin = std::min(ri, rj);
  const double kn = std::numbers::pi * rmin * rmin * modulus / (ri + rj);
  return {kn, kn / stiffness_ratio};
}

/// Against a wall PFC takes A = pi ri^2 and L = ri, so kn = pi ri Ec.
inline Stiffness ball_facet_stiffness(double ri, double modulus, double stiffness_ratio) {
  const double kn = std::numbers::pi * ri * modulus;
  return {kn, kn / stiffness_ratio};
}

/// Dashpot coefficient of a critically damped fraction `ratio`: c = 2 beta sqrt(mc k) (PFC "Linear Model").
inline double dashpot_coefficient(double ratio, double effective_mass, double stiffness) {
  return 2.0 * ratio * std::sqrt(effective_mass * stiffness);
}

/// The normal part: a linear spring and a viscous dashpot in parallel.
struct NormalSpringDashpot {
  double stiffness = 0.0;        ///< kn [N/m]
  double damping = 0.0;          ///< cn [N s/m]
  bool tension_allowed = false;  ///< dp_mode 0 and 2; modes 1 and 3 clip the total force at zero

  /// The normal force magnitude (positive = repulsive) for overlap `d` and overlap rate `d_rate`.
  double force(double overlap, double overlap_rate) const {
    const double total = stiffness * overlap + damping * overlap_rate;
    return tension_allowed ? total : std::max(total, 0.0);
  }
};

/// Turns `v` into the plane normal to the unit vector `normal`, keeping its length.
inline void rotate_into_plane(Vec3& v, const Vec3& normal) {
  const double before = v.squaredNorm();
  if (before == 0.0) return;
  v -= v.dot(normal) * normal;
  const double projected = v.squaredNorm();
  if (projected > 0.0) v *= std::sqrt(before / projected);
}

/// The shear part: an incremental spring with Coulomb slider, and a dashpot in parallel.
struct ShearSpringSlider {
  double stiffness = 0.0;              ///< ks [N/m]
  double damping = 0.0;                ///< cs [N s/m]
  double friction = 0.0;               ///< mu
  bool dashpot_while_sliding = false;  ///< dp_mode 0 and 1 keep it; modes 2 and 3 switch it off

  struct Result {
    Vec3 force;  ///< spring plus dashpot, on i
    bool sliding = false;
    double slip_work = 0.0;     ///< energy dissipated by the slider this step [J]
    double dashpot_work = 0.0;  ///< energy dissipated by the dashpot this step [J]
  };

  /// Advances the stored spring force `spring` (on i, history) by the shear velocity `vs` of j relative
  /// to i over `dt`, caps it at mu * `normal_spring_force`, and adds the dashpot.
  Result update(Vec3& spring, const Vec3& normal, const Vec3& vs, double dt,
                double normal_spring_force) const {
    // Rotate the stored force into the current contact plane, keeping its magnitude (the contact plane
    // turns as the particles roll past each other; PFC and LIGGGHTS do the same).
    rotate_into_plane(spring, normal);

    spring += stiffness * dt * vs;
    Result result;
    const double limit = friction * std::max(normal_spring_force, 0.0);
    const double trial = spring.norm();
    if (trial > limit) {
      result.sliding = true;
      // The slider takes the excess: slip distance (trial - limit) / ks at force `limit`.
      result.slip_work = stiffness > 0.0 ? limit * (trial - limit) / stiffness : 0.0;
      spring *= trial > 0.0 ? limit / trial : 0.0;
    }
    result.force = spring;
    if (!result.sliding || dashpot_while_sliding) {
      const Vec3 dashpot = damping * vs;
      result.force += dashpot;
      result.dashpot_work = dashpot.dot(vs) * dt;
    }
    return result;
  }
};

/// Rolling resistance: an incremental torsion-free bending spring with a slip limit (Ai et al. 2011, type C
/// without its viscous part, as PFC's rrlinear): Mr += kr * wb * dt, |Mr| <= mur * R * kn * d.
struct RollingResistance {
  double stiffness = 0.0;  ///< kr = ks R^2 [N m/rad]
  double limit_arm = 0.0;  ///< mur * R [m]: the moment limit per newton of normal spring force

  struct Result {
    bool slipping = false;
    double slip_work = 0.0;  ///< energy dissipated this step [J]
  };

  /// Advances the stored moment `moment` (on i) by the bending part of the angular velocity of j relative to
  /// i.
  Result update(Vec3& moment, const Vec3& normal, const Vec3& relative_angular_velocity, double dt,
                double normal_spring_force) const {
    Result result;
    if (stiffness <= 0.0) return result;
    rotate_into_plane(moment, normal);

    const Vec3 bending = relative_angular_velocity - relative_angular_velocity.dot(normal) * normal;
    moment += stiffness * dt * bending;
    const double limit = limit_arm * std::max(normal_spring_force, 0.0);
    const double trial = moment.norm();
    if (trial > limit) {
      result.slipping = true;
      result.slip_work = limit * (trial - limit) / stiffness;
      moment *= trial > 0.0 ? limit / trial : 0.0;
    }
    return result;
  }
};

/// All coefficients of one contact, derived from the pair's parameters and the two bodies.
struct ContactLaw {
  NormalSpringDashpot normal;
  ShearSpringSlider shear;
  RollingResistance rolling;
};

/// The dashpot mode's two switches: the total normal force may pull (modes 0 and 2), the shear dashpot acts
/// while the contact slides (modes 0 and 1).
inline bool allows_tension(DashpotMode mode) {
  return mode == DashpotMode::full || mode == DashpotMode::no_shear_dashpot_sliding;
}
inline bool dashpot_while_sliding(DashpotMode mode) {
  return mode == DashpotMode::full || mode == DashpotMode::no_tension;
}

/// Builds the law of a contact with effective radius `radius` R and effective mass `mass` mc.
inline ContactLaw make_contact_law(const ContactParams& params, const Stiffness& k, double radius,
                                   double mass) {
  ContactLaw law;
  law.normal = {k.normal, dashpot_coefficient(params.normal_damping, mass, k.normal),
                allows_tension(params.dashpot_mode)};
  law.shear = {k.shear, dashpot_coefficient(params.shear_damping, mass, k.shear), params.friction,
               dashpot_while_sliding(params.dashpot_mode)};
  law.rolling = {k.shear * radius * radius, params.rolling_friction * radius};
  return law;
}

/// Stored state of a contact between steps (PFC's contact history).
struct History {
  Vec3 shear_spring = Vec3::Zero();    ///< [N] on i
  Vec3 rolling_moment = Vec3::Zero();  ///< [N m] on i
};

/// Energy that left the particles through one contact during one step [J].
struct Dissipation {
  double damping = 0.0;   ///< normal and shear dashpots
  double friction = 0.0;  ///< Coulomb slip
  double rolling = 0.0;   ///< rolling-resistance slip
};

/// Force and moments of one contact on i.
struct ContactForce {
  Vec3 force;           ///< on i, applied at the contact point
  Vec3 rolling_moment;  ///< on i (j gets the opposite)
};

/// Evaluates the whole law for one contact. `overlap` > 0, `normal` from i to j, `vc` velocity of j
/// relative to i at the contact point, `wr` angular velocity of j relative to i.
inline ContactForce evaluate(const ContactLaw& law, double overlap, const Vec3& normal, const Vec3& vc,
                             const Vec3& wr, double dt, History& io, Dissipation& out) {
  const double vn = vc.dot(normal);  // > 0: separating
  const double overlap_rate = -vn;
  const double spring_normal = law.normal.stiffness * overlap;
  const double fn = law.normal.force(overlap, overlap_rate);
  // Normal dashpot work: what the applied force did beyond the elastic spring (covers the clipped case).
  out.damping += (fn - spring_normal) * overlap_rate * dt;

  const Vec3 vs = vc - vn * normal;
  const auto shear = law.shear.update(io.shear_spring, normal, vs, dt, spring_normal);
  out.friction += shear.slip_work;
  out.damping += shear.dashpot_work;

  const auto rolling = law.rolling.update(io.rolling_moment, normal, wr, dt, spring_normal);
  out.rolling += rolling.slip_work;

  return {shear.force - fn * normal, io.rolling_moment};
}

/// Elastic energy stored in a contact [J]: normal, shear and rolling springs.
inline double strain_energy(const ContactLaw& law, double overlap, const History& h) {
  double e = 0.5 * law.normal.stiffness * overlap * overlap;
  if (law.shear.stiffness > 0.0) e += 0.5 * h.shear_spring.squaredNorm() / law.shear.stiffness;
  if (law.rolling.stiffness > 0.0) e += 0.5 * h.rolling_moment.squaredNorm() / law.rolling.stiffness;
  return e;
}

}  // namespace debrislab::sim::contact
