// The parts of the contact law against their analytic answers, one part at a time.
#include <catch2/catch.hpp>

#include <cmath>

#include "contact_law.hpp"

using debrislab::sim::Vec3;
namespace contact = debrislab::sim::contact;

TEST_CASE("deformability stiffness of unequal balls and of a ball on a wall", "[contact]") {
  // PFC: kn = pi rmin^2 Ec / (ri + rj); against a wall A = pi r^2, L = r.
  const auto bb = contact::ball_ball_stiffness(0.002, 0.030, 1.0e7, 2.0);
  CHECK(bb.normal == Approx(M_PI * 0.002 * 0.002 * 1.0e7 / 0.032).epsilon(1e-14));
  CHECK(bb.shear == Approx(bb.normal / 2.0).epsilon(1e-14));
  const auto bf = contact::ball_facet_stiffness(0.002, 1.0e7, 1.0);
  CHECK(bf.normal == Approx(M_PI * 0.002 * 1.0e7).epsilon(1e-14));
  // Two 2 mm balls give the peers' benchmark stiffness of about 3e4 N/m.
  CHECK(contact::ball_ball_stiffness(0.002, 0.002, 1.0e7, 1.0).normal == Approx(31415.9).epsilon(1e-5));
}

TEST_CASE("normal part: dashpot adds to the spring and tension is clipped in modes 1 and 3", "[contact]") {
  const contact::NormalSpringDashpot with_tension{1000.0, 10.0, true};
  const contact::NormalSpringDashpot no_tension{1000.0, 10.0, false};
  CHECK(with_tension.force(1e-3, 0.05) == Approx(1.0 + 0.5));
  CHECK(with_tension.force(1e-3, -0.5) == Approx(1.0 - 5.0));
  CHECK(no_tension.force(1e-3, -0.5) == 0.0);
  CHECK(no_tension.force(1e-3, 0.05) == Approx(1.5));
}

TEST_CASE("shear part: the Coulomb cap holds and the slider dissipates the excess", "[contact]") {
  const contact::ShearSpringSlider slider{2000.0, 0.0, 0.3, false};
  Vec3 spring = Vec3::Zero();
  const Vec3 normal = Vec3::UnitZ();
  const double normal_force = 10.0;
  // Below the cap the spring is elastic: F = ks * displacement.
  auto r = slider.update(spring, normal, Vec3(0.1, 0.0, 0.0), 1e-3, normal_force);
  CHECK_FALSE(r.sliding);
  CHECK(spring.x() == Approx(2000.0 * 1e-4));
  // Far beyond: capped at mu Fn, and the work of the slider is mu Fn times the slip.
  for (int k = 0; k < 200; ++k) r = slider.update(spring, normal, Vec3(0.1, 0.0, 0.0), 1e-3, normal_force);
  CHECK(r.sliding);
  CHECK(spring.norm() == Approx(0.3 * normal_force).epsilon(1e-12));
  CHECK(r.slip_work == Approx(0.3 * normal_force * 1e-4).epsilon(1e-9));
  // The dashpot is off while sliding (dp_mode 2 and 3) and on otherwise.
  const contact::ShearSpringSlider damped{2000.0, 5.0, 0.3, true};
  Vec3 s2 = Vec3::Zero();
  const auto r2 = damped.update(s2, normal, Vec3(0.0, 0.01, 0.0), 1e-3, normal_force);
  CHECK(r2.force.y() == Approx(2000.0 * 1e-5 + 5.0 * 0.01));
  CHECK(r2.dashpot_work == Approx(5.0 * 0.01 * 0.01 * 1e-3));
}

TEST_CASE("shear history is rotated into the new contact plane with its magnitude kept", "[contact]") {
  const contact::ShearSpringSlider slider{1000.0, 0.0, 10.0, false};
  Vec3 spring(0.0, 3.0, 4.0);  // partly along the new normal
  const Vec3 normal = Vec3::UnitZ();
  slider.update(spring, normal, Vec3::Zero(), 1e-3, 100.0);
  CHECK(std::abs(spring.dot(normal)) < 1e-15);
  CHECK(spring.norm() == Approx(5.0).epsilon(1e-14));
}

TEST_CASE("rolling resistance: elastic below the limit, capped at mur R Fn", "[contact]") {
  const double ks = 5000.0, r = 0.01, mur = 0.1, fn = 2.0;
  const contact::RollingResistance rolling{ks * r * r, mur * r};
  Vec3 moment = Vec3::Zero();
  const Vec3 normal = Vec3::UnitZ();
  // A twist about the normal is not bending: no moment.
  rolling.update(moment, normal, Vec3(0.0, 0.0, 3.0), 1e-3, fn);
  CHECK(moment.norm() == 0.0);
  rolling.update(moment, normal, Vec3(0.01, 0.0, 0.0), 1e-3, fn);
  CHECK(moment.x() == Approx(ks * r * r * 1e-5));
  for (int k = 0; k < 1000; ++k) rolling.update(moment, normal, Vec3(1.0, 0.0, 0.0), 1e-3, fn);
  CHECK(moment.norm() == Approx(mur * r * fn).epsilon(1e-12));
}

TEST_CASE("dashpot modes map onto the parts as PFC's dp_mode", "[contact]") {
  using debrislab::sim::DashpotMode;
  debrislab::sim::ContactParams p;
  const contact::Stiffness k{1000.0, 500.0};
  p.dashpot_mode = DashpotMode::full;
  auto law = contact::make_contact_law(p, k, 0.01, 0.1);
  CHECK(law.normal.tension_allowed);
  CHECK(law.shear.dashpot_while_sliding);
  p.dashpot_mode = DashpotMode::no_tension;
  law = contact::make_contact_law(p, k, 0.01, 0.1);
  CHECK_FALSE(law.normal.tension_allowed);
  CHECK(law.shear.dashpot_while_sliding);
  p.dashpot_mode = DashpotMode::no_shear_dashpot_sliding;
  law = contact::make_contact_law(p, k, 0.01, 0.1);
  CHECK(law.normal.tension_allowed);
  CHECK_FALSE(law.shear.dashpot_while_sliding);
  p.dashpot_mode = DashpotMode::no_tension_no_sliding_dashpot;
  law = contact::make_contact_law(p, k, 0.01, 0.1);
  CHECK_FALSE(law.normal.tension_allowed);
  CHECK_FALSE(law.shear.dashpot_while_sliding);
  // c = 2 beta sqrt(m k), kr = ks R^2.
  CHECK(law.normal.damping == Approx(2.0 * 0.4 * std::sqrt(0.1 * 1000.0)));
  CHECK(law.shear.damping == Approx(2.0 * 0.2 * std::sqrt(0.1 * 500.0)));
  CHECK(law.rolling.stiffness == Approx(500.0 * 1e-4));
}
