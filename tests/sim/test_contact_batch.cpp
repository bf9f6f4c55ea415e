// The batched ball-ball and ball-facet contacts against the contact law evaluated one contact at a time:
// the same bits.
#include <catch2/catch.hpp>

#include <bit>
#include <cstdint>
#include <random>
#include <vector>

#include "contact_batch.hpp"
#include "contact_law.hpp"

using debrislab::sim::ContactParams;
using debrislab::sim::DashpotMode;
using debrislab::sim::Vec3;
namespace contact = debrislab::sim::contact;

namespace {

struct Sphere {
  Vec3 position, velocity, spin;
  double radius = 0.0, mass = 0.0;
};

struct Expected {
  Vec3 force, moment_i, moment_j;
  contact::History history;
  contact::Dissipation dissipated;
};

/// One contact the way a serial engine evaluates it: the contact frame and the velocities at the contact
/// point, then contact::evaluate with the pair's law (PFC's deformability method and effective values).
Expected one_at_a_time(const Sphere& a, const Sphere& b, const ContactParams& params,
                       contact::History history, double dt) {
  const Vec3 d = b.position - a.position;
  const double distance = d.norm();
  const double overlap = a.radius + b.radius - distance;
  const Vec3 normal = d / distance;
  const Vec3 arm_i = (a.radius - 0.5 * overlap) * normal;
  const Vec3 arm_j = -(b.radius - 0.5 * overlap) * normal;
  const Vec3 vc = (b.velocity + b.spin.cross(arm_j)) - (a.velocity + a.spin.cross(arm_i));
  const Vec3 wr = b.spin - a.spin;
  const contact::Stiffness k =
      contact::ball_ball_stiffness(a.radius, b.radius, params.modulus, params.stiffness_ratio);
  const contact::ContactLaw law = contact::make_contact_law(
      params, k, a.radius * b.radius / (a.radius + b.radius), a.mass * b.mass / (a.mass + b.mass));
  Expected e;
  const contact::ContactForce f = contact::evaluate(law, overlap, normal, vc, wr, dt, history, e.dissipated);
  e.force = f.force;
  e.moment_i = arm_i.cross(f.force) + f.rolling_moment;
  e.moment_j = arm_j.cross(-f.force) - f.rolling_moment;
  e.history = history;
  return e;
}

bool same_bits(double x, double y) {
  return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
}
bool same_bits(const Vec3& x, const Vec3& y) {
  return same_bits(x.x(), y.x()) && same_bits(x.y(), y.y()) && same_bits(x.z(), y.z());
}

Vec3 random_vector(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

/// Every dashpot mode with and without rolling resistance (`rolling`), `friction` (if > 0) for all, mode
/// `other_ratio_mode` with another stiffness ratio, and a rule without stiffness (no rolling spring).
std::vector<ContactParams> every_mode(double rolling, int other_ratio_mode, double friction = 0.0) {
  std::vector<ContactParams> rules;
  for (int mode = 0; mode < 4; ++mode) {
    for (const double r : {0.0, rolling}) {
      ContactParams p;
      p.dashpot_mode = static_cast<DashpotMode>(mode);
      if (friction > 0.0) p.friction = friction;
      p.rolling_friction = r;
      p.stiffness_ratio = mode == other_ratio_mode ? 1.5 : 1.0;
      rules.push_back(p);
    }
  }
  ContactParams soft;
  soft.modulus = 0.0;
  rules.push_back(soft);
  return rules;
}

/// Contact c's stored springs, by c % 4: new (no history), far below the caps, far above them (a rolling
/// moment up to `large_moment`), along the normal `along`.
contact::History history_case(std::size_t c, std::mt19937_64& rng, const Vec3& along, double large_moment) {
  switch (c % 4) {
    case 0:
      return {};
    case 1:
      return {random_vector(rng, 1e-4), random_vector(rng, 1e-7)};
    case 2:
      return {random_vector(rng, 10.0), random_vector(rng, large_moment)};
    default:
      return {3.0 * along, -1e-3 * along};
  }
}

}  // namespace

TEST_CASE("batched ball-ball contacts give the bits of the contact law one contact at a time", "[contact]") {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double dt = 1.0e-5;
  const std::vector<ContactParams> rules = every_mode(0.1, 1);

  const std::size_t count = 1000;  // many batches, the last one partly filled
  std::vector<Sphere> owners, partners;
  std::vector<std::size_t> rule_of;
  std::vector<contact::History> histories;
  for (std::size_t c = 0; c < count; ++c) {
    Sphere a, b;
    a.radius = 0.002 + 0.028 * unit(rng);
    b.radius = 0.002 + 0.028 * unit(rng);
    a.mass = 2650.0 * 4.18879 * a.radius * a.radius * a.radius;
    b.mass = 2650.0 * 4.18879 * b.radius * b.radius * b.radius;
    a.position = random_vector(rng, 1.0);
    const Vec3 direction = random_vector(rng, 1.0).normalized();
    const double overlap = 0.05 * std::min(a.radius, b.radius) * unit(rng);
    b.position = a.position + (a.radius + b.radius - overlap) * direction;
    a.velocity = random_vector(rng, 2.0);
    b.velocity = random_vector(rng, 2.0);
    a.spin = random_vector(rng, 50.0);
    b.spin = random_vector(rng, 50.0);
    const contact::History h = history_case(c, rng, direction, 0.1);
    owners.push_back(a);
    partners.push_back(b);
    rule_of.push_back(c % rules.size());
    histories.push_back(h);
  }

  contact::BallContactBatch batch;
  std::size_t checked = 0, sliding = 0, rolling_slips = 0;
  const auto check_batch = [&] {
    batch.evaluate(dt);
    for (std::size_t s = 0; s < batch.size; ++s) {
      const auto c = static_cast<std::size_t>(batch.pair[s]);
      const Expected e = one_at_a_time(owners[c], partners[c], rules[rule_of[c]], histories[c], dt);
      INFO("contact " << c << ", rule " << rule_of[c] << ", history case " << c % 4);
      CHECK(same_bits(batch.force_on_i(s), e.force));
      CHECK(same_bits(batch.moment_on_i(s), e.moment_i));
      CHECK(same_bits(batch.moment_on_j(s), e.moment_j));
      CHECK(same_bits(batch.history(s).shear_spring, e.history.shear_spring));
      CHECK(same_bits(batch.history(s).rolling_moment, e.history.rolling_moment));
      CHECK(same_bits(batch.dissipation(s).damping, e.dissipated.damping));
      CHECK(same_bits(batch.dissipation(s).friction, e.dissipated.friction));
      CHECK(same_bits(batch.dissipation(s).rolling, e.dissipated.rolling));
      sliding += e.dissipated.friction > 0.0;
      rolling_slips += e.dissipated.rolling > 0.0;
      ++checked;
    }
    batch.size = 0;
  };
  for (std::size_t c = 0; c < count; ++c) {
    const Sphere& a = owners[c];
    const Sphere& b = partners[c];
    const Vec3 d = b.position - a.position;
    batch.add(static_cast<std::int32_t>(c), d, d.squaredNorm(), a.radius, b.radius, a.mass, b.mass,
              a.velocity, b.velocity, a.spin, b.spin, rules[rule_of[c]], histories[c]);
    if (batch.full()) check_batch();
  }
  check_batch();
  CHECK(checked == count);
  // Both sides of each choice were taken.
  CHECK(sliding > count / 10);
  CHECK(sliding < count);
  CHECK(rolling_slips > count / 10);
  CHECK(rolling_slips < count);
}

namespace {

struct WallCase {
  Sphere sphere{Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  Vec3 arm = Vec3::Zero();  // contact point - centre
  Vec3 facet_normal = Vec3::UnitZ(), facet_velocity = Vec3::Zero();
  std::size_t rule = 0;
  contact::History history;
};

/// One ball-facet contact the way the engine evaluated it one at a time: the normal towards the contact
/// point (the facet's when the centre lies on it), the facet's velocity added when it moves, then
/// contact::evaluate with the sphere's own radius and mass, its dissipation summed into `lost`.
Expected facet_one_at_a_time(const WallCase& w, const ContactParams& params, double dt,
                             contact::Dissipation lost) {
  const double distance = w.arm.norm();
  const Vec3 normal = distance > 0.0 ? Vec3(w.arm / distance) : Vec3(-w.facet_normal);
  const contact::ContactLaw law = contact::make_contact_law(
      params, contact::ball_facet_stiffness(w.sphere.radius, params.modulus, params.stiffness_ratio),
      w.sphere.radius, w.sphere.mass);
  Vec3 vc = -(w.sphere.velocity + w.sphere.spin.cross(w.arm));
  if (w.facet_velocity != Vec3::Zero()) vc += w.facet_velocity;
  Expected e;
  e.history = w.history;
  e.dissipated = lost;
  const contact::ContactForce f = contact::evaluate(law, w.sphere.radius - distance, normal, vc,
                                                    -w.sphere.spin, dt, e.history, e.dissipated);
  e.force = f.force;
  e.moment_i = w.arm.cross(f.force) + f.rolling_moment;
  return e;
}

}  // namespace

TEST_CASE("batched ball-facet contacts give the bits of the contact law one contact at a time", "[contact]") {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double dt = 1.0e-5;
  const std::vector<ContactParams> rules = every_mode(0.2, 2, 0.1);

  const std::size_t count = 1000;
  std::vector<WallCase> cases;
  for (std::size_t c = 0; c < count; ++c) {
    WallCase w;
    w.sphere.radius = 0.002 + 0.028 * unit(rng);
    w.sphere.mass = 2650.0 * 4.18879 * w.sphere.radius * w.sphere.radius * w.sphere.radius;
    w.sphere.velocity = random_vector(rng, 2.0);
    w.sphere.spin = random_vector(rng, 50.0);
    w.facet_normal = random_vector(rng, 1.0).normalized();
    // The contact point on the facet's side, a little closer than the radius; every tenth centre lies on
    // the facet (no direction to the contact point); every third facet moves; some spheres do not spin.
    const double distance = c % 10 == 0 ? 0.0 : w.sphere.radius * (1.0 - 0.05 * unit(rng));
    w.arm = -distance * w.facet_normal;
    if (c % 3 == 0) w.facet_velocity = random_vector(rng, 1.0);
    if (c % 7 == 0) w.sphere.spin = Vec3::Zero();
    w.history = history_case(c, rng, w.facet_normal, 10.0);
    w.rule = c % rules.size();
    cases.push_back(w);
  }

  // What a sphere has dissipated before: the batch's parts are added to it in contact::evaluate's order.
  const contact::Dissipation before{0.25, 0.5, 0.125};
  contact::WallContactBatch batch;
  std::size_t first = 0, checked = 0, sliding = 0, rolling_slips = 0;
  const auto check_batch = [&] {
    batch.evaluate(dt);
    for (std::size_t s = 0; s < batch.size; ++s) {
      const std::size_t c = first + s;
      const Expected e = facet_one_at_a_time(cases[c], rules[cases[c].rule], dt, before);
      INFO("contact " << c << ", rule " << cases[c].rule << ", history case " << c % 4);
      CHECK(same_bits(batch.force_on_i(s), e.force));
      CHECK(same_bits(batch.moment_on_i(s), e.moment_i));
      CHECK(same_bits(batch.history(s).shear_spring, e.history.shear_spring));
      CHECK(same_bits(batch.history(s).rolling_moment, e.history.rolling_moment));
      contact::Dissipation lost = before;
      lost.damping += batch.normal_dashpot_work[s];
      lost.friction += batch.slip[s];
      lost.damping += batch.shear_dashpot_work[s];
      lost.rolling += batch.rolling_slip[s];
      CHECK(same_bits(lost.damping, e.dissipated.damping));
      CHECK(same_bits(lost.friction, e.dissipated.friction));
      CHECK(same_bits(lost.rolling, e.dissipated.rolling));
      sliding += e.dissipated.friction > before.friction;
      rolling_slips += e.dissipated.rolling > before.rolling;
      ++checked;
    }
    first += batch.size;
    batch.size = 0;
  };
  for (const WallCase& w : cases) {
    batch.add(w.arm, w.sphere.radius, w.sphere.mass, w.sphere.velocity, w.sphere.spin, w.facet_velocity,
              w.facet_normal, rules[w.rule], w.history);
    if (batch.full()) check_batch();
  }
  check_batch();
  CHECK(checked == count);
  CHECK(sliding > count / 10);
  CHECK(sliding < count);
  CHECK(rolling_slips > count / 10);
  CHECK(rolling_slips < count);
}
