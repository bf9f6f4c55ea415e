// Bitwise determinism across thread counts, and the energy budget of a settling pile.
#include <catch2/catch.hpp>

#include <omp.h>

#include <cmath>
#include <random>

#include "world.hpp"

using namespace debrislab;
using debrislab::sim::DashpotMode;
using debrislab::test::Vec3;

namespace {

/// Uniform double in [lo, hi) from the top 53 bits (the standard distributions differ between libraries).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Polydisperse spheres (r 2-15 mm) dropped into an open box 0.3 x 0.3 m.
sim::Scene falling_pile(int count, double damping) {
  const auto ball = test::law(damping, 0.4, DashpotMode::no_tension_no_sliding_dashpot, 0.05);
  const auto wall = test::law(damping, 0.15, DashpotMode::no_tension_no_sliding_dashpot, 0.05);
  auto scene = test::make_world(ball, wall, 1.0e-5);
  scene.gravity = Vec3(0.0, 0.0, -9.81);
  test::add_square(scene, Vec3(0.15, 0.15, 0.0), Vec3::UnitZ(), 0.15);
  test::add_square(scene, Vec3(0.0, 0.15, 0.3), Vec3::UnitX(), 0.3);
  test::add_square(scene, Vec3(0.3, 0.15, 0.3), -Vec3::UnitX(), 0.3);
  test::add_square(scene, Vec3(0.15, 0.0, 0.3), Vec3::UnitY(), 0.3);
  test::add_square(scene, Vec3(0.15, 0.3, 0.3), -Vec3::UnitY(), 0.3);
  std::mt19937_64 rng(42);
  // On a lattice of 32 mm cells, so that nothing overlaps at the start.
  const double cell = 0.032;
  for (int k = 0; k < count; ++k) {
    const int ix = k % 8, iy = (k / 8) % 8, iz = k / 64;
    const double r = 0.002 * std::exp(uniform(rng, 0.0, std::log(7.5)));
    const Vec3 jitter(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
    test::add_sphere(
        scene,
        Vec3(0.03 + ix * cell, 0.03 + iy * cell, 0.03 + iz * cell) + (0.5 * cell - r - 1e-4) * 0.5 * jitter,
        r, Vec3(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), 0.0));
  }
  return scene;
}

/// Engine::state_hash() of falling_pile(1280, 0.4) after 15,000 steps, on any thread count.
constexpr std::uint64_t kPinnedPileHash = 0xc3be41cb66d7dc4f;

std::uint64_t run_hash(const sim::Scene& scene, int threads, int steps) {
  omp_set_num_threads(threads);
  sim::Engine engine(scene);
  for (int s = 0; s < steps; ++s) engine.step();
  omp_set_num_threads(omp_get_num_procs());
  return engine.state_hash();
}

}  // namespace

TEST_CASE("the same scene gives bitwise the same state with 1, 2, 3 and 4 threads", "[determinism]") {
  // Above the engine's threshold for running a step in parallel (1024 particles); three threads split the
  // particles into parts unlike any power of two. 0.15 s: the pile has landed and its spheres have several
  // contacts, across parts too (at 0.03 s the test missed boundary contacts booked in reverse order).
  const auto scene = falling_pile(1280, 0.4);
  const std::uint64_t one = run_hash(scene, 1, 15000);
  // Pinned: any change of the engine's results shows here (with the bench's hashes on the peers' cases,
  // bench/README.md). A change that is meant to change results updates it and says why in its commit.
  CHECK(one == kPinnedPileHash);
  CHECK(run_hash(scene, 2, 15000) == one);
  CHECK(run_hash(scene, 3, 15000) == one);
  CHECK(run_hash(scene, 4, 15000) == one);
}

TEST_CASE(
    "a checked engine finds every neighbour list and part plan of the falling pile right, with the same bits",
    "[determinism][validation]") {
  // Engine::set_validation (on in a -DDEBRISLAB_VALIDATE=ON build): every build's pair and facet lists
  // against a search of all pairs and facets, every part plan's boundary lists against the parts, every
  // step's near pairs against the pairs that touch.
  const auto scene = falling_pile(1280, 0.4);
  for (const int threads : {1, 3}) {
    INFO(threads << " threads");
    omp_set_num_threads(threads);
    sim::Engine engine(scene);
    engine.set_validation(true);
    for (int s = 0; s < 15000; ++s) engine.step();
    omp_set_num_threads(omp_get_num_procs());
    CHECK(engine.state_hash() == kPinnedPileHash);
    CHECK(engine.stage_times().neighbor_builds > 10);  // it checked more than the first build
    // The near pairs a step scans were selected again between builds, and checked at every step.
    CHECK(engine.stage_times().near_selections > engine.stage_times().neighbor_builds);
  }
}

TEST_CASE("energy budget without damping or friction: kinetic + potential + strain is conserved",
          "[energy]") {
  auto scene = falling_pile(256, 0.0);
  for (auto& rule : scene.contacts) rule.params.friction = 0.0, rule.params.rolling_friction = 0.0;
  sim::Engine engine(scene);
  const double start = engine.energy().total();
  double peak_kinetic = 0.0;
  for (int s = 0; s < 30000; ++s) {
    engine.step();
    if (s % 1000 == 0) peak_kinetic = std::max(peak_kinetic, engine.energy().kinetic());
  }
  REQUIRE(peak_kinetic > 0.5);  // the pile fell (about 0.8 J) and bounced
  // 0.1 % of the peak kinetic energy after 0.3 s of impacts.
  CHECK(std::abs(engine.energy().total() - start) < 1e-3 * peak_kinetic);
}

TEST_CASE("energy budget with dissipation closes, and its error falls with the time step", "[energy]") {
  // The dashpot and slip work are booked with the velocities of the half step before the force, so the
  // budget closes to first order in the time step: the error must be small and halve with the step.
  const auto closing_error = [](double time_step) {
    auto scene = falling_pile(128, 0.4);
    scene.time_step = time_step;
    sim::Engine engine(scene);
    const double start = engine.energy().total();
    engine.advance_to(0.35);
    const auto e = engine.energy();
    CHECK(e.dissipated_friction > 0.0);
    CHECK(e.dissipated_damping > 0.0);
    CHECK(e.dissipated_rolling > 0.0);
    CHECK(e.kinetic() < 0.1 * e.dissipated());  // the pile has come nearly to rest
    return std::abs(e.total() - start) / e.dissipated();
  };
  const double coarse = closing_error(1.0e-5);
  const double fine = closing_error(0.5e-5);
  CHECK(coarse < 0.05);
  CHECK(fine < 0.6 * coarse);
}

TEST_CASE("a checkpoint restored into a new engine continues bitwise identically", "[determinism]") {
  const auto scene = falling_pile(256, 0.4);
  sim::Engine reference(scene);
  for (int s = 0; s < 4000; ++s) reference.step();
  sim::Engine first(scene);
  for (int s = 0; s < 1500; ++s) first.step();
  const auto checkpoint = first.checkpoint();
  sim::Engine resumed(scene);
  resumed.restore(checkpoint);
  for (int s = 0; s < 2500; ++s) resumed.step();
  CHECK(resumed.step_count() == reference.step_count());
  CHECK(resumed.state_hash() == reference.state_hash());
}

TEST_CASE(
    "particles keep their scene index while the engine re-sorts them in space, and sums over them do not "
    "care",
    "[determinism]") {
  // The engine stores particles along a space-filling curve, re-sorted every 1000 steps; positions(),
  // radii() and the rest stay in the scene's order.
  const auto scene = falling_pile(1280, 0.4);
  sim::Engine engine(scene);
  for (int s = 0; s < 1000; ++s) engine.step();
  const std::vector<Vec3> before(engine.positions().begin(), engine.positions().end());
  engine.step();  // re-sorts, then moves every sphere by less than a millimetre
  const auto after = engine.positions();
  const auto radii = engine.radii();
  REQUIRE(after.size() == scene.particles.size());
  int moved_far = 0;
  int wrong_radius = 0;
  for (std::size_t i = 0; i < after.size(); ++i) {
    if ((after[i] - before[i]).norm() > 1.0e-3) ++moved_far;
    if (radii[i] != scene.particles[i].radius) ++wrong_radius;
  }
  CHECK(moved_far == 0);
  CHECK(wrong_radius == 0);
  // The mass beyond a plane, summed in the stored order, is the scene-order sum within rounding.
  const auto masses = engine.masses();
  for (const double x : {0.05, 0.15, 0.25}) {
    double expected = 0.0;
    for (std::size_t i = 0; i < after.size(); ++i) {
      if (after[i].x() > x) expected += masses[i];
    }
    CHECK(expected > 0.0);
    CHECK(engine.mass_beyond_x(x) == Approx(expected).epsilon(1e-12));
  }
  CHECK(engine.mass_beyond_x(1.0) == 0.0);
}

TEST_CASE("a checkpoint whose particle order is not an order of the scene's particles is refused",
          "[determinism]") {
  const auto scene = falling_pile(64, 0.4);
  sim::Engine engine(scene);
  for (int s = 0; s < 10; ++s) engine.step();
  auto checkpoint = engine.checkpoint();
  auto& order = checkpoint.integers["particle_order"];
  REQUIRE(order.size() == 64);
  order[1] = order[0];
  sim::Engine other(scene);
  CHECK_THROWS_WITH(other.restore(checkpoint), Catch::Contains("'particle_order' is not an order"));
  order.pop_back();
  CHECK_THROWS_WITH(other.restore(checkpoint), Catch::Contains("'particle_order' has 63 entries"));
}

TEST_CASE("the neighbour skin changes the speed of a run, not its result", "[determinism]") {
  // Long enough for the pile to land and settle (many contacts a sphere: their sums depend on the order).
  auto thin = falling_pile(256, 0.4);
  thin.neighbor_skin = 0.0005;
  auto thick = thin;
  thick.neighbor_skin = 0.004;
  CHECK(run_hash(thin, 1, 20000) == run_hash(thick, 1, 20000));
}

TEST_CASE("a thinner skin builds the neighbour lists more often, and the engine counts the builds",
          "[determinism]") {
  auto thin = falling_pile(256, 0.4);
  thin.neighbor_skin = 0.0005;
  auto thick = thin;
  thick.neighbor_skin = 0.004;
  const auto builds = [](const sim::Scene& scene) {
    sim::Engine engine(scene);
    const std::int64_t at_start = engine.stage_times().neighbor_builds;
    for (int s = 0; s < 2000; ++s) engine.step();
    CHECK(at_start == 1);
    return engine.stage_times().neighbor_builds;
  };
  const std::int64_t thin_builds = builds(thin), thick_builds = builds(thick);
  CHECK(thick_builds >= 2);  // the first build and the re-sort at step 1000
  CHECK(thin_builds > 2 * thick_builds);
}
