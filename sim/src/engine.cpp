#include "debrislab/sim/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "contact_law.hpp"
#include "debrislab/sim/error.hpp"
#include "facet_geometry.hpp"
#include "neighbor_grid.hpp"
#include "wall_contacts.hpp"

namespace debrislab::sim {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * density;
}

// Steps between two checks of the energy budget for a blow-up.
constexpr std::int64_t kEnergyCheckInterval = 500;
// A total energy that grew by more than this share of (peak kinetic energy + energy dissipated so far)
// has a source that is not physical: the integration is unstable.
constexpr double kEnergyGrowthTolerance = 0.5;
// Below this many particles a step is too short to pay for waking threads (the result is the same).
constexpr std::size_t kParallelThreshold = 1024;
// Room reserved for the facets one sphere touches at once (a corner of a box touches three).
constexpr std::size_t kMaxTouchesPerSphere = 32;

/// Contiguous particle ranges of about equal work, one a thread, for the loops whose work per particle is
/// uneven: in the half pair list the lower index owns each pair (so the first half of the particles owns
/// about three quarters of the pairs), and only particles near walls have wall candidates. The split decides
/// which thread computes a particle, never what is computed, so results do not depend on it.
class WorkSplit {
 public:
  /// Splits particles [0, n) into `parts` ranges; `cost(i)` is the work of particles [0, i): non-decreasing,
  /// cost(0) = 0.
  template <class Cost>
  void assign(std::size_t n, int parts, Cost cost) {
    bound_.assign(static_cast<std::size_t>(parts) + 1, n);
    bound_[0] = 0;
    const double total = cost(n);
    for (int p = 1; p < parts; ++p) {
      const double target = total * p / parts;
      std::size_t low = bound_[static_cast<std::size_t>(p) - 1], high = n;
      while (low < high) {  // the first i whose cost reaches the target
        const std::size_t mid = low + (high - low) / 2;
        if (cost(mid) < target) low = mid + 1;
        else high = mid;
      }
      bound_[static_cast<std::size_t>(p)] = low;
    }
  }
  /// The range [first, second) of thread `thread` in a team of `team` (a team of another size than the
  /// split was made for gets whole parts, evenly).
  std::pair<std::size_t, std::size_t> range(int thread, int team) const {
    const auto parts = static_cast<int>(bound_.size()) - 1;
    if (team == parts) return {bound_[static_cast<std::size_t>(thread)], bound_[static_cast<std::size_t>(thread) + 1]};
    const auto first = static_cast<std::size_t>(thread * parts / team);
    const auto last = static_cast<std::size_t>((thread + 1) * parts / team);
    return {bound_[first], bound_[last]};
  }

 private:
  std::vector<std::size_t> bound_{0, 0};
};

// Work of one particle and of one pair or wall candidate in each loop, in the same unit (measured loosely
// on b2_44k; only the balance between threads depends on them).
constexpr double kBallCostPerParticle = 0.5, kBallCostPerPair = 1.0;
constexpr double kWallCostPerParticle = 0.5, kWallCostPerCandidate = 4.0;
constexpr double kGatherCostPerParticle = 4.0, kGatherCostPerPair = 1.0;

/// State of one candidate facet of one sphere, kept with the candidate list (history survives rebuilds).
struct WallContactState {
  contact::History history;
  Vec3 normal = Vec3::Zero();  ///< contact normal at the last step it touched
  bool touching = false;
};

/// Index of the rule for a pair of groups, -1 where no rule was given.
struct RuleTable {
  int particle_groups = 0;
  int facet_groups = 0;
  std::vector<int> ball_ball;    // [gi * particle_groups + gj]
  std::vector<int> ball_facet;   // [gi * facet_groups + fg]
  std::vector<ContactParams> params;

  void assign(const Scene& scene, const std::vector<ContactRule>& rules) {
    particle_groups = static_cast<int>(scene.particle_groups.size());
    facet_groups = static_cast<int>(scene.facet_groups.size());
    ball_ball.assign(static_cast<std::size_t>(particle_groups * particle_groups), -1);
    ball_facet.assign(static_cast<std::size_t>(particle_groups * facet_groups), -1);
    params.clear();
    for (const ContactRule& rule : rules) {
      const int index = static_cast<int>(params.size());
      params.push_back(rule.params);
      if (rule.second_is_facet_group) {
        ball_facet.at(static_cast<std::size_t>(rule.first_group * facet_groups + rule.second_group)) = index;
      } else {
        ball_ball.at(static_cast<std::size_t>(rule.first_group * particle_groups + rule.second_group)) = index;
        ball_ball.at(static_cast<std::size_t>(rule.second_group * particle_groups + rule.first_group)) = index;
      }
    }
  }
  const ContactParams* ball(int gi, int gj) const {
    const int r = ball_ball[static_cast<std::size_t>(gi * particle_groups + gj)];
    return r < 0 ? nullptr : &params[static_cast<std::size_t>(r)];
  }
  const ContactParams* facet(int gi, int fg) const {
    const int r = ball_facet[static_cast<std::size_t>(gi * facet_groups + fg)];
    return r < 0 ? nullptr : &params[static_cast<std::size_t>(r)];
  }
};

void check_rules_cover_scene(const Scene& scene, const RuleTable& table) {
  std::vector<bool> used(scene.particle_groups.size(), false);
  for (const ParticleSpec& p : scene.particles) used.at(static_cast<std::size_t>(p.group)) = true;
  std::vector<bool> facet_used(scene.facet_groups.size(), false);
  for (const WallSpec& w : scene.walls) {
    if (!w.triangles.empty()) facet_used.at(static_cast<std::size_t>(w.facet_group)) = true;
  }
  for (int gi = 0; gi < table.particle_groups; ++gi) {
    if (!used[static_cast<std::size_t>(gi)]) continue;
    for (int gj = gi; gj < table.particle_groups; ++gj) {
      if (used[static_cast<std::size_t>(gj)] && table.ball(gi, gj) == nullptr) {
        throw InputError(fmt::format("{}: no [[contact]] rule between particle groups '{}' and '{}': add one",
                                     scene.source_path, scene.particle_groups[static_cast<std::size_t>(gi)],
                                     scene.particle_groups[static_cast<std::size_t>(gj)]));
      }
    }
    for (int fg = 0; fg < table.facet_groups; ++fg) {
      if (facet_used[static_cast<std::size_t>(fg)] && table.facet(gi, fg) == nullptr) {
        throw InputError(fmt::format("{}: no [[contact]] rule between particle group '{}' and facet group '{}': add one",
                                     scene.source_path, scene.particle_groups[static_cast<std::size_t>(gi)],
                                     scene.facet_groups[static_cast<std::size_t>(fg)]));
      }
    }
  }
}

/// FNV-1a over raw bytes.
struct Hasher {
  std::uint64_t value = 1469598103934665603ull;
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < size; ++k) {
      value ^= p[k];
      value *= 1099511628211ull;
    }
  }
  void vec(const Vec3& v) { bytes(v.data(), 3 * sizeof(double)); }
};

void put_vectors(std::vector<double>& out, std::span<const Vec3> values) {
  out.resize(3 * values.size());
  for (std::size_t k = 0; k < values.size(); ++k) {
    for (int c = 0; c < 3; ++c) out[3 * k + static_cast<std::size_t>(c)] = values[k][c];
  }
}

void get_vectors(const runfile::Checkpoint& cp, const std::string& name, std::vector<Vec3>& out, std::size_t count) {
  const auto it = cp.reals.find(name);
  if (it == cp.reals.end() || it->second.size() != 3 * count) {
    throw InputError(fmt::format("checkpoint: array '{}' is missing or has the wrong size (expected {} values)",
                                 name, 3 * count));
  }
  out.resize(count);
  for (std::size_t k = 0; k < count; ++k) out[k] = Vec3(it->second[3 * k], it->second[3 * k + 1], it->second[3 * k + 2]);
}

}  // namespace

CriticalStep critical_time_step(const Scene& scene) {
  RuleTable table;
  table.assign(scene, scene.contacts);
  CriticalStep best{std::numeric_limits<double>::infinity(), 0.0, -1};
  for (std::size_t p = 0; p < scene.particles.size(); ++p) {
    const ParticleSpec& s = scene.particles[p];
    // The stiffest contact a sphere can have is with a facet (L = r instead of ri + rj), or with another
    // ball when it has no wall rule; take the largest modulus and smallest kappa among its rules.
    double modulus = 0.0, kappa = std::numeric_limits<double>::infinity();
    for (const ContactRule& rule : scene.contacts) {
      if (rule.first_group == s.group || (!rule.second_is_facet_group && rule.second_group == s.group)) {
        modulus = std::max(modulus, rule.params.modulus);
        kappa = std::min(kappa, rule.params.stiffness_ratio);
      }
    }
    if (modulus <= 0.0) continue;
    const contact::Stiffness k = contact::ball_facet_stiffness(s.radius, modulus, kappa);
    const double m = sphere_mass(s.radius, s.density);
    const double inertia = 0.4 * m * s.radius * s.radius;
    const double t = std::sqrt(std::min(m / k.normal, inertia / (k.shear * s.radius * s.radius)));
    if (t < best.seconds) best = {t, s.radius, static_cast<int>(p)};
  }
  return best;
}

double checked_time_step(const Scene& scene) {
  const CriticalStep critical = critical_time_step(scene);
  if (!std::isfinite(critical.seconds)) {
    if (scene.time_step > 0.0) return scene.time_step;
    throw InputError(fmt::format("{}: [simulation] time_step is not given and there are no contacts to derive it "
                                 "from: set time_step",
                                 scene.source_path));
  }
  const double allowed = scene.safety_factor * critical.seconds;
  if (scene.time_step <= 0.0) return allowed;
  if (scene.time_step > allowed) {
    throw InputError(fmt::format(
        "{}: [simulation] time_step = {:.3g} s exceeds safety_factor {} x the critical step {:.3g} s of the "
        "smallest contact (r = {:.3g} mm, particle {}); lower time_step to at most {:.3g} s or raise the scale",
        scene.source_path, scene.time_step, scene.safety_factor, critical.seconds, critical.radius * 1e3,
        critical.particle, allowed));
  }
  return scene.time_step;
}

struct Engine::Impl {
  // Hot state, one entry a particle (Vec3: 24 bytes, double: 8 bytes).
  std::vector<Vec3> position, velocity, spin;  // velocity and spin at half steps
  std::vector<Vec3> force, torque;
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  // Cold per-particle data.
  std::vector<int> group;
  std::vector<contact::Dissipation> dissipated;  // accumulated per particle, summed in index order
  std::vector<double> dissipated_local;

  // Ball-ball pairs, with history and this step's results stored per pair.
  NeighborGrid grid;
  PairList pairs;
  std::vector<contact::History> pair_history;
  std::vector<std::uint8_t> pair_touching;
  std::vector<Vec3> pair_force, pair_moment_i, pair_moment_j;
  WorkSplit ball_split, wall_split, gather_split;  // per thread, made at each rebuild

  // Walls.
  std::vector<Facet> facets;
  std::vector<std::uint8_t> facet_removed;
  std::unique_ptr<FacetGrid> facet_grid;
  std::vector<std::int32_t> candidate_offset, candidate_facet;
  std::vector<WallContactState> candidate_state;

  RuleTable rules;
  Vec3 gravity = Vec3::Zero();
  Domain domain;
  double dt = 0.0;
  double time = 0.0;
  std::int64_t steps = 0;
  double local_damping = 0.0;
  double removed_with_walls = 0.0;
  double peak_kinetic = 0.0;
  double initial_total = 0.0;
  StageTimes stage_times;

  explicit Impl(const Scene& s) : grid(default_skin(s)) {}

  static double default_skin(const Scene& s) {
    if (s.neighbor_skin > 0.0) return s.neighbor_skin;
    double smallest = std::numeric_limits<double>::infinity();
    for (const ParticleSpec& p : s.particles) smallest = std::min(smallest, p.radius);
    return std::isfinite(smallest) ? smallest : 1.0e-3;
  }

  std::size_t count() const { return position.size(); }

  void rebuild() {
    const auto start = Clock::now();
    PairList fresh;
    grid.build(position, radius, fresh);
    const std::vector<std::int32_t> match = match_pairs(pairs, fresh);
    std::vector<contact::History> history(fresh.size());
    std::vector<std::uint8_t> touching(fresh.size(), 0);
    for (std::size_t k = 0; k < fresh.size(); ++k) {
      if (match[k] >= 0) {
        history[k] = pair_history[static_cast<std::size_t>(match[k])];
        touching[k] = pair_touching[static_cast<std::size_t>(match[k])];
      }
    }
    pairs = std::move(fresh);
    pair_history = std::move(history);
    pair_touching = std::move(touching);
    pair_force.resize(pairs.size());
    pair_moment_i.resize(pairs.size());
    pair_moment_j.resize(pairs.size());
    rebuild_wall_candidates();
    split_work();
    stage_times.neighbor_build += seconds_since(start);
  }

  void split_work() {
    const std::size_t n = count();
    const int parts = omp_get_max_threads();
    const auto pair_prefix = [&](std::size_t i) { return static_cast<double>(pairs.offset[i]); };
    ball_split.assign(n, parts, [&](std::size_t i) {
      return kBallCostPerParticle * static_cast<double>(i) + kBallCostPerPair * pair_prefix(i);
    });
    wall_split.assign(n, parts, [&](std::size_t i) {
      return kWallCostPerParticle * static_cast<double>(i) + kWallCostPerCandidate * candidate_offset[i];
    });
    gather_split.assign(n, parts, [&](std::size_t i) {
      return kGatherCostPerParticle * static_cast<double>(i) +
             kGatherCostPerPair * (pair_prefix(i) + pairs.reverse_offset[i]);
    });
  }

  void rebuild_wall_candidates() {
    const std::size_t n = count();
    std::vector<std::int32_t> offset(n + 1, 0);
    std::vector<std::vector<std::int32_t>> near(n);
    const double skin = grid.skin();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      for (const std::int32_t f : facet_grid->near(position[i])) {
        if (facet_removed[static_cast<std::size_t>(f)]) continue;
        const ClosestPoint cp = closest_point(facets[static_cast<std::size_t>(f)], position[i]);
        if ((cp.point - position[i]).squaredNorm() < (radius[i] + skin) * (radius[i] + skin)) near[i].push_back(f);
      }
    }
    for (std::size_t i = 0; i < n; ++i) offset[i + 1] = offset[i] + static_cast<std::int32_t>(near[i].size());
    std::vector<std::int32_t> facet_ids(static_cast<std::size_t>(offset[n]));
    std::vector<WallContactState> state(facet_ids.size());
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      // Carry the history of facets that stay candidates (both lists ascend by facet index).
      auto old = static_cast<std::size_t>(candidate_offset.empty() ? 0 : candidate_offset[i]);
      const auto old_end = static_cast<std::size_t>(candidate_offset.empty() ? 0 : candidate_offset[i + 1]);
      for (std::size_t k = 0; k < near[i].size(); ++k) {
        const auto slot = static_cast<std::size_t>(offset[i]) + k;
        facet_ids[slot] = near[i][k];
        while (old < old_end && candidate_facet[old] < near[i][k]) ++old;
        if (old < old_end && candidate_facet[old] == near[i][k]) state[slot] = candidate_state[old];
      }
    }
    candidate_offset = std::move(offset);
    candidate_facet = std::move(facet_ids);
    candidate_state = std::move(state);
  }

  void ball_contacts() {
    const auto start = Clock::now();
    const std::size_t n = count();
#pragma omp parallel if (n >= kParallelThreshold)
    {
      const auto [first, last] = ball_split.range(omp_get_thread_num(), omp_get_num_threads());
      for (std::size_t i = first; i < last; ++i) {
        const Vec3 xi = position[i];
        const double ri = radius[i];
        for (auto k = static_cast<std::size_t>(pairs.offset[i]); k < static_cast<std::size_t>(pairs.offset[i + 1]); ++k) {
          const auto j = static_cast<std::size_t>(pairs.partner[k]);
          const Vec3 d = position[j] - xi;
          const double reach = ri + radius[j];
          const double distance2 = d.squaredNorm();
          if (distance2 >= reach * reach) {
            if (pair_touching[k]) release_pair(i, j, k);
            continue;
          }
          const double distance = std::sqrt(distance2);
          const double overlap = reach - distance;
          const Vec3 normal = d / distance;
          const Vec3 arm_i = (ri - 0.5 * overlap) * normal;
          const Vec3 arm_j = -(radius[j] - 0.5 * overlap) * normal;
          const Vec3 vc = (velocity[j] + spin[j].cross(arm_j)) - (velocity[i] + spin[i].cross(arm_i));
          const Vec3 wr = spin[j] - spin[i];
          const contact::ContactLaw law = ball_law(i, j);
          const contact::ContactForce f =
              contact::evaluate(law, overlap, normal, vc, wr, dt, pair_history[k], dissipated[i]);
          pair_touching[k] = 1;
          pair_force[k] = f.force;
          pair_moment_i[k] = arm_i.cross(f.force) + f.rolling_moment;
          pair_moment_j[k] = arm_j.cross(-f.force) - f.rolling_moment;
        }
      }
    }
    stage_times.ball_contacts += seconds_since(start);
  }

  // A contact that ends loses the energy left in its shear and rolling springs (PFC drops the contact).
  void release_pair(std::size_t i, std::size_t j, std::size_t k) {
    dissipated[i].friction += contact::strain_energy(ball_law(i, j), 0.0, pair_history[k]);
    pair_history[k] = {};
    pair_touching[k] = 0;
  }

  /// The law of the contact between balls i and j: effective radius ri rj / (ri + rj), effective mass
  /// mi mj / (mi + mj) (PFC 5.0, "Linear Model").
  contact::ContactLaw ball_law(std::size_t i, std::size_t j) const {
    const ContactParams& params = *rules.ball(group[i], group[j]);
    const contact::Stiffness stiffness =
        contact::ball_ball_stiffness(radius[i], radius[j], params.modulus, params.stiffness_ratio);
    return contact::make_contact_law(params, stiffness, radius[i] * radius[j] / (radius[i] + radius[j]),
                                     mass[i] * mass[j] / (mass[i] + mass[j]));
  }

  contact::ContactLaw facet_law(std::size_t i, const Facet& f) const {
    const ContactParams& params = *rules.facet(group[i], f.group);
    const contact::Stiffness stiffness = contact::ball_facet_stiffness(radius[i], params.modulus, params.stiffness_ratio);
    return contact::make_contact_law(params, stiffness, radius[i], mass[i]);
  }

  /// The facets sphere i touches now, reduced to one consistent set of contacts (see choose_contacts).
  void find_wall_contacts(std::size_t i, std::vector<FacetTouch>& touches) const {
    touches.clear();
    const auto begin = static_cast<std::size_t>(candidate_offset[i]);
    const auto end = static_cast<std::size_t>(candidate_offset[i + 1]);
    const Vec3 xi = position[i];
    const double ri = radius[i];
    for (std::size_t c = begin; c < end; ++c) {
      const auto f = static_cast<std::size_t>(candidate_facet[c]);
      if (facet_removed[f]) continue;
      const ClosestPoint cp = closest_point(facets[f], xi);
      if ((cp.point - xi).squaredNorm() < ri * ri) {
        touches.push_back({static_cast<std::int32_t>(c - begin), static_cast<std::int32_t>(f), cp.point, cp.feature});
      }
    }
    choose_contacts(touches, xi, ri);
  }

  void wall_contacts() {
    const auto start = Clock::now();
    const std::size_t n = count();
#pragma omp parallel if (n >= kParallelThreshold)
    {
      std::vector<FacetTouch> touches;
      touches.reserve(kMaxTouchesPerSphere);
      std::vector<std::uint8_t> chosen;
      const auto [first, last] = wall_split.range(omp_get_thread_num(), omp_get_num_threads());
      for (std::size_t i = first; i < last; ++i) {
        force[i] = mass[i] * gravity;
        torque[i].setZero();
        const auto begin = static_cast<std::size_t>(candidate_offset[i]);
        const auto end = static_cast<std::size_t>(candidate_offset[i + 1]);
        if (begin == end) continue;
        const Vec3 xi = position[i];
        const double ri = radius[i];
        find_wall_contacts(i, touches);
        chosen.assign(end - begin, 0);
        for (const FacetTouch& t : touches) chosen[static_cast<std::size_t>(t.candidate)] = 1;

        for (const FacetTouch& t : touches) {
          WallContactState& state = candidate_state[begin + static_cast<std::size_t>(t.candidate)];
          const Vec3 d = t.point - xi;
          const double distance = d.norm();
          const Vec3 normal = distance > 0.0 ? Vec3(d / distance) : Vec3(-facets[static_cast<std::size_t>(t.facet)].unit_normal);
          if (!state.touching) inherit_history(begin, end, chosen, normal, state);
          const contact::ContactLaw law = facet_law(i, facets[static_cast<std::size_t>(t.facet)]);
          const Vec3 arm = d;
          const Vec3 vc = -(velocity[i] + spin[i].cross(arm));
          const contact::ContactForce cf =
              contact::evaluate(law, ri - distance, normal, vc, -spin[i], dt, state.history, dissipated[i]);
          state.touching = true;
          state.normal = normal;
          force[i] += cf.force;
          torque[i] += arm.cross(cf.force) + cf.rolling_moment;
        }
        for (std::size_t c = begin; c < end; ++c) {
          WallContactState& state = candidate_state[c];
          if (state.touching && !chosen[c - begin]) {
            const contact::ContactLaw law = facet_law(i, facets[static_cast<std::size_t>(candidate_facet[c])]);
            dissipated[i].friction += contact::strain_energy(law, 0.0, state.history);
            state = {};
          }
        }
      }
    }
    stage_times.wall_contacts += seconds_since(start);
  }

  // A sphere rolling from one facet onto the next (a seam of coplanar triangles, a gentle fold) keeps its
  // shear and rolling history: a new contact takes over the history of a contact of the same sphere that
  // ended now and had nearly the same normal.
  void inherit_history(std::size_t begin, std::size_t end, const std::vector<std::uint8_t>& chosen,
                       const Vec3& normal, WallContactState& io) {
    constexpr double kSameSurfaceCosine = 0.995;  // normals within about 5.7 degrees
    for (std::size_t c = begin; c < end; ++c) {
      WallContactState& donor = candidate_state[c];
      if (&donor == &io || !donor.touching || chosen[c - begin]) continue;
      if (donor.normal.dot(normal) >= kSameSurfaceCosine) {
        io.history = donor.history;
        donor = {};
        return;
      }
    }
  }

  void gather_and_integrate() {
    const auto start = Clock::now();
    const std::size_t n = count();
    const double alpha = local_damping;
    int bad = 0;
#pragma omp parallel reduction(| : bad) if (n >= kParallelThreshold)
    {
      const auto [first, last] = gather_split.range(omp_get_thread_num(), omp_get_num_threads());
      for (std::size_t i = first; i < last; ++i) {
        Vec3 f = force[i];
        Vec3 t = torque[i];
        for (auto k = static_cast<std::size_t>(pairs.offset[i]); k < static_cast<std::size_t>(pairs.offset[i + 1]); ++k) {
          if (!pair_touching[k]) continue;
          f += pair_force[k];
          t += pair_moment_i[k];
        }
        for (auto r = static_cast<std::size_t>(pairs.reverse_offset[i]);
             r < static_cast<std::size_t>(pairs.reverse_offset[i + 1]); ++r) {
          const auto k = static_cast<std::size_t>(pairs.reverse_pair[r]);
          if (!pair_touching[k]) continue;
          f -= pair_force[k];
          t += pair_moment_j[k];
        }
        if (alpha > 0.0) {
          // PFC local damping: each component of the unbalanced force and moment is reduced by alpha times
          // its magnitude, against the velocity (PFC 5.0, "Local Damping").
          for (int c = 0; c < 3; ++c) {
            const double fd = alpha * std::abs(f[c]) * (velocity[i][c] > 0.0 ? 1.0 : velocity[i][c] < 0.0 ? -1.0 : 0.0);
            const double td = alpha * std::abs(t[c]) * (spin[i][c] > 0.0 ? 1.0 : spin[i][c] < 0.0 ? -1.0 : 0.0);
            dissipated_local[i] += (fd * velocity[i][c] + td * spin[i][c]) * dt;
            f[c] -= fd;
            t[c] -= td;
          }
        }
        velocity[i] += f * (inv_mass[i] * dt);
        spin[i] += t * (inv_inertia[i] * dt);
        position[i] += velocity[i] * dt;
        const Vec3& x = position[i];
        if (!x.allFinite() || !velocity[i].allFinite() || (x.array() < domain.lower.array()).any() ||
            (x.array() > domain.upper.array()).any()) {
          bad = 1;
        }
      }
    }
    stage_times.integration += seconds_since(start);
    if (bad) report_escape();
  }

  [[noreturn]] void report_escape() const {
    for (std::size_t i = 0; i < count(); ++i) {
      const Vec3& x = position[i];
      if (!x.allFinite() || !velocity[i].allFinite()) {
        throw RunError(fmt::format("particle {} (r = {:.3g} mm) has a non-finite position or velocity at t = {:.6g} s "
                                   "(step {}): the time step is probably too large for the contact stiffness",
                                   i, radius[i] * 1e3, time, steps));
      }
      if ((x.array() < domain.lower.array()).any() || (x.array() > domain.upper.array()).any()) {
        throw RunError(fmt::format(
            "particle {} (r = {:.3g} mm) left the domain at t = {:.6g} s (step {}), at ({:.4g}, {:.4g}, {:.4g}) m "
            "moving at {:.3g} m/s: a wall is probably missing or too thin for the speed, or the domain is too small",
            i, radius[i] * 1e3, time, steps, x.x(), x.y(), x.z(), velocity[i].norm()));
      }
    }
    throw RunError("a particle left the domain (not found again)");
  }

  void remove_walls_due() {
    for (std::size_t f = 0; f < facets.size(); ++f) {
      if (facet_removed[f] || time < facets[f].removal_time) continue;
      facet_removed[f] = 1;
      for (std::size_t i = 0; i < count(); ++i) {
        for (auto c = static_cast<std::size_t>(candidate_offset[i]); c < static_cast<std::size_t>(candidate_offset[i + 1]); ++c) {
          if (static_cast<std::size_t>(candidate_facet[c]) != f || !candidate_state[c].touching) continue;
          const ClosestPoint cp = closest_point(facets[f], position[i]);
          const double overlap = std::max(0.0, radius[i] - (cp.point - position[i]).norm());
          removed_with_walls += contact::strain_energy(facet_law(i, facets[f]), overlap, candidate_state[c].history);
          candidate_state[c] = {};
        }
      }
    }
  }

  void check_energy() {
    const EnergyBudget e = budget();
    peak_kinetic = std::max(peak_kinetic, e.kinetic());
    const double growth = e.total() - initial_total;
    const double scale = peak_kinetic + e.dissipated();
    if (scale > 0.0 && growth > kEnergyGrowthTolerance * scale) {
      // The particle with the largest kinetic energy is the most likely seat of the instability.
      std::size_t worst = 0;
      double worst_energy = -1.0;
      for (std::size_t i = 0; i < count(); ++i) {
        const double k = mass[i] * velocity[i].squaredNorm();
        if (k > worst_energy) worst_energy = k, worst = i;
      }
      throw RunError(fmt::format(
          "the total energy grew by {:.3g} J with no source (peak kinetic {:.3g} J, dissipated {:.3g} J) at t = {:.6g} s; "
          "fastest particle {} (r = {:.3g} mm, {:.3g} m/s): the time step is probably too large, lower time_step or "
          "safety_factor",
          growth, peak_kinetic, e.dissipated(), time, worst, radius[worst] * 1e3, velocity[worst].norm()));
    }
  }

  /// The budget at the current positions (the contacts as the next force evaluation will see them).
  EnergyBudget budget() const {
    EnergyBudget e;
    std::vector<FacetTouch> touches;
    for (std::size_t i = 0; i < count(); ++i) {
      e.kinetic_translational += 0.5 * mass[i] * velocity[i].squaredNorm();
      e.kinetic_rotational += 0.5 / inv_inertia[i] * spin[i].squaredNorm();
      e.potential -= mass[i] * gravity.dot(position[i]);
      e.dissipated_damping += dissipated[i].damping;
      e.dissipated_friction += dissipated[i].friction;
      e.dissipated_rolling += dissipated[i].rolling;
      e.dissipated_local += dissipated_local[i];
    }
    for (std::size_t i = 0; i < count(); ++i) {
      for (auto k = static_cast<std::size_t>(pairs.offset[i]); k < static_cast<std::size_t>(pairs.offset[i + 1]); ++k) {
        const auto j = static_cast<std::size_t>(pairs.partner[k]);
        const double overlap = radius[i] + radius[j] - (position[j] - position[i]).norm();
        if (overlap <= 0.0) continue;
        e.strain += contact::strain_energy(ball_law(i, j), overlap, pair_history[k]);
      }
      find_wall_contacts(i, touches);
      for (const FacetTouch& t : touches) {
        const Facet& f = facets[static_cast<std::size_t>(t.facet)];
        const auto c = static_cast<std::size_t>(candidate_offset[i] + t.candidate);
        e.strain += contact::strain_energy(facet_law(i, f), radius[i] - (t.point - position[i]).norm(),
                                           candidate_state[c].history);
      }
    }
    e.removed_with_walls = removed_with_walls;
    return e;
  }

  void step() {
    remove_walls_due();
    if (grid.needs_rebuild(position)) rebuild();
    ball_contacts();
    wall_contacts();
    gather_and_integrate();
    time = static_cast<double>(steps + 1) * dt;
    ++steps;
    if (steps % kEnergyCheckInterval == 0) check_energy();
  }
};

Engine::Engine(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {
  Impl& m = *impl_;
  m.rules.assign(scene, scene.contacts);
  check_rules_cover_scene(scene, m.rules);
  m.dt = checked_time_step(scene);
  m.gravity = scene.gravity;
  m.domain = scene.domain;
  m.local_damping = scene.local_damping;

  const std::size_t n = scene.particles.size();
  m.position.resize(n);
  m.velocity.resize(n);
  m.spin.resize(n);
  m.force.assign(n, Vec3::Zero());
  m.torque.assign(n, Vec3::Zero());
  m.radius.resize(n);
  m.mass.resize(n);
  m.inv_mass.resize(n);
  m.inv_inertia.resize(n);
  m.group.resize(n);
  m.dissipated.assign(n, {});
  m.dissipated_local.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const ParticleSpec& p = scene.particles[i];
    m.position[i] = p.position;
    m.velocity[i] = p.velocity;
    m.spin[i] = p.angular_velocity;
    m.radius[i] = p.radius;
    m.mass[i] = sphere_mass(p.radius, p.density);
    m.inv_mass[i] = 1.0 / m.mass[i];
    m.inv_inertia[i] = 1.0 / (0.4 * m.mass[i] * p.radius * p.radius);
    m.group[i] = p.group;
  }

  double largest = 0.0;
  for (double r : m.radius) largest = std::max(largest, r);
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    for (const Triangle& t : scene.walls[w].triangles) {
      m.facets.push_back(make_facet(t, scene.walls[w].facet_group, static_cast<int>(w), scene.walls[w].removal_time));
    }
  }
  m.facet_removed.assign(m.facets.size(), 0);
  m.facet_grid = std::make_unique<FacetGrid>(m.facets, largest + m.grid.skin());
  m.rebuild();
  m.initial_total = m.budget().total();
}

Engine::~Engine() = default;

void Engine::step() { impl_->step(); }

void Engine::advance_to(double time) {
  while (impl_->time + 0.5 * impl_->dt < time) impl_->step();
}

double Engine::time() const { return impl_->time; }
std::int64_t Engine::step_count() const { return impl_->steps; }
double Engine::time_step() const { return impl_->dt; }
std::size_t Engine::particle_count() const { return impl_->count(); }

std::size_t Engine::contact_count() const {
  std::size_t n = 0;
  for (std::uint8_t t : impl_->pair_touching) n += t;
  for (const WallContactState& s : impl_->candidate_state) n += s.touching ? 1 : 0;
  return n;
}

std::span<const Vec3> Engine::positions() const { return impl_->position; }
std::span<const Vec3> Engine::velocities() const { return impl_->velocity; }
std::span<const Vec3> Engine::angular_velocities() const { return impl_->spin; }
std::span<const double> Engine::radii() const { return impl_->radius; }
std::span<const double> Engine::masses() const { return impl_->mass; }
EnergyBudget Engine::energy() const { return impl_->budget(); }
double Engine::kinetic_energy() const {
  const Impl& m = *impl_;
  double kinetic = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) {
    kinetic += 0.5 * m.mass[i] * m.velocity[i].squaredNorm() + 0.5 / m.inv_inertia[i] * m.spin[i].squaredNorm();
  }
  return kinetic;
}

void Engine::set_wall_removal_time(std::size_t wall, double time) {
  for (Facet& facet : impl_->facets) {
    if (static_cast<std::size_t>(facet.wall) == wall) facet.removal_time = time;
  }
}

void Engine::restart_clock() {
  Impl& m = *impl_;
  m.time = 0.0;
  m.steps = 0;
  m.dissipated.assign(m.count(), {});
  m.dissipated_local.assign(m.count(), 0.0);
  m.removed_with_walls = 0.0;
  m.peak_kinetic = 0.0;
  m.initial_total = m.budget().total();
}

StageTimes Engine::stage_times() const { return impl_->stage_times; }
void Engine::set_local_damping(double alpha) { impl_->local_damping = alpha; }

void Engine::set_contact_rules(const std::vector<ContactRule>& rules) {
  RuleTable table;
  Scene groups;
  groups.particle_groups.resize(static_cast<std::size_t>(impl_->rules.particle_groups));
  groups.facet_groups.resize(static_cast<std::size_t>(impl_->rules.facet_groups));
  table.assign(groups, rules);
  impl_->rules = std::move(table);
}

runfile::Checkpoint Engine::checkpoint() const {
  const Impl& m = *impl_;
  runfile::Checkpoint cp;
  cp.time = m.time;
  cp.step = m.steps;
  put_vectors(cp.reals["position"], m.position);
  put_vectors(cp.reals["velocity"], m.velocity);
  put_vectors(cp.reals["angular_velocity"], m.spin);
  // Touching contacts only: the pair list itself is rebuilt on restore (forces do not depend on it).
  std::vector<std::int64_t>& pair_ids = cp.integers["pair_ij"];
  std::vector<Vec3> shear, rolling;
  for (std::size_t i = 0; i < m.count(); ++i) {
    for (auto k = static_cast<std::size_t>(m.pairs.offset[i]); k < static_cast<std::size_t>(m.pairs.offset[i + 1]); ++k) {
      if (!m.pair_touching[k]) continue;
      pair_ids.push_back(static_cast<std::int64_t>(i));
      pair_ids.push_back(m.pairs.partner[k]);
      shear.push_back(m.pair_history[k].shear_spring);
      rolling.push_back(m.pair_history[k].rolling_moment);
    }
  }
  put_vectors(cp.reals["pair_shear"], shear);
  put_vectors(cp.reals["pair_rolling"], rolling);
  std::vector<std::int64_t>& wall_ids = cp.integers["wall_contact"];
  std::vector<Vec3> wall_shear, wall_rolling, wall_normal;
  for (std::size_t i = 0; i < m.count(); ++i) {
    for (auto c = static_cast<std::size_t>(m.candidate_offset[i]); c < static_cast<std::size_t>(m.candidate_offset[i + 1]); ++c) {
      if (!m.candidate_state[c].touching) continue;
      wall_ids.push_back(static_cast<std::int64_t>(i));
      wall_ids.push_back(m.candidate_facet[c]);
      wall_shear.push_back(m.candidate_state[c].history.shear_spring);
      wall_rolling.push_back(m.candidate_state[c].history.rolling_moment);
      wall_normal.push_back(m.candidate_state[c].normal);
    }
  }
  put_vectors(cp.reals["wall_shear"], wall_shear);
  put_vectors(cp.reals["wall_rolling"], wall_rolling);
  put_vectors(cp.reals["wall_normal"], wall_normal);
  std::vector<double>& energy = cp.reals["dissipated"];
  for (std::size_t i = 0; i < m.count(); ++i) {
    energy.insert(energy.end(), {m.dissipated[i].damping, m.dissipated[i].friction, m.dissipated[i].rolling,
                                 m.dissipated_local[i]});
  }
  cp.reals["scalars"] = {m.local_damping, m.removed_with_walls, m.peak_kinetic, m.initial_total};
  cp.integers["facet_removed"].assign(m.facet_removed.begin(), m.facet_removed.end());
  return cp;
}

void Engine::restore(const runfile::Checkpoint& cp) {
  Impl& m = *impl_;
  const std::size_t n = m.count();
  get_vectors(cp, "position", m.position, n);
  get_vectors(cp, "velocity", m.velocity, n);
  get_vectors(cp, "angular_velocity", m.spin, n);
  m.time = cp.time;
  m.steps = cp.step;
  const auto integers = [&](const std::string& name) -> const std::vector<std::int64_t>& {
    const auto it = cp.integers.find(name);
    if (it == cp.integers.end()) throw InputError(fmt::format("checkpoint: array '{}' is missing", name));
    return it->second;
  };
  const auto reals = [&](const std::string& name) -> const std::vector<double>& {
    const auto it = cp.reals.find(name);
    if (it == cp.reals.end()) throw InputError(fmt::format("checkpoint: array '{}' is missing", name));
    return it->second;
  };
  const auto& removed = integers("facet_removed");
  if (removed.size() != m.facets.size()) throw InputError("checkpoint: facet count differs from the scene");
  for (std::size_t f = 0; f < removed.size(); ++f) m.facet_removed[f] = static_cast<std::uint8_t>(removed[f]);
  const auto& scalars = reals("scalars");
  if (scalars.size() != 4) throw InputError("checkpoint: array 'scalars' has the wrong size");
  m.local_damping = scalars[0];
  m.removed_with_walls = scalars[1];
  m.peak_kinetic = scalars[2];
  m.initial_total = scalars[3];
  const auto& energy = reals("dissipated");
  if (energy.size() != 4 * n) throw InputError("checkpoint: array 'dissipated' has the wrong size");
  for (std::size_t i = 0; i < n; ++i) {
    m.dissipated[i] = {energy[4 * i], energy[4 * i + 1], energy[4 * i + 2]};
    m.dissipated_local[i] = energy[4 * i + 3];
  }

  // Rebuild the lists for the restored positions, then put the touching contacts' history back.
  m.pairs = {};
  m.pair_history.clear();
  m.pair_touching.clear();
  m.candidate_offset.clear();
  m.candidate_facet.clear();
  m.candidate_state.clear();
  m.rebuild();
  const auto& pair_ids = integers("pair_ij");
  std::vector<Vec3> shear, rolling;
  get_vectors(cp, "pair_shear", shear, pair_ids.size() / 2);
  get_vectors(cp, "pair_rolling", rolling, pair_ids.size() / 2);
  for (std::size_t p = 0; p < pair_ids.size() / 2; ++p) {
    const auto i = static_cast<std::size_t>(pair_ids[2 * p]);
    const auto j = static_cast<std::int32_t>(pair_ids[2 * p + 1]);
    const auto* begin = m.pairs.partner.data() + m.pairs.offset[i];
    const auto* end = m.pairs.partner.data() + m.pairs.offset[i + 1];
    const auto* it = std::lower_bound(begin, end, j);
    if (it == end || *it != j) throw InputError(fmt::format("checkpoint: contact {}-{} is not within reach", i, j));
    const auto k = static_cast<std::size_t>(it - m.pairs.partner.data());
    m.pair_history[k] = {shear[p], rolling[p]};
    m.pair_touching[k] = 1;
  }
  const auto& wall_ids = integers("wall_contact");
  std::vector<Vec3> wall_shear, wall_rolling, wall_normal;
  get_vectors(cp, "wall_shear", wall_shear, wall_ids.size() / 2);
  get_vectors(cp, "wall_rolling", wall_rolling, wall_ids.size() / 2);
  get_vectors(cp, "wall_normal", wall_normal, wall_ids.size() / 2);
  for (std::size_t p = 0; p < wall_ids.size() / 2; ++p) {
    const auto i = static_cast<std::size_t>(wall_ids[2 * p]);
    const auto f = static_cast<std::int32_t>(wall_ids[2 * p + 1]);
    const auto* begin = m.candidate_facet.data() + m.candidate_offset[i];
    const auto* end = m.candidate_facet.data() + m.candidate_offset[i + 1];
    const auto* it = std::lower_bound(begin, end, f);
    if (it == end || *it != f) throw InputError(fmt::format("checkpoint: wall contact {}-{} is not within reach", i, f));
    WallContactState& state = m.candidate_state[static_cast<std::size_t>(it - m.candidate_facet.data())];
    state.history = {wall_shear[p], wall_rolling[p]};
    state.normal = wall_normal[p];
    state.touching = true;
  }
}

std::uint64_t Engine::state_hash() const {
  const Impl& m = *impl_;
  Hasher h;
  for (std::size_t i = 0; i < m.count(); ++i) {
    h.vec(m.position[i]);
    h.vec(m.velocity[i]);
    h.vec(m.spin[i]);
  }
  for (std::size_t i = 0; i < m.count(); ++i) {
    for (auto k = static_cast<std::size_t>(m.pairs.offset[i]); k < static_cast<std::size_t>(m.pairs.offset[i + 1]); ++k) {
      if (!m.pair_touching[k]) continue;
      const std::int64_t ij[2] = {static_cast<std::int64_t>(i), m.pairs.partner[k]};
      h.bytes(ij, sizeof ij);
      h.vec(m.pair_history[k].shear_spring);
      h.vec(m.pair_history[k].rolling_moment);
    }
  }
  return h.value;
}

}  // namespace debrislab::sim
