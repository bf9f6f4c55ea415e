#include "debrislab/sim/engine.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include <fmt/format.h>

#include "contact_batch.hpp"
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

/// 1, -1 or 0 (also for NaN), without a branch: the signs of a settling bed's velocities are a coin toss,
/// and the branches they took cost more than the rest of the integration (PFC local damping, below).
double sign_of(double v) {
  return static_cast<double>(static_cast<int>(v > 0.0) - static_cast<int>(v < 0.0));
}

double sphere_mass(double radius, double density) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius * density;
}

// A build configured with DEBRISLAB_VALIDATE (CMake option) checks every neighbour build, part plan and
// step's near pairs of every engine (Engine::set_validation).
#ifdef DEBRISLAB_VALIDATE
constexpr bool kValidateByDefault = true;
#else
constexpr bool kValidateByDefault = false;
#endif

// Steps between two checks of the energy budget for a blow-up.
constexpr std::int64_t kEnergyCheckInterval = 500;
// A total energy that grew by more than this share of (peak kinetic energy + energy dissipated so far)
// has a source that is not physical: the integration is unstable.
constexpr double kEnergyGrowthTolerance = 0.5;
// Steps between two re-sorts of the particles along a space-filling curve (LIGGGHTS sorts every 1000).
constexpr std::int64_t kSpaceSortInterval = 1000;
// Below this many particles a step is too short to pay for waking threads (the result is the same).
constexpr std::size_t kParallelThreshold = 1024;
// The pair loop asks for the data of the pair this many places ahead: its partner is an index the hardware
// cannot guess, and the loop otherwise waits on those loads (16% of a step on the peers' b1_100k, one thread;
// 4 and 16 ahead were no better, prefetching force, torque, radius and mass as well neither).
constexpr std::size_t kPrefetchAhead = 8;
// A step scans, of the listed pairs, only those closer than ri + rj + a near skin (see select_near_pairs),
// chosen again each time so that the selection lasts about kNearSelectionSteps steps at the last step's
// largest move, within these shares of the skin.
constexpr double kNearSelectionSteps = 10.0;
constexpr double kNearSkinLeast = 1.0 / 16.0;
constexpr double kNearSkinMost = 0.5;
// Parts a thread's share of a step is cut into: the last ones of a thread that runs late are taken by
// the other threads (see PartQueue). More parts balance finer and make more boundary pairs.
constexpr std::size_t kPartsPerThread = 8;
// Each part of a thread's run takes this share of the work of the part before: a thread that is done
// waits at most for the other's part in hand, and the last parts, the ones taken over, are the smallest
// (the 8th is 1/27 of a run). Unequal parts also have less surface between them than equal ones (b2_44k:
// 15,400 boundary pairs of 155,000 against 17,500).
constexpr double kPartShrink = 0.75;
// What a step's integration found (integrate).
constexpr unsigned kEscaped = 1, kMovedBeyondSkin = 2;

/// Splits particles [0, n) into contiguous ranges, range p ending where the work reaches share[p + 1] of
/// the total (share ascends from 0 to 1); `cost(i)` is the work of particles [0, i), non-decreasing with
/// cost(0) = 0. Returns the share.size() range bounds. The work per particle is uneven: in the half pair
/// list the lower index owns each pair (the first half of the particles owns about three quarters of the
/// pairs), and only particles near walls have wall candidates.
template <class Cost>
std::vector<std::size_t> split_by_cost(std::size_t n, std::span<const double> share, Cost cost) {
  std::vector<std::size_t> bound(share.size(), n);
  bound[0] = 0;
  const double total = cost(n);
  for (std::size_t p = 1; p < bound.size() - 1; ++p) {
    const double target = total * share[p];
    std::size_t low = bound[p - 1], high = n;
    while (low < high) {  // the first i whose cost reaches the target
      const std::size_t mid = low + (high - low) / 2;
      if (cost(mid) < target) {
        low = mid + 1;
      } else {
        high = mid;
      }
    }
    bound[p] = low;
  }
  return bound;
}

/// Where the parts of `threads` runs of `per_thread` parts end, as shares of the step's work: the runs
/// take equal shares, and within a run each part kPartShrink times the share of the one before.
std::vector<double> part_shares(std::size_t threads, std::size_t per_thread) {
  std::vector<double> within(per_thread + 1, 0.0);
  double weight = 1.0;
  for (std::size_t k = 0; k < per_thread; ++k, weight *= kPartShrink) within[k + 1] = within[k] + weight;
  std::vector<double> share;
  for (std::size_t t = 0; t < threads; ++t) {
    for (std::size_t k = 0; k < per_thread; ++k) {
      share.push_back((static_cast<double>(t) + within[k] / within[per_thread]) /
                      static_cast<double>(threads));
    }
  }
  share.push_back(1.0);
  return share;
}

/// The parts of one parallel phase, handed out to a team of threads: each thread owns a contiguous run of
/// parts and takes them from its front; a thread whose run is done takes the last parts of the others' runs.
/// The work a part does does not depend on the thread that does it, so the results do not either; the
/// runs keep most parts with their owner (and in its cache) while a slow thread (uneven contacts, a core
/// shared with another process) no longer holds up the step.
class PartQueue {
 public:
  /// Gives `threads` threads runs of about equal length of parts [0, parts).
  void reset(std::size_t threads, std::size_t parts) {
    if (runs_.size() != threads) runs_ = std::vector<Run>(threads);
    for (std::size_t t = 0; t < threads; ++t) {
      runs_[t].bounds.store(pack(t * parts / threads, (t + 1) * parts / threads), std::memory_order_relaxed);
    }
  }

  /// The next part for thread `thread`, or false when every part is taken.
  bool next(std::size_t thread, std::size_t& part) {
    if (take(runs_[thread], false, part)) return true;
    for (std::size_t k = 1; k < runs_.size(); ++k) {
      if (take(runs_[(thread + k) % runs_.size()], true, part)) return true;
    }
    return false;
  }

 private:
  struct Run {
    alignas(64) std::atomic<std::uint64_t> bounds{0};  // front << 32 | back: parts [front, back) are left
  };

  static std::uint64_t pack(std::size_t front, std::size_t back) { return std::uint64_t{front} << 32 | back; }

  static bool take(Run& run, bool from_back, std::size_t& part) {
    std::uint64_t bounds = run.bounds.load(std::memory_order_relaxed);
    for (;;) {
      const std::size_t front = bounds >> 32, back = bounds & 0xffffffffu;
      if (front >= back) return false;
      const std::uint64_t left = from_back ? pack(front, back - 1) : pack(front + 1, back);
      if (run.bounds.compare_exchange_weak(bounds, left, std::memory_order_relaxed)) {
        part = from_back ? back - 1 : front;
        return true;
      }
    }
  }

  std::vector<Run> runs_;
};

// Work of one particle (gravity, integration), one pair and one wall candidate in a step, in one unit:
// rough weights, only the balance between threads depends on them (with them the two threads' busy times
// differed by 3% on the peers' b1_100k and 7% on b2_44k).
constexpr double kCostPerParticle = 3.0, kCostPerPair = 1.0, kCostPerWallCandidate = 4.0;

/// One ball-ball contact in one step: what it applies to its owner i and its partner j.
struct PairContact {
  Vec3 force = Vec3::Zero();           ///< on i, at the contact point (j gets the opposite)
  Vec3 moment_owner = Vec3::Zero();    ///< on i
  Vec3 moment_partner = Vec3::Zero();  ///< on j
  contact::Dissipation dissipated;     ///< booked on i; a contact that ended leaves its spring energy here
};

/// What became of a boundary pair this step.
enum class BoundaryState : std::uint8_t {
  apart,     ///< no contact: nothing to book
  touching,  ///< the spheres touch: force, moments and dissipation apply
  released,  ///< the contact ended: its spring energy is booked as dissipated
};

/// A boundary pair as its partner's part books it: the partner and the pair's boundary slot.
struct IncomingPair {
  std::int32_t partner = 0;
  std::int32_t slot = 0;
};

/// A pair a step scans (see select_near_pairs), with its spheres: the scan reads them in its order.
struct NearPair {
  std::int32_t pair = 0;
  std::int32_t owner = 0;
  std::int32_t partner = 0;
};

/// What a part's pair walk found in a stretch of pairs, in the pairs' order: each pair whose spheres
/// touch, each pair whose contact ended now, and each boundary pair (see part_pair_forces).
struct PairEvents {
  static constexpr std::size_t kCapacity = 256;
  enum Kind : std::uint8_t { contact, ended, boundary };
  std::array<std::int32_t, kCapacity> pair, row;
  std::array<std::uint8_t, kCapacity> kind;
  std::array<double, kCapacity> energy;  ///< of an ended contact: its springs' energy
  /// Of the touching pairs, in their order: the offset xj - xi and its square.
  std::array<Vec3, contact::BallContactBatch::kCapacity> offset;
  std::array<double, contact::BallContactBatch::kCapacity> offset2;
};

/// What a part's wall stage books, in the order its spheres' contacts were found (see part_walls): a
/// touching contact (the next lane of the wall batch) or the spring energy of a contact that ended now.
struct WallEvent {
  std::int32_t sphere = 0;
  std::int32_t candidate = -1;  ///< the touching contact's candidate; -1: a contact that ended
  double energy = 0.0;          ///< of a contact that ended: its springs' energy
};

/// What a thread gathers while it walks a part's pairs (see part_pair_forces) and its spheres' wall
/// contacts (part_walls); kept from step to step, so that a step allocates nothing.
struct alignas(64) ThreadScratch {
  contact::BallContactBatch batch;
  PairEvents events;
  contact::WallContactBatch wall_batch;
  std::vector<WallEvent> wall_events;
  std::vector<FacetTouch> touches;
  std::vector<std::uint8_t> chosen;
};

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
  std::vector<int> ball_ball;   // [gi * particle_groups + gj]
  std::vector<int> ball_facet;  // [gi * facet_groups + fg]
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
        ball_ball.at(static_cast<std::size_t>(rule.first_group * particle_groups + rule.second_group)) =
            index;
        ball_ball.at(static_cast<std::size_t>(rule.second_group * particle_groups + rule.first_group)) =
            index;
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

void check_rules_cover_scene(const Scene& scene) {
  const std::vector<GroupPair> uncovered = uncovered_group_pairs(scene);
  if (uncovered.empty()) return;
  const GroupPair& pair = uncovered.front();
  if (pair.second_is_facet_group) {
    throw InputError(
        fmt::format("{}: no [[contact]] rule between particle group '{}' and facet group '{}': add one",
                    scene.source_path, pair.first_name(scene), pair.second_name(scene)));
  }
  throw InputError(fmt::format("{}: no [[contact]] rule between particle groups '{}' and '{}': add one",
                               scene.source_path, pair.first_name(scene), pair.second_name(scene)));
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

void get_vectors(const Checkpoint& cp, const std::string& name, std::vector<Vec3>& out, std::size_t count) {
  const auto it = cp.reals.find(name);
  if (it == cp.reals.end() || it->second.size() != 3 * count) {
    throw InputError(fmt::format(
        "checkpoint: array '{}' is missing or has the wrong size (expected {} values)", name, 3 * count));
  }
  out.resize(count);
  for (std::size_t k = 0; k < count; ++k)
    out[k] = Vec3(it->second[3 * k], it->second[3 * k + 1], it->second[3 * k + 2]);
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
    throw InputError(
        fmt::format("{}: [simulation] time_step is not given and there are no contacts to derive it "
                    "from: set time_step",
                    scene.source_path));
  }
  const double allowed = scene.safety_factor * critical.seconds;
  if (scene.time_step <= 0.0) return allowed;
  if (scene.time_step > allowed) {
    throw InputError(fmt::format(
        "{}: [simulation] time_step = {:.3g} s exceeds safety_factor {} x the critical step {:.3g} s of the "
        "smallest contact (r = {:.3g} mm, particle #{}); lower time_step to at most {:.3g} s or omit it",
        scene.source_path, scene.time_step, scene.safety_factor, critical.seconds, critical.radius * 1e3,
        critical.particle + 1, allowed));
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
  std::vector<std::int32_t> id;  // the scene's index of each particle (they are stored in space order)
  double sort_cell = 0.0;  // cell of the space-filling curve [m]: the smallest diameter (not the skin, so
                           // that the order, and with it every sum, is the same for any skin)
  std::vector<contact::Dissipation> dissipated;  // accumulated per particle, summed in index order
  std::vector<double> dissipated_local;
  std::vector<std::uint8_t> lost_flag;  // deleted as lost: parked outside the domain, inverse mass 0

  // Ball-ball pairs, with history.
  NeighborGrid grid;
  PairList pairs;
  std::vector<contact::History> pair_history;
  std::vector<std::uint8_t> pair_touching;
  // The list and histories before the last build, kept so that the next build reuses their memory: on the
  // full-scale fine gradation (128,000 spheres, 810,000 pairs) fresh ones were mapped anew at every build,
  // and their page faults cost more than the search.
  PairList spare_pairs;
  std::vector<contact::History> spare_history;
  std::vector<std::uint8_t> spare_touching;

  // A step's parts (see contacts_and_integration): contiguous particle ranges (see part_shares), made
  // again after each neighbour build and whenever the thread count changes.
  std::vector<std::size_t> part_bound;  // part p is particles [part_bound[p], part_bound[p + 1])
  std::vector<std::size_t>
      part_boundary_begin;  // part p owns the boundary pairs of slots [begin[p], begin[p + 1])
  std::vector<std::int32_t> boundary_pair;       // per slot: a pair whose partner lies in a later part
  std::vector<std::int32_t> boundary_slot;       // per pair: its slot, or -1
  std::vector<PairContact> boundary_contact;     // per slot: this step's contact, when it touches or ended
  std::vector<BoundaryState> boundary_state;     // per slot: which of the three
  std::vector<IncomingPair> incoming;            // boundary pairs by partner, then by owner, ascending
  std::vector<std::size_t> part_incoming_begin;  // part p's partners: incoming [begin[p], begin[p + 1])
  // The pairs a step scans (see select_near_pairs): part p's are near_pair [pairs.offset[part_bound[p]],
  // near_end[p]), ascending pair indices. They hold until a sphere has moved half of near_skin since they
  // were selected; near_drift bounds how far any sphere has moved since then.
  std::vector<NearPair> near_pair;
  std::vector<std::size_t> near_end;
  double near_skin = 0.0;
  double near_drift = 0.0;
  double last_move = 0.0;  // [m] the farthest any sphere moved in the last step
  bool near_current = false;
  PartQueue boundary_queue, part_queue;       // who takes which part in the step's two phases
  std::vector<ThreadScratch> thread_scratch;  // one a thread
  bool lists_outdated = false;                // a particle moved beyond half the skin since the last build
  bool validate = kValidateByDefault;  // check every build, part plan and step's near pairs (set_validation)

  // Walls.
  std::vector<Facet> facets;
  std::vector<std::uint8_t> facet_removed;
  std::vector<Triangle> facet_base;       // each facet's scene position, before its wall's motion
  std::vector<Vec3> facet_velocity;       // each facet's velocity now (zero for a wall standing still)
  std::vector<WallMotion> wall_motion;    // per wall of the scene
  std::vector<Vec3> listed_displacement;  // per wall: its displacement when the wall candidates were listed
  std::vector<double> wall_work;          // per particle: work done on it by moving walls [J]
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
  // Particles deleted as lost (Domain::lost = delete), in the order they left, and their energy then.
  std::vector<LostParticle> lost;
  double removed_with_particles = 0.0;
  double park_spacing = 1.0;  // [m] between the parking places of deleted particles: no two can touch
  double peak_kinetic = 0.0;
  double initial_total = 0.0;
  StageTimes stage_times;

  // The public arrays in the scene's order, copied on demand from the stored (space) order.
  template <class T>
  struct SceneOrderCopy {
    std::vector<T> values;
    std::uint64_t version = ~std::uint64_t{0};
  };
  std::uint64_t state_version = 0;  // bumped by every change of the dynamic state
  std::uint64_t order_version = 0;  // bumped by every change of the order
  mutable SceneOrderCopy<Vec3> scene_position, scene_velocity, scene_spin;
  mutable SceneOrderCopy<double> scene_radius, scene_mass;

  template <class T>
  std::span<const T> in_scene_order(const std::vector<T>& stored, SceneOrderCopy<T>& copy,
                                    std::uint64_t version) const {
    if (copy.version != version) {
      copy.values.resize(stored.size());
      for (std::size_t k = 0; k < stored.size(); ++k)
        copy.values[static_cast<std::size_t>(id[k])] = stored[k];
      copy.version = version;
    }
    return copy.values;
  }

  explicit Impl(const Scene& s) : grid(default_skin(s)) {}

  /// The scene's skin, or the smallest diameter: on the full-scale group 3 fill (4-60 mm, settling on one
  /// thread, run side by side) 4 mm ran 10% faster than the smallest radius, 2 mm. Speed only.
  static double default_skin(const Scene& s) {
    if (s.neighbor_skin > 0.0) return s.neighbor_skin;
    double smallest = std::numeric_limits<double>::infinity();
    for (const ParticleSpec& p : s.particles) smallest = std::min(smallest, p.radius);
    return std::isfinite(smallest) ? 2.0 * smallest : 1.0e-3;
  }

  std::size_t count() const { return position.size(); }

  /// Stores the particles in the order `order` (element k: the current slot of the particle that goes to
  /// slot k), carrying every per-particle array, the pair list with its history and the wall candidates.
  void apply_order(std::span<const std::int32_t> order) {
    const std::size_t n = count();
    const auto permute = [&](auto& values) {
      std::remove_reference_t<decltype(values)> out(values.size());
      for (std::size_t k = 0; k < n; ++k) out[k] = values[static_cast<std::size_t>(order[k])];
      values = std::move(out);
    };
    permute(position), permute(velocity), permute(spin), permute(radius), permute(mass), permute(inv_mass);
    permute(inv_inertia), permute(group), permute(dissipated), permute(dissipated_local), permute(id);
    permute(wall_work), permute(lost_flag);
    std::vector<std::int32_t> new_index_of_old(n);
    for (std::size_t k = 0; k < n; ++k)
      new_index_of_old[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
    if (pairs.particle_count() == n) {
      const std::vector<std::int32_t> origin = renumber_pairs(pairs, new_index_of_old, spare_pairs);
      adopt_pairs(spare_pairs, origin);
    }
    if (candidate_offset.size() == n + 1) {
      std::vector<std::int32_t> offset(n + 1, 0), facet_ids;
      std::vector<WallContactState> state;
      facet_ids.reserve(candidate_facet.size());
      state.reserve(candidate_state.size());
      for (std::size_t k = 0; k < n; ++k) {
        const auto old = static_cast<std::size_t>(order[k]);
        for (auto c = static_cast<std::size_t>(candidate_offset[old]);
             c < static_cast<std::size_t>(candidate_offset[old + 1]); ++c) {
          facet_ids.push_back(candidate_facet[c]);
          state.push_back(candidate_state[c]);
        }
        offset[k + 1] = static_cast<std::int32_t>(facet_ids.size());
      }
      candidate_offset = std::move(offset);
      candidate_facet = std::move(facet_ids);
      candidate_state = std::move(state);
    }
    ++state_version;
    ++order_version;
    part_bound.clear();
  }

  /// Re-sorts the particles along a space-filling curve and rebuilds the lists. Spheres near in space are
  /// then near in memory: the pair loops stay in cache, and the parts of a step (contiguous index ranges)
  /// share few pairs. The order depends on the positions alone, so it is the same for any thread count.
  void sort_in_space() {
    const auto start = Clock::now();
    if (count() >= 2) apply_order(space_filling_order(position, sort_cell));
    stage_times.neighbor_build += seconds_since(start);
    rebuild();
  }

  /// Takes `list` as the pair list, and leaves the current one in it; pair k carries the history of the
  /// current list's pair source[k] (-1: none).
  void adopt_pairs(PairList& list, const std::vector<std::int32_t>& source) {
    spare_history.resize(list.size());
    spare_touching.resize(list.size());
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < list.size(); ++k) {
      const bool carried = source[k] >= 0;
      spare_history[k] = carried ? pair_history[static_cast<std::size_t>(source[k])] : contact::History{};
      spare_touching[k] = carried ? pair_touching[static_cast<std::size_t>(source[k])] : std::uint8_t{0};
    }
    std::swap(pairs, list);
    pair_history.swap(spare_history);
    pair_touching.swap(spare_touching);
  }

  void rebuild() {
    const auto start = Clock::now();
    grid.build(position, radius, spare_pairs);
    const std::vector<std::int32_t> match = match_pairs(pairs, spare_pairs);
    adopt_pairs(spare_pairs, match);
    rebuild_wall_candidates();
    part_bound.clear();  // parts are made again for the new lists
    lists_outdated = false;
    stage_times.neighbor_build += seconds_since(start);
    ++stage_times.neighbor_builds;
    if (validate) validate_lists();
  }

  [[noreturn]] void invalid(const std::string& what) const {
    throw RunError(fmt::format("validation failed at step {} (t = {:.9g} s): {}", steps, time, what));
  }

  /// Checks the lists a build made against their definitions, the slow way (Engine::set_validation): the
  /// pair list holds every pair closer than ri + rj + skin once (i < j, rows ascending, the reverse lists
  /// their inverse); every sphere lists every facet within its radius plus the skin.
  void validate_lists() const {
    const std::size_t n = count();
    const double skin = grid.skin();
    if (pairs.particle_count() != n || pairs.owner.size() != pairs.size())
      invalid("pair list of another size");
    for (std::size_t i = 0; i < n; ++i) {
      const auto begin = static_cast<std::size_t>(pairs.offset[i]),
                 end = static_cast<std::size_t>(pairs.offset[i + 1]);
      for (std::size_t k = begin; k < end; ++k) {
        const auto j = static_cast<std::size_t>(pairs.partner[k]);
        if (static_cast<std::size_t>(pairs.owner[k]) != i || j <= i || j >= n ||
            (k > begin && pairs.partner[k] <= pairs.partner[k - 1]))
          invalid(fmt::format("pair {} of particle {}: partner {} out of order", k, id[i], j));
      }
      for (std::size_t j = i + 1; j < n; ++j) {
        const double reach = radius[i] + radius[j] + skin;
        if ((position[j] - position[i]).squaredNorm() >= reach * reach) continue;
        const auto* row = pairs.partner.data();
        if (!std::binary_search(row + begin, row + end, static_cast<std::int32_t>(j)))
          invalid(fmt::format("particles {} and {} are within reach and not listed", id[i], id[j]));
      }
    }
    std::size_t reversed = 0;
    for (std::size_t j = 0; j < n; ++j) {
      for (auto r = pairs.reverse_offset[j]; r < pairs.reverse_offset[j + 1]; ++r, ++reversed) {
        const auto k = static_cast<std::size_t>(pairs.reverse_pair[static_cast<std::size_t>(r)]);
        if (static_cast<std::size_t>(pairs.partner[k]) != j)
          invalid(fmt::format("reverse list of particle {} names pair {} of another partner", id[j], k));
      }
    }
    if (reversed != pairs.size()) invalid("the reverse lists do not hold every pair once");
    for (std::size_t i = 0; i < n; ++i) {
      if (lost_flag[i]) continue;
      const auto begin = candidate_facet.begin() + candidate_offset[i];
      const auto end = candidate_facet.begin() + candidate_offset[i + 1];
      for (std::size_t f = 0; f < facets.size(); ++f) {
        if (facet_removed[f]) continue;
        const double reach = radius[i] + skin;
        if ((closest_point(facets[f], position[i]).point - position[i]).squaredNorm() >= reach * reach)
          continue;
        if (!std::binary_search(begin, end, static_cast<std::int32_t>(f)))
          invalid(fmt::format("facet {} is within reach of particle {} and not its candidate", f, id[i]));
      }
    }
  }

  /// Checks a part plan: the parts cover the particles in order, and a pair has a boundary slot exactly when
  /// its partner lies in a later part than its owner, listed once by its owner's part and once by its
  /// partner's.
  void validate_parts() const {
    const std::size_t n = count();
    if (part_bound.empty() || part_bound.front() != 0 || part_bound.back() != n ||
        !std::is_sorted(part_bound.begin(), part_bound.end()))
      invalid("the parts do not cover the particles in order");
    for (std::size_t p = 0; p + 1 < part_bound.size(); ++p) {
      for (std::size_t i = part_bound[p]; i < part_bound[p + 1]; ++i) {
        for (auto k = static_cast<std::size_t>(pairs.offset[i]);
             k < static_cast<std::size_t>(pairs.offset[i + 1]); ++k) {
          const bool crosses = static_cast<std::size_t>(pairs.partner[k]) >= part_bound[p + 1];
          const std::int32_t slot = boundary_slot[k];
          if (crosses != (slot >= 0))
            invalid(fmt::format("pair {} of particle {}: boundary slot {}", k, id[i], slot));
          if (slot >= 0 && (boundary_pair[static_cast<std::size_t>(slot)] != static_cast<std::int32_t>(k) ||
                            static_cast<std::size_t>(slot) < part_boundary_begin[p] ||
                            static_cast<std::size_t>(slot) >= part_boundary_begin[p + 1]))
            invalid(fmt::format("boundary slot {} is not pair {} of part {}", slot, k, p));
        }
      }
    }
    if (incoming.size() != boundary_pair.size())
      invalid("the partners' lists do not hold every boundary pair once");
    for (std::size_t p = 0; p + 1 < part_bound.size(); ++p) {
      for (std::size_t e = part_incoming_begin[p]; e < part_incoming_begin[p + 1]; ++e) {
        const auto j = static_cast<std::size_t>(incoming[e].partner);
        const auto k = static_cast<std::size_t>(boundary_pair[static_cast<std::size_t>(incoming[e].slot)]);
        if (j < part_bound[p] || j >= part_bound[p + 1] || static_cast<std::size_t>(pairs.partner[k]) != j)
          invalid(fmt::format("part {} lists boundary pair {} for partner {}", p, k, j));
      }
    }
  }

  /// Splits the particles into `threads` runs of `per_thread` parts (see part_shares) and lists the boundary
  /// pairs, those whose partner lies in a later part than their owner, by owner and by partner.
  void plan_parts(std::size_t threads, std::size_t per_thread) {
    const std::size_t n = count();
    part_bound = split_by_cost(n, part_shares(threads, per_thread), [&](std::size_t i) {
      return kCostPerParticle * static_cast<double>(i) + kCostPerPair * pairs.offset[i] +
             kCostPerWallCandidate * candidate_offset[i];
    });
    boundary_slot.assign(pairs.size(), -1);
    boundary_pair.clear();
    part_boundary_begin.assign(1, 0);
    for (std::size_t p = 0; p + 1 < part_bound.size(); ++p) {
      for (std::size_t i = part_bound[p]; i < part_bound[p + 1]; ++i) {
        for (auto k = pairs.offset[i]; k < pairs.offset[i + 1]; ++k) {
          if (static_cast<std::size_t>(pairs.partner[static_cast<std::size_t>(k)]) < part_bound[p + 1])
            continue;
          boundary_slot[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(boundary_pair.size());
          boundary_pair.push_back(k);
        }
      }
      part_boundary_begin.push_back(boundary_pair.size());
    }
    incoming.clear();
    part_incoming_begin.assign(1, 0);
    for (std::size_t p = 0; p + 1 < part_bound.size(); ++p) {
      for (std::size_t j = part_bound[p]; j < part_bound[p + 1]; ++j) {
        for (auto r = pairs.reverse_offset[j]; r < pairs.reverse_offset[j + 1]; ++r) {
          const auto k = static_cast<std::size_t>(pairs.reverse_pair[static_cast<std::size_t>(r)]);
          if (static_cast<std::size_t>(pairs.owner[k]) >= part_bound[p]) break;  // the rest lie in this part
          incoming.push_back({static_cast<std::int32_t>(j), boundary_slot[k]});
        }
      }
      part_incoming_begin.push_back(incoming.size());
    }
    boundary_contact.resize(boundary_pair.size());
    boundary_state.resize(boundary_pair.size());
    near_pair.resize(pairs.size());
    near_end.assign(part_bound.size() - 1, 0);
    near_current = false;
    if (validate) validate_parts();
  }

  /// Lists each sphere's candidate facets: those within its radius plus the skin. A sphere moves at most the
  /// skin from here before the next listing (half the skin since the last neighbour build, which may lie half
  /// a skin back), and a moving wall at most half the skin (place_moving_walls lists again then): a moving
  /// facet is listed within the radius plus twice the skin.
  void rebuild_wall_candidates() {
    const std::size_t n = count();
    std::vector<std::int32_t> offset(n + 1, 0);
    std::vector<std::vector<std::int32_t>> near(n);
    const double skin = grid.skin();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      for (const std::int32_t f : facet_grid->near(position[i])) {
        if (facet_removed[static_cast<std::size_t>(f)]) continue;
        const Facet& facet = facets[static_cast<std::size_t>(f)];
        const ClosestPoint cp = closest_point(facet, position[i]);
        const bool moves = wall_motion[static_cast<std::size_t>(facet.wall)].moves();
        const double reach = radius[i] + (moves ? 2.0 * skin : skin);
        if ((cp.point - position[i]).squaredNorm() < reach * reach) near[i].push_back(f);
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
    for (std::size_t w = 0; w < wall_motion.size(); ++w) {
      listed_displacement[w] = wall_motion[w].displacement(time);
    }
  }

  /// Contacts and integration of one step. The particles are split into contiguous parts, a run of
  /// kPartsPerThread a thread of shrinking size (plan_parts), handed out by a PartQueue. A pair whose spheres
  /// lie in one part is evaluated by that part's thread, which adds the contact to both spheres (no per-pair
  /// results kept beyond a batch of contacts). A boundary pair, between two parts, is evaluated first and
  /// kept, so that afterwards each thread writes only its own particles: no atomics, no locks. Each sphere's
  /// force and moment are summed in one order whatever the parts (see part_pair_forces), so results are
  /// bitwise the same for any thread count. Boundary pairs are few when neighbours are near in index
  /// (particles stored in space order); any order gives the same result.
  void contacts_and_integration() {
    const std::size_t n = count();
    const int team = n >= kParallelThreshold ? omp_get_max_threads() : 1;
    const std::size_t per_thread = team == 1 ? 1 : kPartsPerThread;
    const std::size_t parts = static_cast<std::size_t>(team) * per_thread;
    if (part_bound.size() != parts + 1) plan_parts(static_cast<std::size_t>(team), per_thread);
    boundary_queue.reset(static_cast<std::size_t>(team), parts);
    part_queue.reset(static_cast<std::size_t>(team), parts);
    if (thread_scratch.size() < static_cast<std::size_t>(team)) {
      thread_scratch.resize(static_cast<std::size_t>(team));
    }
    if (!near_current) {
      // The parts select their near pairs at the start of their walk, all with this near skin.
      const double skin = grid.skin();
      near_skin =
          std::clamp(2.0 * kNearSelectionSteps * last_move, kNearSkinLeast * skin, kNearSkinMost * skin);
      ++stage_times.near_selections;
    }
    const auto start = Clock::now();
    double wall_seconds = 0.0, integration_seconds = 0.0;  // as the first thread spent them
    unsigned status = 0;
    double largest_move2 = 0.0;  // the square of the farthest any sphere moved in this step
#pragma omp parallel num_threads(team) reduction(| : status) reduction(max : largest_move2)
    {
      const auto thread = static_cast<std::size_t>(omp_get_thread_num());
      ThreadScratch& scratch = thread_scratch[thread];
      std::size_t p = 0;
      while (boundary_queue.next(thread, p)) boundary_contacts(p, scratch);
#pragma omp barrier
      while (part_queue.next(thread, p)) {
        const auto walls_start = Clock::now();
        part_walls(p, scratch);
        const auto walls_end = Clock::now();
        part_pair_forces(p, scratch);
        const auto integration_start = Clock::now();
        status |= integrate(part_bound[p], part_bound[p + 1], largest_move2);
        if (thread == 0) {
          wall_seconds += std::chrono::duration<double>(walls_end - walls_start).count();
          integration_seconds += seconds_since(integration_start);
        }
      }
    }
    stage_times.wall_contacts += wall_seconds;
    stage_times.integration += integration_seconds;
    stage_times.ball_contacts += seconds_since(start) - wall_seconds - integration_seconds;
    // The near pairs were selected at this step's start if they were not current: they hold for the next
    // step while no sphere can have moved half of near_skin since (the margin covers the rounding of the
    // positions and of the sum).
    last_move = std::sqrt(largest_move2);
    if (!near_current) near_drift = 0.0;
    near_drift += last_move;
    near_current = near_drift < 0.5 * near_skin * (1.0 - 1.0e-6);
    lists_outdated = (status & kMovedBeyondSkin) != 0;
    if (status & kEscaped) handle_escapes();
  }

  /// Gathers the contact of pair k (owner i, partner j), whose spheres overlap: `d` = xj - xi, `distance2`
  /// = |d|^2. A pair that did not touch at the last step has an empty history (a contact that ends
  /// clears it), which is not read from memory.
  void gather_contact(ThreadScratch& scratch, std::size_t i, std::size_t j, std::size_t k, const Vec3& d,
                      double distance2) const {
    scratch.batch.add(static_cast<std::int32_t>(k), d, distance2, radius[i], radius[j], mass[i], mass[j],
                      velocity[i], velocity[j], spin[i], spin[j], *rules.ball(group[i], group[j]),
                      pair_touching[k] ? pair_history[k] : contact::History{});
  }

  /// Evaluates the gathered contacts and advances their pairs' histories.
  void evaluate_gathered(ThreadScratch& scratch) {
    contact::BallContactBatch& batch = scratch.batch;
    batch.evaluate(dt);
    for (std::size_t s = 0; s < batch.size; ++s) {
      const auto k = static_cast<std::size_t>(batch.pair[s]);
      pair_history[k] = batch.history(s);
      pair_touching[k] = 1;
    }
  }

  /// A contact that ends loses the energy left in its shear and rolling springs (PFC drops the contact);
  /// returns that energy.
  double release_pair(std::size_t i, std::size_t j, std::size_t k) {
    const double energy = contact::strain_energy(ball_law(i, j), 0.0, pair_history[k]);
    pair_history[k] = {};
    pair_touching[k] = 0;
    return energy;
  }

  /// The contacts of part p's boundary pairs, kept for the parts of both spheres.
  void boundary_contacts(std::size_t p, ThreadScratch& scratch) {
    contact::BallContactBatch& batch = scratch.batch;
    const auto keep_gathered = [&] {
      evaluate_gathered(scratch);
      for (std::size_t s = 0; s < batch.size; ++s) {
        PairContact& c = boundary_contact[static_cast<std::size_t>(
            boundary_slot[static_cast<std::size_t>(batch.pair[s])])];
        c.force = batch.force_on_i(s);
        c.moment_owner = batch.moment_on_i(s);
        c.moment_partner = batch.moment_on_j(s);
        c.dissipated = batch.dissipation(s);
      }
      batch.size = 0;
    };
    const std::size_t end = part_boundary_begin[p + 1];
    for (std::size_t slot = part_boundary_begin[p]; slot < end; ++slot) {
      if (slot + kPrefetchAhead < end) {  // both spheres are far in memory from the pairs before
        const auto ahead = static_cast<std::size_t>(boundary_pair[slot + kPrefetchAhead]);
        __builtin_prefetch(&position[static_cast<std::size_t>(pairs.owner[ahead])]);
        __builtin_prefetch(&position[static_cast<std::size_t>(pairs.partner[ahead])]);
        __builtin_prefetch(&pair_touching[ahead]);
      }
      const auto k = static_cast<std::size_t>(boundary_pair[slot]);
      const auto i = static_cast<std::size_t>(pairs.owner[k]);
      const auto j = static_cast<std::size_t>(pairs.partner[k]);
      const Vec3 d = position[j] - position[i];
      const double reach = radius[i] + radius[j];
      const double distance2 = d.squaredNorm();
      if (distance2 < reach * reach) {
        boundary_state[slot] = BoundaryState::touching;
        gather_contact(scratch, i, j, k, d, distance2);
        if (batch.full()) keep_gathered();
      } else if (pair_touching[k]) {
        boundary_state[slot] = BoundaryState::released;
        boundary_contact[slot].dissipated.friction = release_pair(i, j, k);
      } else {
        boundary_state[slot] = BoundaryState::apart;
      }
    }
    keep_gathered();
  }

  /// Adds a touching contact to its owner i: force and moment to i's sums so far (f, t), and the energy it
  /// dissipated.
  void book_contact(std::size_t i, const Vec3& force_on_i, const Vec3& moment_on_i,
                    const contact::Dissipation& d, Vec3& f, Vec3& t) {
    f += force_on_i;
    t += moment_on_i;
    dissipated[i].damping += d.damping;
    dissipated[i].rolling += d.rolling;
    dissipated[i].friction += d.friction;
  }

  /// Adds the contact of boundary slot `slot`, a pair owned by i, to i: force, moment and dissipated energy,
  /// or the spring energy of a contact that ended. A pair apart adds nothing, as in place, where it adds
  /// nothing either.
  void book_on_owner(std::size_t i, std::size_t slot, Vec3& f, Vec3& t) {
    const PairContact& c = boundary_contact[slot];
    switch (boundary_state[slot]) {
      case BoundaryState::touching:
        book_contact(i, c.force, c.moment_owner, c.dissipated, f, t);
        break;
      case BoundaryState::released:
        dissipated[i].friction += c.dissipated.friction;
        break;
      case BoundaryState::apart:
        break;
    }
  }

  /// Selects, of part p's listed pairs, those a step must scan until some sphere has moved half of near_skin
  /// from here: its boundary pairs (booked in the walk), the pairs that touched at the last step (a contact
  /// that ends is booked as well) and those closer than ri + rj + near_skin. Every other listed pair keeps
  /// its spheres apart until then, and adds nothing to any sum, so the scan of the selection books exactly
  /// what the scan of the whole list would, in the same order: the results keep their bits. On the
  /// full-scale runs (4 mm skin) a selection held 43% of the listed pairs and lasted 9 steps in the fine
  /// flow at its fastest, 57% and 15 steps in the coarse fill as it settled (bench/README.md, "Neighbour
  /// search").
  void select_near_pairs(std::size_t p) {
    const std::size_t first = part_bound[p];
    const std::size_t last = part_bound[p + 1];
    const Vec3* const positions = position.data();
    const double* const radii = radius.data();
    const std::int32_t* const partners = pairs.partner.data();
    const std::int32_t* const owners = pairs.owner.data();
    const std::uint8_t* const touching = pair_touching.data();
    NearPair* const near = near_pair.data();
    const auto pairs_end = static_cast<std::size_t>(pairs.offset[last]);
    auto kept = static_cast<std::size_t>(pairs.offset[first]);
    // Written whether kept or not, the end moved by the outcome: no branch on a coin toss.
    for (auto k = static_cast<std::size_t>(pairs.offset[first]); k < pairs_end; ++k) {
      const auto i = static_cast<std::size_t>(owners[k]);
      const auto j = static_cast<std::size_t>(partners[k]);
      const double reach = radii[i] + radii[j] + near_skin;
      const bool keep =
          j >= last || touching[k] != 0 || (positions[j] - positions[i]).squaredNorm() < reach * reach;
      near[kept] = {static_cast<std::int32_t>(k), static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)};
      kept += static_cast<std::size_t>(keep);
    }
    near_end[p] = kept;
  }

  /// Checks part p's near pairs the slow way (Engine::set_validation): ascending, in the part's range of the
  /// list, and holding every boundary pair, every pair that touched at the last step and every pair whose
  /// spheres overlap now.
  void validate_near_pairs(std::size_t p) const {
    const std::size_t first = part_bound[p];
    const std::size_t last = part_bound[p + 1];
    auto n = static_cast<std::size_t>(pairs.offset[first]);
    for (auto k = static_cast<std::size_t>(pairs.offset[first]);
         k < static_cast<std::size_t>(pairs.offset[last]); ++k) {
      const bool listed = n < near_end[p] && static_cast<std::size_t>(near_pair[n].pair) == k;
      if (listed) ++n;
      const auto i = static_cast<std::size_t>(pairs.owner[k]);
      const auto j = static_cast<std::size_t>(pairs.partner[k]);
      const double reach = radius[i] + radius[j];
      const bool needed =
          j >= last || pair_touching[k] != 0 || (position[j] - position[i]).squaredNorm() < reach * reach;
      if (needed && !listed)
        invalid(fmt::format("part {}: pair {} of particles {} and {} is not among the near pairs", p, k,
                            id[i], id[j]));
    }
    if (n != near_end[p]) invalid(fmt::format("part {}: the near pairs are not ascending", p));
  }

  /// The ball-ball forces on part p's spheres, after gravity and walls. A sphere's sum runs in the order a
  /// serial loop over owners that adds each contact to both spheres gives: the pairs it is partner of
  /// (ascending owner: first the boundary pairs of earlier parts, whose owners are the lowest), then the
  /// pairs it owns (ascending partner), so the parts decide nothing.
  ///
  /// The part's near pairs (select_near_pairs) are taken a stretch at a time: a scan lists, in the pairs'
  /// order and without a branch on the overlap test, the pairs that matter (touching, just ended, boundary)
  /// until a batch of touching contacts is full; the batch is evaluated together; then the listed pairs are
  /// booked in their order, so the batch changes no sum's order, and the pairs that stay apart cost nothing
  /// after the scan.
  void part_pair_forces(std::size_t p, ThreadScratch& scratch) {
    const std::size_t first = part_bound[p];
    const std::size_t last = part_bound[p + 1];
    // The arrays' addresses in locals, as in integrate: the stores of a contact cannot move them.
    const Vec3* const positions = position.data();
    const Vec3* const velocities = velocity.data();
    const Vec3* const spins = spin.data();
    const double* const radii = radius.data();
    Vec3* const forces = force.data();
    Vec3* const torques = torque.data();
    const std::int32_t* const offsets = pairs.offset.data();
    const std::int32_t* const partners = pairs.partner.data();
    const std::uint8_t* const touching = pair_touching.data();
    const contact::History* const histories = pair_history.data();
    const PairContact* const kept = boundary_contact.data();
    for (std::size_t e = part_incoming_begin[p]; e < part_incoming_begin[p + 1]; ++e) {
      const auto j = static_cast<std::size_t>(incoming[e].partner);
      const auto slot = static_cast<std::size_t>(incoming[e].slot);
      if (boundary_state[slot] != BoundaryState::touching) continue;
      const PairContact& c = kept[slot];
      forces[j] -= c.force;
      torques[j] += c.moment_partner;
    }

    contact::BallContactBatch& batch = scratch.batch;
    if (first == last) return;
    if (!near_current) select_near_pairs(p);
    if (validate) validate_near_pairs(p);
    PairEvents& events = scratch.events;
    // Scanning: the next of the part's near pairs. Booking: the row, its sums so far, the next boundary slot.
    const NearPair* const near = near_pair.data();
    auto scanned = static_cast<std::size_t>(offsets[first]);
    const std::size_t near_last = near_end[p];
    std::size_t row = first;
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    std::size_t slot = part_boundary_begin[p];
    while (scanned < near_last) {
      // Every pair up to a full batch (or a full event list) becomes an event or nothing, without a branch
      // on whether its spheres overlap: a touching contact, a contact that ended, or a boundary pair
      // (whose contact is kept). Which one a pair is, is a coin toss the processor cannot predict.
      std::size_t count = 0, contacts = 0;
      for (; scanned < near_last && contacts < contact::BallContactBatch::kCapacity &&
             count < PairEvents::kCapacity;
           ++scanned) {
        const NearPair& pair = near[scanned];
        const auto k = static_cast<std::size_t>(pair.pair);
        const auto i = static_cast<std::size_t>(pair.owner);
        const auto j = static_cast<std::size_t>(pair.partner);
        if (scanned + kPrefetchAhead < near_last) {
          const NearPair& ahead = near[scanned + kPrefetchAhead];
          const auto j_ahead = static_cast<std::size_t>(ahead.partner);
          const auto k_ahead = static_cast<std::size_t>(ahead.pair);
          __builtin_prefetch(&positions[j_ahead]);
          // Only a pair that touched at the last step is likely to need velocities, spins and history.
          if (touching[k_ahead]) {
            __builtin_prefetch(&velocities[j_ahead]);
            __builtin_prefetch(&spins[j_ahead]);
            __builtin_prefetch(&histories[k_ahead]);
          }
        }
        const Vec3 d = positions[j] - positions[i];
        const double reach = radii[i] + radii[j];
        const double distance2 = d.squaredNorm();
        const bool boundary = j >= last;
        const bool overlaps = !boundary && distance2 < reach * reach;
        const bool ended = !boundary && !overlaps && touching[k] != 0;
        events.pair[count] = static_cast<std::int32_t>(k);
        events.row[count] = static_cast<std::int32_t>(i);
        events.kind[count] = static_cast<std::uint8_t>(
            overlaps ? PairEvents::contact : (boundary ? PairEvents::boundary : PairEvents::ended));
        events.offset[contacts] = d;
        events.offset2[contacts] = distance2;
        count += static_cast<std::size_t>(boundary || overlaps || ended);
        contacts += static_cast<std::size_t>(overlaps);
      }

      batch.size = 0;
      for (std::size_t e = 0; e < count; ++e) {
        const auto k = static_cast<std::size_t>(events.pair[e]);
        const auto i = static_cast<std::size_t>(events.row[e]);
        if (events.kind[e] == PairEvents::contact) {
          gather_contact(scratch, i, static_cast<std::size_t>(partners[k]), k, events.offset[batch.size],
                         events.offset2[batch.size]);
        } else if (events.kind[e] == PairEvents::ended) {
          events.energy[e] = release_pair(i, static_cast<std::size_t>(partners[k]), k);
        }
      }
      evaluate_gathered(scratch);

      // Booking, in the pairs' order: each row's sums close when the walk passes the row.
      std::size_t s = 0;
      for (std::size_t e = 0; e < count; ++e) {
        const auto event_row = static_cast<std::size_t>(events.row[e]);
        while (row < event_row) {
          forces[row] += f;
          torques[row] += t;
          f.setZero();
          t.setZero();
          ++row;
        }
        switch (events.kind[e]) {
          case PairEvents::contact: {
            const Vec3 force_on_i = batch.force_on_i(s);
            const auto j = static_cast<std::size_t>(partners[static_cast<std::size_t>(events.pair[e])]);
            book_contact(row, force_on_i, batch.moment_on_i(s), batch.dissipation(s), f, t);
            forces[j] -= force_on_i;
            torques[j] += batch.moment_on_j(s);
            ++s;
            break;
          }
          case PairEvents::boundary:
            book_on_owner(row, slot++, f, t);
            break;
          case PairEvents::ended:
            dissipated[row].friction += events.energy[e];
            break;
        }
      }
    }
    batch.size = 0;  // left empty, as boundary_contacts expects it
    for (; row < last; ++row) {
      forces[row] += f;
      torques[row] += t;
      f.setZero();
      t.setZero();
    }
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
    const contact::Stiffness stiffness =
        contact::ball_facet_stiffness(radius[i], params.modulus, params.stiffness_ratio);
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
      // A sphere farther from the facet's plane than its radius cannot touch it: one dot product instead
      // of the closest-point walk. The margin (1e-9 r, far above rounding) keeps every decision the walk
      // makes.
      const double plane_distance = facets[f].unit_normal.dot(xi - facets[f].a);
      if (std::abs(plane_distance) > ri * (1.0 + 1.0e-9)) continue;
      const ClosestPoint cp = closest_point(facets[f], xi);
      if ((cp.point - xi).squaredNorm() < ri * ri) {
        touches.push_back(
            {static_cast<std::int32_t>(c - begin), static_cast<std::int32_t>(f), cp.point, cp.feature});
      }
    }
    choose_contacts(touches, xi, ri);
  }

  /// Sets the force and moment of part p's spheres to gravity and their wall contacts. The touching
  /// contacts of a stretch of spheres go into the wall batch, whose law runs for all of them at once; each
  /// sphere's contacts are then booked in the order of finding them, the springs' energy of its contacts
  /// that ended after them: the order, and so the bits, of one contact at a time.
  void part_walls(std::size_t p, ThreadScratch& scratch) {
    contact::WallContactBatch& batch = scratch.wall_batch;
    std::vector<WallEvent>& events = scratch.wall_events;
    std::vector<FacetTouch>& touches = scratch.touches;
    std::vector<std::uint8_t>& chosen = scratch.chosen;
    for (std::size_t i = part_bound[p]; i < part_bound[p + 1]; ++i) {
      force[i] = mass[i] * gravity;
      torque[i].setZero();
      const auto begin = static_cast<std::size_t>(candidate_offset[i]);
      const auto end = static_cast<std::size_t>(candidate_offset[i + 1]);
      if (begin == end) continue;
      const Vec3 xi = position[i];
      find_wall_contacts(i, touches);
      chosen.assign(end - begin, 0);
      for (const FacetTouch& t : touches) chosen[static_cast<std::size_t>(t.candidate)] = 1;
      for (const FacetTouch& t : touches) {
        const std::size_t c = begin + static_cast<std::size_t>(t.candidate);
        const Facet& facet = facets[static_cast<std::size_t>(t.facet)];
        WallContactState& state = candidate_state[c];
        const Vec3 arm = t.point - xi;
        if (!state.touching) {
          const double distance = arm.norm();
          inherit_history(begin, end, chosen,
                          distance > 0.0 ? Vec3(arm / distance) : Vec3(-facet.unit_normal), state);
        }
        if (batch.full()) book_walls(scratch);
        batch.add(arm, radius[i], mass[i], velocity[i], spin[i],
                  facet_velocity[static_cast<std::size_t>(t.facet)], facet.unit_normal,
                  *rules.facet(group[i], facet.group), state.history);
        events.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(c), 0.0});
      }
      for (std::size_t c = begin; c < end; ++c) {
        WallContactState& state = candidate_state[c];
        if (state.touching && !chosen[c - begin]) {
          const contact::ContactLaw law = facet_law(i, facets[static_cast<std::size_t>(candidate_facet[c])]);
          events.push_back(
              {static_cast<std::int32_t>(i), -1, contact::strain_energy(law, 0.0, state.history)});
          state = {};
        }
      }
    }
    book_walls(scratch);
  }

  /// Evaluates the wall batch and books the events gathered with it (see part_walls).
  void book_walls(ThreadScratch& scratch) {
    contact::WallContactBatch& batch = scratch.wall_batch;
    batch.evaluate(dt);
    std::size_t s = 0;
    for (const WallEvent& e : scratch.wall_events) {
      const auto i = static_cast<std::size_t>(e.sphere);
      contact::Dissipation& lost = dissipated[i];
      if (e.candidate < 0) {
        lost.friction += e.energy;
        continue;
      }
      const auto c = static_cast<std::size_t>(e.candidate);
      WallContactState& state = candidate_state[c];
      state.history = batch.history(s);
      state.touching = true;
      state.normal = batch.normal_of(s);
      const Vec3 f = batch.force_on_i(s);
      if (batch.facet_moves(s)) wall_work[i] += f.dot(batch.facet_velocity_of(s)) * dt;
      force[i] += f;
      torque[i] += batch.moment_on_i(s);
      // contact::evaluate's order of sums.
      lost.damping += batch.normal_dashpot_work[s];
      lost.friction += batch.slip[s];
      lost.damping += batch.shear_dashpot_work[s];
      lost.rolling += batch.rolling_slip[s];
      ++s;
    }
    batch.size = 0;
    scratch.wall_events.clear();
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

  /// Central differences (PFC): velocities at half steps from this step's forces, then positions, for
  /// particles [first, last). Returns kEscaped when one became non-finite or left the domain, and
  /// kMovedBeyondSkin when one moved far enough since the last neighbour build to need the next; raises
  /// `largest_move2` to the square of the farthest one of them moved.
  unsigned integrate(std::size_t first, std::size_t last, double& largest_move2) {
    const double alpha = local_damping;
    // The arrays' addresses in locals: a store through them cannot move an array, so the addresses stay in
    // registers (through the members they were loaded again after every store), and each particle's state
    // is read once and written once.
    Vec3* const velocities = velocity.data();
    Vec3* const spins = spin.data();
    Vec3* const positions = position.data();
    const Vec3* const forces = force.data();
    const Vec3* const torques = torque.data();
    const double* const inverse_masses = inv_mass.data();
    const double* const inverse_inertias = inv_inertia.data();
    double* const local_dissipation = dissipated_local.data();
    const Vec3 lower = domain.lower, upper = domain.upper;
    unsigned status = 0;
    for (std::size_t i = first; i < last; ++i) {
      Vec3 f = forces[i];
      Vec3 t = torques[i];
      Vec3 v = velocities[i];
      Vec3 w = spins[i];
      if (alpha > 0.0) {
        // PFC local damping: each component of the unbalanced force and moment is reduced by alpha times
        // its magnitude, against the velocity (PFC 5.0, "Local Damping").
        double dissipated_here = local_dissipation[i];
        for (int c = 0; c < 3; ++c) {
          const double fd = alpha * std::abs(f[c]) * sign_of(v[c]);
          const double td = alpha * std::abs(t[c]) * sign_of(w[c]);
          dissipated_here += (fd * v[c] + td * w[c]) * dt;
          f[c] -= fd;
          t[c] -= td;
        }
        local_dissipation[i] = dissipated_here;
      }
      v += f * (inverse_masses[i] * dt);
      w += t * (inverse_inertias[i] * dt);
      const Vec3 move = v * dt;
      const Vec3 x = positions[i] + move;
      largest_move2 = std::max(largest_move2, move.squaredNorm());
      velocities[i] = v;
      spins[i] = w;
      positions[i] = x;
      if (!x.allFinite() || !v.allFinite() || (x.array() < lower.array()).any() ||
          (x.array() > upper.array()).any()) {
        if (!lost_flag[i]) status |= kEscaped;
      }
      if (grid.moved_beyond_skin(i, x)) status |= kMovedBeyondSkin;
    }
    return status;
  }

  /// After a step in which a particle became non-finite or left the domain: a non-finite one is a blow-up
  /// (RunError); one outside the domain stops the run too, or is deleted (Domain::lost). Particles are
  /// visited in the stored order, which is the same for any thread count.
  void handle_escapes() {
    for (std::size_t i = 0; i < count(); ++i) {
      const Vec3& x = position[i];
      if (lost_flag[i]) continue;
      if (!x.allFinite() || !velocity[i].allFinite()) {
        throw RunError(
            fmt::format("particle {} (r = {:.3g} mm) has a non-finite position or velocity at t = {:.6g} s "
                        "(step {}): the time step is probably too large for the contact stiffness",
                        id[i], radius[i] * 1e3, time + dt, steps + 1));
      }
      if ((x.array() < domain.lower.array()).any() || (x.array() > domain.upper.array()).any()) {
        if (domain.lost == LostParticles::delete_) {
          delete_lost(i);
          continue;
        }
        throw RunError(fmt::format(
            "particle {} (r = {:.3g} mm) left the domain at t = {:.6g} s (step {}), at ({:.4g}, {:.4g}, "
            "{:.4g}) "
            "m moving at {:.3g} m/s: a wall is probably missing or too thin for the speed, or the domain is "
            "too "
            "small (or set the domain's lost = \"delete\")",
            id[i], radius[i] * 1e3, time + dt, steps + 1, x.x(), x.y(), x.z(), velocity[i].norm()));
      }
    }
  }

  /// Takes particle i out of the run: recorded as it left (this step's time, position and velocity), its
  /// energy booked as removed, then parked at rest outside the domain, each at a place of its own far
  /// enough from the others that nothing touches it, with inverse mass 0 so that gravity does not move it.
  void delete_lost(std::size_t i) {
    const double energy = 0.5 * mass[i] * velocity[i].squaredNorm() +
                          0.5 / inv_inertia[i] * spin[i].squaredNorm() - mass[i] * gravity.dot(position[i]);
    lost.push_back({id[i], time + dt, mass[i], radius[i], position[i], velocity[i], energy});
    removed_with_particles += energy;
    lost_flag[i] = 1;
    inv_mass[i] = 0.0;
    velocity[i] = Vec3::Zero();
    spin[i] = Vec3::Zero();
    position[i] = park_place(lost.size() - 1);
    lists_outdated = true;  // it moved beyond the skin; its pairs and wall candidates go at the next build
  }

  /// The parking place of the k-th deleted particle: below the domain's lower corner, in a row along -x.
  Vec3 park_place(std::size_t k) const {
    return domain.lower - Vec3(1.0 + park_spacing * static_cast<double>(k), 1.0, 1.0);
  }

  /// Puts the facets of moving walls where their motion has them at the current time, with their velocity,
  /// and lists the wall candidates again once a wall has moved half the skin since they were listed.
  void place_moving_walls() {
    bool relist = false;
    for (std::size_t f = 0; f < facets.size(); ++f) {
      const WallMotion& motion = wall_motion[static_cast<std::size_t>(facets[f].wall)];
      if (motion.moves()) place_facet(f, motion);
    }
    for (std::size_t w = 0; w < wall_motion.size(); ++w) {
      if (!wall_motion[w].moves()) continue;
      const double moved = (wall_motion[w].displacement(time) - listed_displacement[w]).norm();
      if (moved > 0.5 * grid.skin()) relist = true;
    }
    if (relist && !candidate_offset.empty()) rebuild_wall_candidates();
  }

  /// Puts facet `f` where `motion` has it at the current time, with its velocity.
  void place_facet(std::size_t f, const WallMotion& motion) {
    const Vec3 d = motion.displacement(time);
    facets[f].a = facet_base[f].a + d;
    facets[f].b = facet_base[f].b + d;
    facets[f].c = facet_base[f].c + d;
    facet_velocity[f] = motion.velocity_at(time);
  }

  /// The facet grid for the walls' facets, each registered over the whole path of its motion.
  void make_facet_grid() {
    double largest = 0.0;
    for (double r : radius) largest = std::max(largest, r);
    std::vector<Vec3> sweep(facets.size(), Vec3::Zero());
    for (std::size_t f = 0; f < facets.size(); ++f) {
      const WallMotion& motion = wall_motion[static_cast<std::size_t>(facets[f].wall)];
      if (motion.moves()) sweep[f] = motion.velocity * (motion.end - motion.start);
    }
    std::vector<Facet> at_start = facets;
    for (std::size_t f = 0; f < facets.size(); ++f) {
      at_start[f].a = facet_base[f].a;
      at_start[f].b = facet_base[f].b;
      at_start[f].c = facet_base[f].c;
    }
    facet_grid = std::make_unique<FacetGrid>(at_start, largest + grid.skin(), sweep);
  }

  void remove_walls_due() {
    for (std::size_t f = 0; f < facets.size(); ++f) {
      if (facet_removed[f] || time < facets[f].removal_time) continue;
      facet_removed[f] = 1;
      for (std::size_t i = 0; i < count(); ++i) {
        for (auto c = static_cast<std::size_t>(candidate_offset[i]);
             c < static_cast<std::size_t>(candidate_offset[i + 1]); ++c) {
          if (static_cast<std::size_t>(candidate_facet[c]) != f || !candidate_state[c].touching) continue;
          const ClosestPoint cp = closest_point(facets[f], position[i]);
          const double overlap = std::max(0.0, radius[i] - (cp.point - position[i]).norm());
          removed_with_walls +=
              contact::strain_energy(facet_law(i, facets[f]), overlap, candidate_state[c].history);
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
      throw RunError(
          fmt::format("the total energy grew by {:.3g} J with no source (peak kinetic {:.3g} J, dissipated "
                      "{:.3g} J) at t = {:.6g} s; "
                      "fastest particle {} (r = {:.3g} mm, {:.3g} m/s): the time step is probably too large, "
                      "lower time_step or "
                      "safety_factor",
                      growth, peak_kinetic, e.dissipated(), time, id[worst], radius[worst] * 1e3,
                      velocity[worst].norm()));
    }
  }

  /// Calls `ball(i, j, pair, overlap)` for every listed pair of spheres that overlap and `facet(i, touch,
  /// overlap)` for every facet a sphere touches, at the current positions, sphere by sphere in index order.
  template <class Ball, class FacetFn>
  void for_each_overlap(Ball&& ball, FacetFn&& facet) const {
    std::vector<FacetTouch> touches;
    for (std::size_t i = 0; i < count(); ++i) {
      for (auto k = static_cast<std::size_t>(pairs.offset[i]);
           k < static_cast<std::size_t>(pairs.offset[i + 1]); ++k) {
        const auto j = static_cast<std::size_t>(pairs.partner[k]);
        const double overlap = radius[i] + radius[j] - (position[j] - position[i]).norm();
        if (overlap > 0.0) ball(i, j, k, overlap);
      }
      find_wall_contacts(i, touches);
      for (const FacetTouch& t : touches) facet(i, t, radius[i] - (t.point - position[i]).norm());
    }
  }

  /// The budget at the current positions (the contacts as the next force evaluation will see them).
  EnergyBudget budget() const {
    EnergyBudget e;
    for (std::size_t i = 0; i < count(); ++i) {
      e.kinetic_translational += 0.5 * mass[i] * velocity[i].squaredNorm();
      e.kinetic_rotational += 0.5 / inv_inertia[i] * spin[i].squaredNorm();
      if (!lost_flag[i]) e.potential -= mass[i] * gravity.dot(position[i]);
      e.dissipated_damping += dissipated[i].damping;
      e.dissipated_friction += dissipated[i].friction;
      e.dissipated_rolling += dissipated[i].rolling;
      e.dissipated_local += dissipated_local[i];
      e.wall_work += wall_work[i];
    }
    for_each_overlap(
        [&](std::size_t i, std::size_t j, std::size_t k, double overlap) {
          e.strain += contact::strain_energy(ball_law(i, j), overlap, pair_history[k]);
        },
        [&](std::size_t i, const FacetTouch& t, double overlap) {
          const Facet& f = facets[static_cast<std::size_t>(t.facet)];
          const auto c = static_cast<std::size_t>(candidate_offset[i] + t.candidate);
          e.strain += contact::strain_energy(facet_law(i, f), overlap, candidate_state[c].history);
        });
    e.removed_with_walls = removed_with_walls;
    e.removed_with_particles = removed_with_particles;
    return e;
  }

  double largest_relative_overlap() const {
    double largest = 0.0;
    for_each_overlap(
        [&](std::size_t i, std::size_t j, std::size_t, double overlap) {
          largest = std::max(largest, overlap / std::min(radius[i], radius[j]));
        },
        [&](std::size_t i, const FacetTouch&, double overlap) {
          largest = std::max(largest, overlap / radius[i]);
        });
    return largest;
  }

  void step() {
    remove_walls_due();
    place_moving_walls();
    if (steps > 0 && steps % kSpaceSortInterval == 0) {
      sort_in_space();
    } else if (lists_outdated) {
      rebuild();
    }
    contacts_and_integration();
    ++state_version;
    time = static_cast<double>(steps + 1) * dt;
    ++steps;
    if (steps % kEnergyCheckInterval == 0) check_energy();
  }
};

namespace {

/// A wall's motion must end: the facet grid registers each facet along its whole path.
void require_end(const WallMotion& motion, const std::string& wall) {
  if (motion.moves() && !std::isfinite(motion.end)) {
    throw InputError(fmt::format("{} moves without end: expected a finite end time of its motion", wall));
  }
}

}  // namespace

Engine::Engine(const Scene& scene) : impl_(std::make_unique<Impl>(scene)) {
  Impl& m = *impl_;
  m.rules.assign(scene, scene.contacts);
  check_rules_cover_scene(scene);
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
  m.id.resize(n);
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
    m.id[i] = static_cast<std::int32_t>(i);
  }

  m.wall_work.assign(n, 0.0);
  m.lost_flag.assign(n, 0);
  if (n > 0) m.park_spacing = 2.0 * *std::max_element(m.radius.begin(), m.radius.end()) + 1.0;
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const WallMotion& motion = scene.walls[w].motion;
    require_end(motion, fmt::format("{}: wall '{}'", scene.source_path, scene.walls[w].name));
    m.wall_motion.push_back(motion);
    for (const Triangle& t : scene.walls[w].triangles) {
      m.facets.push_back(
          make_facet(t, scene.walls[w].facet_group, static_cast<int>(w), scene.walls[w].removal_time));
      m.facet_base.push_back(t);
    }
  }
  m.listed_displacement.assign(m.wall_motion.size(), Vec3::Zero());
  m.facet_velocity.assign(m.facets.size(), Vec3::Zero());
  m.facet_removed.assign(m.facets.size(), 0);
  m.sort_cell = 2.0 * (n > 0 ? *std::min_element(m.radius.begin(), m.radius.end()) : 0.0);
  m.make_facet_grid();
  m.place_moving_walls();
  m.sort_in_space();  // builds the lists
  m.initial_total = m.budget().total();
}

Engine::~Engine() = default;

void Engine::step() {
  impl_->step();
}

void Engine::advance_to(double time) {
  while (impl_->time + 0.5 * impl_->dt < time) impl_->step();
}

double Engine::time() const {
  return impl_->time;
}
std::int64_t Engine::step_count() const {
  return impl_->steps;
}
double Engine::time_step() const {
  return impl_->dt;
}
std::size_t Engine::particle_count() const {
  return impl_->count();
}

void Engine::set_validation(bool on) {
  impl_->validate = on;
  if (on) {
    impl_->validate_lists();
    if (!impl_->part_bound.empty()) impl_->validate_parts();
  }
}

double Engine::largest_relative_overlap() const {
  return impl_->largest_relative_overlap();
}

std::size_t Engine::contact_count() const {
  std::size_t n = 0;
  for (std::uint8_t t : impl_->pair_touching) n += t;
  for (const WallContactState& s : impl_->candidate_state) n += s.touching ? 1 : 0;
  return n;
}

std::span<const Vec3> Engine::positions() const {
  const Impl& m = *impl_;
  const bool copied = m.scene_position.version != m.state_version;
  const std::span<const Vec3> positions = m.in_scene_order(m.position, m.scene_position, m.state_version);
  if (copied) {
    for (const LostParticle& p : m.lost) m.scene_position.values[static_cast<std::size_t>(p.id)] = p.position;
  }
  return positions;
}
std::span<const Vec3> Engine::velocities() const {
  return impl_->in_scene_order(impl_->velocity, impl_->scene_velocity, impl_->state_version);
}
std::span<const Vec3> Engine::angular_velocities() const {
  return impl_->in_scene_order(impl_->spin, impl_->scene_spin, impl_->state_version);
}
std::span<const double> Engine::radii() const {
  return impl_->in_scene_order(impl_->radius, impl_->scene_radius, impl_->order_version);
}
std::span<const double> Engine::masses() const {
  return impl_->in_scene_order(impl_->mass, impl_->scene_mass, impl_->order_version);
}
EnergyBudget Engine::energy() const {
  return impl_->budget();
}
double Engine::kinetic_energy() const {
  const Impl& m = *impl_;
  double kinetic = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) {
    kinetic +=
        0.5 * m.mass[i] * m.velocity[i].squaredNorm() + 0.5 / m.inv_inertia[i] * m.spin[i].squaredNorm();
  }
  return kinetic;
}

double Engine::mass_beyond_x(double x) const {
  const Impl& m = *impl_;
  double mass = 0.0;
  for (std::size_t i = 0; i < m.count(); ++i) {
    if (m.position[i].x() > x) mass += m.mass[i];
  }
  return mass;
}

void Engine::set_wall_removal_time(std::size_t wall, double time) {
  for (Facet& facet : impl_->facets) {
    if (static_cast<std::size_t>(facet.wall) == wall) facet.removal_time = time;
  }
}

void Engine::set_wall_motion(std::size_t wall, const WallMotion& motion) {
  Impl& m = *impl_;
  require_end(motion, fmt::format("wall {}", wall));
  m.wall_motion.at(wall) = motion;
  for (std::size_t f = 0; f < m.facets.size(); ++f) {
    if (static_cast<std::size_t>(m.facets[f].wall) == wall) m.place_facet(f, motion);
  }
  m.make_facet_grid();
  m.rebuild_wall_candidates();
}

void Engine::restart_clock() {
  Impl& m = *impl_;
  m.time = 0.0;
  m.steps = 0;
  m.dissipated.assign(m.count(), {});
  m.dissipated_local.assign(m.count(), 0.0);
  m.wall_work.assign(m.count(), 0.0);
  m.removed_with_walls = 0.0;
  m.removed_with_particles = 0.0;
  m.peak_kinetic = 0.0;
  m.initial_total = m.budget().total();
}

StageTimes Engine::stage_times() const {
  return impl_->stage_times;
}
std::span<const LostParticle> Engine::lost_particles() const {
  return impl_->lost;
}
void Engine::set_local_damping(double alpha) {
  impl_->local_damping = alpha;
}

Checkpoint Engine::checkpoint() const {
  const Impl& m = *impl_;
  Checkpoint cp;
  cp.time = m.time;
  cp.step = m.steps;
  // Particles in the engine's stored (space) order; particle_order gives each slot's scene index. The order
  // is part of the state: sums run in it.
  cp.integers["particle_order"].assign(m.id.begin(), m.id.end());
  put_vectors(cp.reals["position"], m.position);
  put_vectors(cp.reals["velocity"], m.velocity);
  put_vectors(cp.reals["angular_velocity"], m.spin);
  // Touching contacts only: the pair list itself is rebuilt on restore (forces do not depend on it).
  std::vector<std::int64_t>& pair_ids = cp.integers["pair_ij"];
  std::vector<Vec3> shear, rolling;
  for (std::size_t i = 0; i < m.count(); ++i) {
    for (auto k = static_cast<std::size_t>(m.pairs.offset[i]);
         k < static_cast<std::size_t>(m.pairs.offset[i + 1]); ++k) {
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
    for (auto c = static_cast<std::size_t>(m.candidate_offset[i]);
         c < static_cast<std::size_t>(m.candidate_offset[i + 1]); ++c) {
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
  cp.reals["wall_work"] = m.wall_work;
  cp.reals["scalars"] = {m.local_damping, m.removed_with_walls, m.peak_kinetic, m.initial_total};
  cp.integers["facet_removed"].assign(m.facet_removed.begin(), m.facet_removed.end());
  // Deleted particles: who, and as they left (their parked state is in the arrays above).
  std::vector<std::int64_t>& lost_ids = cp.integers["lost_id"];
  std::vector<double>& lost_state = cp.reals["lost_state"];
  for (const LostParticle& p : m.lost) {
    lost_ids.push_back(p.id);
    lost_state.insert(lost_state.end(), {p.time, p.position.x(), p.position.y(), p.position.z(),
                                         p.velocity.x(), p.velocity.y(), p.velocity.z(), p.energy});
  }
  cp.reals["removed_with_particles"] = {m.removed_with_particles};
  return cp;
}

void Engine::restore(const Checkpoint& cp) {
  Impl& m = *impl_;
  const std::size_t n = m.count();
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
  // The lists are rebuilt for the restored positions; first the particles go into the checkpoint's order.
  m.pairs = {};
  m.pair_history.clear();
  m.pair_touching.clear();
  m.candidate_offset.clear();
  m.candidate_facet.clear();
  m.candidate_state.clear();
  const auto order_entry = cp.integers.find("particle_order");
  if (order_entry != cp.integers.end() && order_entry->second.size() != n) {
    throw InputError(
        fmt::format("checkpoint: array 'particle_order' has {} entries for the scene's {} particles",
                    order_entry->second.size(), n));
  }
  std::vector<std::int32_t> slot_of(n), order(n);
  for (std::size_t k = 0; k < n; ++k)
    slot_of[static_cast<std::size_t>(m.id[k])] = static_cast<std::int32_t>(k);
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    // A checkpoint without the key is in scene order.
    const std::int64_t scene_index =
        order_entry == cp.integers.end() ? static_cast<std::int64_t>(k) : order_entry->second[k];
    if (scene_index < 0 || static_cast<std::size_t>(scene_index) >= n ||
        seen[static_cast<std::size_t>(scene_index)]) {
      throw InputError(
          fmt::format("checkpoint: array 'particle_order' is not an order of the scene's {} particles", n));
    }
    seen[static_cast<std::size_t>(scene_index)] = 1;
    order[k] = slot_of[static_cast<std::size_t>(scene_index)];
  }
  m.apply_order(order);
  get_vectors(cp, "position", m.position, n);
  get_vectors(cp, "velocity", m.velocity, n);
  get_vectors(cp, "angular_velocity", m.spin, n);
  m.time = cp.time;
  m.steps = cp.step;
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

  // Deleted particles (run files written before particles could be deleted have none).
  m.lost.clear();
  m.lost_flag.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) m.inv_mass[i] = 1.0 / m.mass[i];
  m.removed_with_particles = 0.0;
  if (const auto ids = cp.integers.find("lost_id"); ids != cp.integers.end()) {
    const auto& state = reals("lost_state");
    if (state.size() != 8 * ids->second.size())
      throw InputError("checkpoint: array 'lost_state' has the wrong size");
    std::vector<std::int32_t> slot(n);
    for (std::size_t k = 0; k < n; ++k)
      slot[static_cast<std::size_t>(m.id[k])] = static_cast<std::int32_t>(k);
    for (std::size_t p = 0; p < ids->second.size(); ++p) {
      const std::int64_t scene_index = ids->second[p];
      if (scene_index < 0 || static_cast<std::size_t>(scene_index) >= n) {
        throw InputError(
            fmt::format("checkpoint: lost particle {} is not one of the scene's {}", scene_index, n));
      }
      const auto i = static_cast<std::size_t>(slot[static_cast<std::size_t>(scene_index)]);
      const double* s = &state[8 * p];
      m.lost.push_back({static_cast<std::int32_t>(scene_index), s[0], m.mass[i], m.radius[i],
                        Vec3(s[1], s[2], s[3]), Vec3(s[4], s[5], s[6]), s[7]});
      m.lost_flag[i] = 1;
      m.inv_mass[i] = 0.0;
    }
    const auto& removed = reals("removed_with_particles");
    if (removed.size() != 1)
      throw InputError("checkpoint: array 'removed_with_particles' has the wrong size");
    m.removed_with_particles = removed[0];
  }

  // Run files written before walls could move have no wall work: zero.
  if (const auto work = cp.reals.find("wall_work"); work != cp.reals.end()) {
    if (work->second.size() != n) throw InputError("checkpoint: array 'wall_work' has the wrong size");
    m.wall_work = work->second;
  } else {
    m.wall_work.assign(n, 0.0);
  }
  m.place_moving_walls();

  // The touching contacts' history goes back into the rebuilt lists.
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
    if (it == end || *it != j)
      throw InputError(fmt::format("checkpoint: contact {}-{} is not within reach", i, j));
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
    if (it == end || *it != f)
      throw InputError(fmt::format("checkpoint: wall contact {}-{} is not within reach", i, f));
    WallContactState& state = m.candidate_state[static_cast<std::size_t>(it - m.candidate_facet.data())];
    state.history = {wall_shear[p], wall_rolling[p]};
    state.normal = wall_normal[p];
    state.touching = true;
  }
  ++m.state_version;
}

std::uint64_t Engine::state_hash() const {
  const Impl& m = *impl_;
  Hasher h;
  const auto x = positions();
  const auto v = velocities();
  const auto w = angular_velocities();
  for (std::size_t i = 0; i < m.count(); ++i) {
    h.vec(x[i]);
    h.vec(v[i]);
    h.vec(w[i]);
  }
  // Touching pairs in the stored order, named by scene index.
  for (std::size_t i = 0; i < m.count(); ++i) {
    for (auto k = static_cast<std::size_t>(m.pairs.offset[i]);
         k < static_cast<std::size_t>(m.pairs.offset[i + 1]); ++k) {
      if (!m.pair_touching[k]) continue;
      const std::int64_t ij[2] = {m.id[i], m.id[static_cast<std::size_t>(m.pairs.partner[k])]};
      h.bytes(ij, sizeof ij);
      h.vec(m.pair_history[k].shear_spring);
      h.vec(m.pair_history[k].rolling_moment);
    }
  }
  return h.value;
}

}  // namespace debrislab::sim
