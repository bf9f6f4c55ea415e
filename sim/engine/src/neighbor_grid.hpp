// Neighbour search for polydisperse spheres: a hierarchical grid producing Verlet pair lists.
//
// A single grid sized by the largest sphere puts hundreds of small spheres in one cell when diameters range
// over 15:1. The hierarchical grid (Ogarko & Luding 2012, "A fast multilevel algorithm for contact detection
// of arbitrarily polydisperse objects", Comput. Phys. Commun. 183, 931-936; MercuryDPM's HGrid) keeps
// several grids instead, from the top down:
//
//   coarsest   cell = c = 2 r_max + skin          the largest cut-off diameter fits exactly
//   next       cell = c / q                        q = level_ratio, 4 by default
//   ...        while the cell still holds the smallest cut-off diameter 2 r_min + skin
//
// Each sphere lives in the finest level whose cell holds its cut-off diameter 2 r + skin. A sphere looks for
// partners in its own level and in every coarser one, in the cells its search box touches (the box reaches
// r + skin + the largest radius of the searched level, so it spans two or three cells a side). Pairs of one
// level are found once (from the cell first in (z, y, x) order, or the earlier slot of one cell); a pair of
// two levels is found by the finer sphere only, so every pair is found exactly once. The result does not
// depend on the levels at all, only the cost does: measured on the peers' b2_44k start state (radii 2-10 mm)
// and on random 4-60 mm beds (bench/neighbor), a ratio of 4 was close to the best everywhere, 2 (the
// classic doubling) cost 15-20% more, and a single grid three times as much where small spheres dominate
// by number.
//
// Cells are found without a table per cell: spheres are radix-sorted by a 64-bit key (level, z, y, x) of
// their cell, so a row of cells (one level, y, z) is one run of the sorted arrays and the cells of a search
// box within a row are one contiguous range. Rows are looked up in an open-addressing table per level.
//
// Build, in stages (each an index range split by OpenMP with a static schedule):
//   1. levels and cell keys of every sphere                                  parallel
//   2. stable radix sort by key                                              parallel, per-thread counts
//      cells and rows from the runs                                          serial
//   3. each thread searches a contiguous range of sorted spheres into its    parallel
//      own buffer
//   4. the found pairs scattered into rows (smaller index owns the pair),    parallel, per-thread counts
//      each row sorted; the reverse index built the same way
// No stage depends on the thread count for its result: the pair set is fixed by the geometry, rows are
// sorted, and the reverse index lists pairs in ascending owner order by construction.
//
// Verlet logic: the list holds every pair closer than r_i + r_j + skin. Until some sphere has moved more
// than skin / 2 since the build, no pair outside the list can touch (each of the two moved at most skin / 2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "debrislab/sim/scene.hpp"

namespace debrislab::sim {

/// Half pair list in compressed-row form: for particle i, partners j > i are partner[offset[i] ..
/// offset[i+1]), ascending. Pair k joins owner[k] and partner[k]. The reverse index lists, for particle j,
/// the pairs where j is the partner: pair indices reverse_pair[reverse_offset[j] .. reverse_offset[j+1]), in
/// ascending owner order, so forces can be summed per particle in a fixed order without atomics.
struct PairList {
  std::vector<std::int32_t> offset;          ///< N + 1 row starts into partner
  std::vector<std::int32_t> partner;         ///< j of each pair, ascending within a row
  std::vector<std::int32_t> owner;           ///< i of each pair (i < j)
  std::vector<std::int32_t> reverse_offset;  ///< N + 1 row starts into reverse_pair
  std::vector<std::int32_t> reverse_pair;    ///< pair indices k with partner[k] == j, ascending owner
  /// Number of pairs.
  std::size_t size() const { return partner.size(); }
  /// Number of particles the list was built for.
  std::size_t particle_count() const { return offset.empty() ? 0 : offset.size() - 1; }
};

/// Hierarchical grid building Verlet pair lists with a skin; keeps its buffers between builds.
class NeighborGrid {
 public:
  /// `skin` [m] > 0: the list reaches this far beyond contact.
  /// `level_ratio`: the cell size ratio of neighbouring levels (a ratio above the size ratio of the spheres
  /// gives a plain grid sized by the largest sphere).
  explicit NeighborGrid(double skin, double level_ratio = 4.0);

  /// All pairs with |xi - xj| < ri + rj + skin, i < j. Deterministic: the same list for any thread count.
  /// Throws InputError for a radius that is not positive, RunError for a position that is not finite.
  void build(std::span<const Vec3> position, std::span<const double> radius, PairList& out);

  /// True when particle i, now at `x`, moved more than skin/2 since the last build (which must hold it).
  bool moved_beyond_skin(std::size_t i, const Vec3& x) const {
    return !((x - build_position_[i]).squaredNorm() <= 0.25 * skin_ * skin_);  // NaN counts as moved
  }

  double skin() const { return skin_; }
  /// Levels of the last build.
  int level_count() const { return static_cast<int>(level_cell_size_.size()); }
  /// Cell size [m] of the finest level of the last build: 1 to level_ratio times 2 r_min + skin (more if
  /// the particles spread too far for the cell key, see plan_levels).
  double finest_cell_size() const { return level_cell_size_.empty() ? 0.0 : level_cell_size_.front(); }

 private:
  struct CellKey {
    std::int32_t x, y, z;
    bool operator==(const CellKey&) const = default;
  };
  /// Open-addressing table (linear probing) from a row of cells (y, z) of one level to its cells.
  struct RowTable {
    struct Slot {
      std::int32_t y, z;
      std::int32_t begin, end;  // cell numbers; begin -1 marks an empty slot
    };
    std::vector<Slot> slot;  // key and value together: one probe, one cache line
    std::uint64_t mask = 0;
    int shift = 64;  // the home slot is the hash's top bits
    void reset(std::size_t expected_rows);
    void insert(std::int32_t y, std::int32_t z, std::int32_t begin, std::int32_t end);
    /// The row's slot, or nullptr when no cell of the row holds a sphere.
    const Slot* find(std::int32_t y, std::int32_t z) const;
  };
  /// One sphere's copy of the search data.
  struct SortedSphere {
    double x, y, z;  // 24 bytes
    double radius;   // 8 bytes
  };

  // Stages of build(); all but plan_levels run inside its parallel region, on every thread.
  void plan_levels(std::span<const Vec3> position, std::span<const double> radius);
  void assign_cells(std::span<const Vec3> position, std::span<const double> radius);
  void radix_sort_keys(std::size_t particle_count);
  void sort_into_cells(std::span<const Vec3> position, std::span<const double> radius);
  void search_pairs(std::size_t particle_count);
  void assemble_rows(std::size_t particle_count, PairList& out);

  double skin_;
  double level_ratio_;
  // Geometry of the last build.
  Vec3 origin_ = Vec3::Zero();            // lower corner of the particles' bounding box
  std::vector<double> level_cell_size_;   // [m], per level
  std::vector<double> level_max_radius_;  // [m], largest radius living in each level
  std::vector<std::size_t> level_particle_count_;
  std::vector<RowTable> level_row_table_;
  // Sort key of a sphere's cell: level, z, y, x from the high bits down.
  int key_shift_y_ = 0, key_shift_z_ = 0, key_shift_level_ = 0;
  // Per particle, then (after the sort) per slot.
  std::vector<std::uint64_t> sort_key_, sort_key_scratch_;
  std::vector<std::int32_t> index_scratch_;
  std::vector<std::size_t> radix_bucket_;  // per thread, per digit value
  // Per cell, in (level, z, y, x) order.
  std::vector<std::int32_t> cell_start_;  // cell_count + 1 starts into the sorted arrays
  std::vector<std::int32_t> cell_x_;      // x of each cell: a row is searched by x
  std::vector<CellKey> cell_key_;
  std::vector<std::int8_t> cell_level_;
  // Per sorted slot.
  // What the search loop reads, in arrays so that two candidates are tested at once (8 bytes each).
  std::vector<double> sorted_x_, sorted_y_, sorted_z_, sorted_radius_;
  std::vector<std::int32_t> sorted_index_;  // original particle index of each slot
  std::vector<std::int32_t> slot_cell_;     // cell number of each slot
  // Found pairs, one buffer per thread: (smaller index, larger index).
  std::vector<std::vector<std::int64_t>> thread_pairs_;
  std::vector<std::vector<std::int32_t>> thread_counts_;
  // Positions at the last build, for moved_beyond_skin.
  std::vector<Vec3> build_position_;
};

/// For each pair of `now`, the index of the same pair in `before`, or -1 (a merge of two sorted lists, O(n)).
/// Both lists must be over the same particle numbering.
std::vector<std::int32_t> match_pairs(const PairList& before, const PairList& now);

/// The same pairs under a new particle numbering: `new_index_of_old[i]` is particle i's new index. Fills
/// `out` (rows sorted, reverse index rebuilt) and returns, for each pair of `out`, its index in `list`, so
/// contact history follows when the engine re-sorts its arrays.
std::vector<std::int32_t> renumber_pairs(const PairList& list, std::span<const std::int32_t> new_index_of_old,
                                         PairList& out);

/// A permutation of the particles along a Morton (Z-order) curve of cells of `cell_size` [m]: element k is
/// the old index of the particle that goes to place k. Ties (one cell) keep ascending index.
std::vector<std::int32_t> space_filling_order(std::span<const Vec3> position, double cell_size);

}  // namespace debrislab::sim
