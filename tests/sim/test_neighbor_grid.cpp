// Neighbour search: the hierarchical grid against a brute-force search, the Verlet skin logic over many
// displacement steps, thread-count independence, pair matching across rebuilds and the space-filling order.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include <omp.h>
#include <catch2/catch.hpp>

#include "debrislab/sim/error.hpp"
#include "neighbor_grid.hpp"

namespace {

using debrislab::sim::match_pairs;
using debrislab::sim::NeighborGrid;
using debrislab::sim::PairList;
using debrislab::sim::renumber_pairs;
using debrislab::sim::space_filling_order;
using debrislab::sim::Vec3;
using Pair = std::pair<std::int32_t, std::int32_t>;

/// Uniform in [0, 1) from the top 53 bits (std:: distributions differ between library versions).
double uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform(rng);
}

struct Spheres {
  std::vector<Vec3> position;
  std::vector<double> radius;
};

/// `count` spheres with radii log-uniform in [r_min, r_max], centres uniform in a cube sized for the given
/// solid fraction (overlaps allowed: the search does not care).
Spheres random_spheres(std::uint64_t seed, std::size_t count, double r_min, double r_max,
                       double solid_fraction) {
  std::mt19937_64 rng(seed);
  Spheres s;
  double volume = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double r = std::exp(uniform(rng, std::log(r_min), std::log(r_max)));
    s.radius.push_back(r);
    volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double side = std::cbrt(volume / solid_fraction);
  for (std::size_t i = 0; i < count; ++i) {
    s.position.emplace_back(uniform(rng, 0.0, side), uniform(rng, 0.0, side), uniform(rng, 0.0, side));
  }
  return s;
}

/// Every pair closer than ri + rj + extra, i < j, in ascending order: the O(N^2) reference.
std::vector<Pair> brute_force_pairs(const Spheres& s, double extra) {
  std::vector<Pair> pairs;
  const auto n = static_cast<std::int32_t>(s.position.size());
  for (std::int32_t i = 0; i < n; ++i) {
    for (std::int32_t j = i + 1; j < n; ++j) {
      const double cut = s.radius[i] + s.radius[j] + extra;
      if ((s.position[i] - s.position[j]).squaredNorm() < cut * cut) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

std::vector<Pair> flatten(const PairList& list) {
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i + 1 < list.offset.size(); ++i) {
    for (std::int32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      pairs.emplace_back(static_cast<std::int32_t>(i), list.partner[static_cast<std::size_t>(k)]);
    }
  }
  return pairs;
}

/// The list's own invariants: sorted rows, owner of each pair, reverse index complete and in owner order.
void check_structure(const PairList& list, std::size_t n) {
  REQUIRE(list.offset.size() == n + 1);
  REQUIRE(list.offset.front() == 0);
  REQUIRE(static_cast<std::size_t>(list.offset.back()) == list.size());
  REQUIRE(list.owner.size() == list.size());
  REQUIRE(list.reverse_offset.size() == n + 1);
  REQUIRE(list.reverse_pair.size() == list.size());
  std::vector<int> seen(list.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::int32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      REQUIRE(list.owner[static_cast<std::size_t>(k)] == static_cast<std::int32_t>(i));
      REQUIRE(list.partner[static_cast<std::size_t>(k)] > static_cast<std::int32_t>(i));
      if (k > list.offset[i])
        REQUIRE(list.partner[static_cast<std::size_t>(k - 1)] < list.partner[static_cast<std::size_t>(k)]);
    }
  }
  for (std::size_t j = 0; j < n; ++j) {
    for (std::int32_t r = list.reverse_offset[j]; r < list.reverse_offset[j + 1]; ++r) {
      const auto k = static_cast<std::size_t>(list.reverse_pair[static_cast<std::size_t>(r)]);
      REQUIRE(list.partner[k] == static_cast<std::int32_t>(j));
      if (r > list.reverse_offset[j]) {
        REQUIRE(list.owner[static_cast<std::size_t>(list.reverse_pair[static_cast<std::size_t>(r - 1)])] <
                list.owner[k]);
      }
      ++seen[k];
    }
  }
  REQUIRE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
}

/// Pairs actually in contact (overlap > 0) that the list misses.
std::size_t missed_contacts(const Spheres& s, const PairList& list) {
  std::size_t missed = 0;
  const std::vector<Pair> listed = flatten(list);
  for (const Pair& p : brute_force_pairs(s, 0.0)) {
    if (!std::binary_search(listed.begin(), listed.end(), p)) ++missed;
  }
  return missed;
}

/// Whether some sphere moved more than half the skin since the grid's last build (the engine asks as it
/// integrates).
bool any_moved_beyond_skin(const NeighborGrid& grid, const std::vector<Vec3>& position) {
  for (std::size_t i = 0; i < position.size(); ++i) {
    if (grid.moved_beyond_skin(i, position[i])) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("neighbour grid finds exactly the brute-force pairs", "[neighbor]") {
  const double skin = 0.002;
  struct Case {
    const char* name;
    std::size_t count;
    double r_min, r_max, solid_fraction;
  };
  // Radii 2-30 mm (size ratio 15) and equal radii, dense and sparse.
  const Case cases[] = {{"polydisperse dense", 5000, 0.002, 0.030, 0.55},
                        {"polydisperse sparse", 3000, 0.002, 0.030, 0.05},
                        {"equal dense", 4000, 0.005, 0.005, 0.55},
                        {"equal sparse", 2000, 0.005, 0.005, 0.03}};
  std::uint64_t seed = 17;
  for (const Case& c : cases) {
    SECTION(c.name) {
      const Spheres s = random_spheres(seed, c.count, c.r_min, c.r_max, c.solid_fraction);
      const std::vector<Pair> expected = brute_force_pairs(s, skin);
      REQUIRE(!expected.empty());
      // The default level ratio 4 gives two levels for 2-30 mm (cells 62 and 15.5 mm), ratio 2 four
      // (62, 31, 15.5, 7.75 mm) and 16 a single one: the same pairs whatever the levels.
      for (const auto& [level_ratio, polydisperse_levels] : {std::pair{4.0, 2}, {2.0, 4}, {16.0, 1}}) {
        NeighborGrid grid(skin, level_ratio);
        PairList list;
        grid.build(s.position, s.radius, list);
        check_structure(list, c.count);
        CHECK(flatten(list) == expected);
        CHECK(grid.level_count() == (c.r_min == c.r_max ? 1 : polydisperse_levels));
        CHECK_FALSE(any_moved_beyond_skin(grid, s.position));
      }
    }
    ++seed;
  }
}

TEST_CASE("neighbour grid handles an unbounded domain and far outliers", "[neighbor]") {
  Spheres s = random_spheres(5, 2000, 0.002, 0.030, 0.4);
  // A cluster far away (cell coordinates far from the bulk's) and a lone sphere near it.
  for (std::size_t i = 0; i < 50; ++i) s.position[i] += Vec3(3.0e4, -2.0e4, 5.0e3);
  s.position[60] = s.position[0] + Vec3(0.02, 0.0, 0.0);
  NeighborGrid grid(0.002, 2.0);
  PairList list;
  grid.build(s.position, s.radius, list);
  check_structure(list, s.position.size());
  CHECK(flatten(list) == brute_force_pairs(s, 0.002));
  // Cells of 6 mm over 36 km do not fit the 64-bit cell key: the levels were coarsened, not dropped.
  CHECK(grid.level_count() == 4);
  CHECK(grid.finest_cell_size() > 0.0078);
}

TEST_CASE("Verlet list keeps every contact over many random-walk steps", "[neighbor]") {
  const double skin = 0.002;
  Spheres s = random_spheres(23, 2000, 0.002, 0.030, 0.45);
  std::mt19937_64 rng(99);
  NeighborGrid grid(skin, 2.0);  // four levels: many cross-level pairs
  PairList list;
  grid.build(s.position, s.radius, list);
  int rebuilds = 0;
  std::size_t missed = 0;
  const int steps = 120;
  for (int step = 0; step < steps; ++step) {
    // Each step moves every sphere up to 0.15 skin per axis, with a common drift so that the spheres leave
    // the first build's bounding box.
    for (Vec3& p : s.position) {
      p += Vec3(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0)) * 0.15 * skin +
           Vec3(0.05, 0.0, -0.03) * skin;
    }
    if (any_moved_beyond_skin(grid, s.position)) {
      PairList rebuilt;
      grid.build(s.position, s.radius, rebuilt);
      // History survives: every matched pair joins the same two particles.
      const std::vector<std::int32_t> match = match_pairs(list, rebuilt);
      REQUIRE(match.size() == rebuilt.size());
      std::size_t kept = 0;
      for (std::size_t k = 0; k < rebuilt.size(); ++k) {
        if (match[k] < 0) continue;
        ++kept;
        REQUIRE(list.owner[static_cast<std::size_t>(match[k])] == rebuilt.owner[k]);
        REQUIRE(list.partner[static_cast<std::size_t>(match[k])] == rebuilt.partner[k]);
      }
      CHECK(kept > rebuilt.size() / 2);
      list = std::move(rebuilt);
      ++rebuilds;
      if (step % 8 == 0) REQUIRE(flatten(list) == brute_force_pairs(s, skin));
    }
    missed += missed_contacts(s, list);
  }
  CHECK(missed == 0);
  // With at most 0.15 skin per step per axis plus drift, a sphere can pass skin/2 in two steps but the
  // typical interval is several steps: the list must neither be rebuilt every step nor never.
  CHECK(rebuilds > steps / 20);
  CHECK(rebuilds < steps);
}

TEST_CASE("a sphere counts as moved just beyond half the skin", "[neighbor]") {
  const double skin = 0.004;
  std::vector<Vec3> position = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::vector<double> radius = {0.01, 0.01, 0.01};
  NeighborGrid grid(skin);
  PairList list;
  grid.build(position, radius, list);
  CHECK(list.size() == 0);
  position[1].y() += 0.5 * skin * (1.0 - 1e-9);
  CHECK_FALSE(grid.moved_beyond_skin(1, position[1]));
  position[1].y() += 0.5 * skin * 2e-9;
  CHECK(grid.moved_beyond_skin(1, position[1]));
  CHECK_FALSE(grid.moved_beyond_skin(2, position[2]));
  CHECK(grid.moved_beyond_skin(2, Vec3(0, std::nan(""), 0)));  // a position gone bad needs a rebuild too
}

TEST_CASE("neighbour list is identical for 1, 2 and 4 threads", "[neighbor]") {
  const Spheres s = random_spheres(41, 5000, 0.002, 0.030, 0.5);
  const int saved = omp_get_max_threads();
  std::vector<PairList> lists;
  for (const int threads : {1, 2, 4}) {
    omp_set_num_threads(threads);
    NeighborGrid grid(0.002);
    PairList list;
    grid.build(s.position, s.radius, list);
    lists.push_back(std::move(list));
  }
  omp_set_num_threads(saved);
  REQUIRE(lists[0].size() > 0);
  for (std::size_t t = 1; t < lists.size(); ++t) {
    CHECK(lists[t].offset == lists[0].offset);
    CHECK(lists[t].partner == lists[0].partner);
    CHECK(lists[t].owner == lists[0].owner);
    CHECK(lists[t].reverse_offset == lists[0].reverse_offset);
    CHECK(lists[t].reverse_pair == lists[0].reverse_pair);
  }
}

namespace {
/// A list from explicit rows, e.g. {{1, 3}, {2}, {}, {}} for pairs 0-1, 0-3, 1-2 among four particles.
PairList list_from_rows(const std::vector<std::vector<std::int32_t>>& rows) {
  PairList list;
  list.offset.push_back(0);
  for (const auto& row : rows) {
    list.partner.insert(list.partner.end(), row.begin(), row.end());
    list.offset.push_back(static_cast<std::int32_t>(list.partner.size()));
  }
  return list;
}
}  // namespace

TEST_CASE("match_pairs maps each pair to its index in the previous list", "[neighbor]") {
  const PairList before = list_from_rows({{1, 3, 4}, {2}, {4}, {}, {}});  // pairs 0..4
  const PairList now = list_from_rows({{2, 3, 4}, {}, {3, 4}, {4}, {}});
  const std::vector<std::int32_t> match = match_pairs(before, now);
  // now: 0-2 (new), 0-3 (was 1), 0-4 (was 2), 2-3 (new), 2-4 (was 4), 3-4 (new)
  CHECK(match == std::vector<std::int32_t>{-1, 1, 2, -1, 4, -1});
  CHECK(match_pairs(PairList{}, now) == std::vector<std::int32_t>(6, -1));
  CHECK(match_pairs(before, before) == std::vector<std::int32_t>{0, 1, 2, 3, 4});
  // More particles now than before: the new rows have no history.
  const PairList grown = list_from_rows({{1}, {}, {}, {}, {}, {6}, {}});
  CHECK(match_pairs(before, grown) == std::vector<std::int32_t>{0, -1});
}

TEST_CASE("space-filling order is a Morton permutation that renumbers the pair list", "[neighbor]") {
  SECTION("a shuffled lattice comes back in Z order") {
    std::vector<Vec3> position;
    for (int z = 0; z < 4; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) position.emplace_back(x + 0.5, y + 0.5, z + 0.5);
    std::vector<std::size_t> shuffle(position.size());
    std::iota(shuffle.begin(), shuffle.end(), 0);
    std::mt19937_64 rng(3);
    for (std::size_t i = shuffle.size() - 1; i > 0; --i) std::swap(shuffle[i], shuffle[rng() % (i + 1)]);
    std::vector<Vec3> shuffled;
    for (const std::size_t i : shuffle) shuffled.push_back(position[i]);
    const std::vector<std::int32_t> order = space_filling_order(shuffled, 1.0);
    REQUIRE(order.size() == shuffled.size());
    const auto morton = [](const Vec3& p) {
      int key = 0;
      for (int bit = 0; bit < 2; ++bit) {
        key |= ((static_cast<int>(p.x()) >> bit) & 1) << (3 * bit);
        key |= ((static_cast<int>(p.y()) >> bit) & 1) << (3 * bit + 1);
        key |= ((static_cast<int>(p.z()) >> bit) & 1) << (3 * bit + 2);
      }
      return key;
    };
    for (std::size_t k = 0; k < order.size(); ++k)
      CHECK(morton(shuffled[static_cast<std::size_t>(order[k])]) == static_cast<int>(k));
  }
  SECTION("random spheres: a permutation, and the renumbered list equals a fresh build") {
    const Spheres s = random_spheres(77, 3000, 0.002, 0.030, 0.5);
    const std::vector<std::int32_t> order = space_filling_order(s.position, 0.006);
    std::vector<std::int32_t> sorted_order = order;
    std::sort(sorted_order.begin(), sorted_order.end());
    std::vector<std::int32_t> identity(s.position.size());
    std::iota(identity.begin(), identity.end(), 0);
    REQUIRE(sorted_order == identity);

    NeighborGrid grid(0.002);
    PairList list;
    grid.build(s.position, s.radius, list);
    Spheres resorted;
    std::vector<std::int32_t> new_index_of_old(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      resorted.position.push_back(s.position[static_cast<std::size_t>(order[k])]);
      resorted.radius.push_back(s.radius[static_cast<std::size_t>(order[k])]);
      new_index_of_old[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
    }
    PairList renumbered;
    const std::vector<std::int32_t> origin = renumber_pairs(list, new_index_of_old, renumbered);
    PairList fresh;
    grid.build(resorted.position, resorted.radius, fresh);
    check_structure(renumbered, order.size());
    CHECK(renumbered.offset == fresh.offset);
    CHECK(renumbered.partner == fresh.partner);
    CHECK(renumbered.reverse_pair == fresh.reverse_pair);
    REQUIRE(origin.size() == renumbered.size());
    for (std::size_t k = 0; k < origin.size(); ++k) {
      const auto old_k = static_cast<std::size_t>(origin[k]);
      const std::int32_t a = new_index_of_old[static_cast<std::size_t>(list.owner[old_k])];
      const std::int32_t b = new_index_of_old[static_cast<std::size_t>(list.partner[old_k])];
      REQUIRE(std::minmax(a, b) == std::minmax(renumbered.owner[k], renumbered.partner[k]));
    }
  }
}

TEST_CASE("neighbour grid rejects bad input with the offending value", "[neighbor]") {
  CHECK_THROWS_AS(NeighborGrid(0.0), debrislab::InputError);
  CHECK_THROWS_WITH(NeighborGrid(0.002, 1.0), Catch::Contains("level ratio 1"));
  NeighborGrid grid(0.002);
  PairList list;
  std::vector<Vec3> position = {Vec3(0, 0, 0), Vec3(0.01, 0, 0)};
  std::vector<double> radius = {0.005, 0.0};
  CHECK_THROWS_WITH(grid.build(position, radius, list), Catch::Contains("particle 1 has radius 0"));
  radius[1] = 0.005;
  position[0].x() = std::nan("");
  CHECK_THROWS_AS(grid.build(position, radius, list), debrislab::RunError);
  CHECK_THROWS_AS(grid.build(position, std::vector<double>{0.005}, list), debrislab::InputError);
}
