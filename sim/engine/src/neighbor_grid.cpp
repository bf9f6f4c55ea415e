#include "neighbor_grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include <fmt/format.h>
#include <omp.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "debrislab/sim/error.hpp"

namespace debrislab::sim {
namespace {

// More levels would mean a size ratio above level_ratio^15: no granular scene comes near it, and the
// coarsest levels would hold nearly nothing.
constexpr int max_levels = 16;
// The search reach is widened by this many cells so that rounding in the box and gap tests never drops a
// pair the distance test keeps: it exceeds the rounding of a cell coordinate (below 2^30, see plan_levels).
constexpr double reach_widening_cells = 1.0e-6;
// Spheres a thread takes at once in the pair search.
constexpr std::size_t kSearchChunk = 256;

/// floor() for values well inside the int32 range; std::floor is a library call on baseline x86-64.
std::int32_t floor_to_int(double u) {
  const auto truncated = static_cast<std::int32_t>(u);
  return truncated - static_cast<std::int32_t>(u < static_cast<double>(truncated));
}

/// Contiguous block `thread` of `count` items split over `threads` (the same split as a static schedule,
/// spelt out because the result relies on it).
std::pair<std::size_t, std::size_t> thread_block(std::size_t count, int thread, int threads) {
  const auto t = static_cast<std::size_t>(thread);
  const auto n = static_cast<std::size_t>(threads);
  return {count * t / n, count * (t + 1) / n};
}

std::int64_t pack_pair(std::int32_t a, std::int32_t b) {
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}
std::int32_t pair_first(std::int64_t p) {
  return static_cast<std::int32_t>(p >> 32);
}
std::int32_t pair_second(std::int64_t p) {
  return static_cast<std::int32_t>(p & 0xffffffff);
}

/// Sorts a short row in place; rows of big spheres among small ones can hold hundreds.
void sort_row(std::int32_t* begin, std::int32_t* end) {
  if (end - begin > 32) {
    std::sort(begin, end);
    return;
  }
  for (std::int32_t* i = begin + 1; i < end; ++i) {
    const std::int32_t value = *i;
    std::int32_t* j = i;
    for (; j > begin && *(j - 1) > value; --j) *j = *(j - 1);
    *j = value;
  }
}

/// Fills `owner` and the reverse index of `list` from offset and partner (rows already sorted). Called
/// inside a parallel region (every thread) or outside one; `counts` holds one scratch row per thread.
void build_owner_and_reverse(PairList& list, std::vector<std::vector<std::int32_t>>& counts) {
  const std::size_t n = list.particle_count();
  const int thread = omp_get_thread_num();
  const int threads = omp_get_num_threads();
#pragma omp single
  {
    list.owner.resize(list.size());
    list.reverse_pair.resize(list.size());
    list.reverse_offset.assign(n + 1, 0);
    if (counts.size() < static_cast<std::size_t>(threads)) counts.resize(static_cast<std::size_t>(threads));
  }
  // Each thread takes a block of rows; blocks in thread order are rows in ascending order, so filling
  // each partner's reverse row block by block lists its pairs in ascending owner order.
  const auto [row_begin, row_end] = thread_block(n, thread, threads);
  std::vector<std::int32_t>& count = counts[static_cast<std::size_t>(thread)];
  count.assign(n, 0);
  for (std::size_t i = row_begin; i < row_end; ++i) {
    for (std::int32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      list.owner[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(i);
      ++count[static_cast<std::size_t>(list.partner[static_cast<std::size_t>(k)])];
    }
  }
#pragma omp barrier
#pragma omp for schedule(static)
  for (std::size_t j = 0; j < n; ++j) {
    std::int32_t total = 0;
    for (int t = 0; t < threads; ++t) total += counts[static_cast<std::size_t>(t)][j];
    list.reverse_offset[j + 1] = total;
  }
#pragma omp single
  for (std::size_t j = 0; j < n; ++j) list.reverse_offset[j + 1] += list.reverse_offset[j];
#pragma omp for schedule(static)
  for (std::size_t j = 0; j < n; ++j) {
    std::int32_t cursor = list.reverse_offset[j];
    for (int t = 0; t < threads; ++t) {
      const std::int32_t c = counts[static_cast<std::size_t>(t)][j];
      counts[static_cast<std::size_t>(t)][j] = cursor;
      cursor += c;
    }
  }
  for (std::size_t i = row_begin; i < row_end; ++i) {
    for (std::int32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(list.partner[static_cast<std::size_t>(k)]);
      list.reverse_pair[static_cast<std::size_t>(count[j]++)] = k;
    }
  }
#pragma omp barrier
}

std::uint64_t spread_bits_3(std::uint64_t v) {
  // Spreads the low 21 bits of v to every third bit (Morton code helper).
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

// ---- RowTable ----

void NeighborGrid::RowTable::reset(std::size_t expected_rows) {
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * expected_rows));
  slot.assign(capacity, Slot{0, 0, -1, -1});
  mask = capacity - 1;
  shift = 64 - std::countr_zero(capacity);
}

namespace {
std::uint64_t hash_row(std::int32_t y, std::int32_t z) {
  // Fibonacci hashing of the packed pair; the table index is taken from the well-mixed high bits.
  const std::uint64_t packed =
      static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32 | static_cast<std::uint32_t>(z);
  return packed * 0x9E3779B97F4A7C15ULL;
}
}  // namespace

void NeighborGrid::RowTable::insert(std::int32_t y, std::int32_t z, std::int32_t begin, std::int32_t end) {
  // Each row is inserted once (rows are runs of the sorted keys), so no key comparison is needed here.
  std::uint64_t s = hash_row(y, z) >> shift;
  while (slot[s].begin >= 0) s = (s + 1) & mask;
  slot[s] = Slot{y, z, begin, end};
}

const NeighborGrid::RowTable::Slot* NeighborGrid::RowTable::find(std::int32_t y, std::int32_t z) const {
  for (std::uint64_t s = hash_row(y, z) >> shift;; s = (s + 1) & mask) {
    const Slot& entry = slot[s];
    if (entry.begin < 0) return nullptr;
    if (entry.y == y && entry.z == z) return &entry;
  }
}

// ---- NeighborGrid ----

NeighborGrid::NeighborGrid(double skin, double level_ratio) : skin_(skin), level_ratio_(level_ratio) {
  if (!(level_ratio >= 1.5) || !std::isfinite(level_ratio)) {
    throw InputError(fmt::format("neighbour search: level ratio {}; expected a finite number of at least 1.5",
                                 level_ratio));
  }
  if (!(skin > 0.0) || !std::isfinite(skin)) {
    throw InputError(fmt::format("neighbour search: skin {} m is not a positive length", skin));
  }
}

void NeighborGrid::plan_levels(std::span<const Vec3> position, std::span<const double> radius) {
  const std::size_t n = position.size();
  if (radius.size() != n) {
    throw InputError(fmt::format("neighbour search: {} positions but {} radii", n, radius.size()));
  }
  double r_min = std::numeric_limits<double>::infinity();
  double r_max = 0.0;
  double x_min = r_min, y_min = r_min, z_min = r_min;
  double x_max = -r_min, y_max = -r_min, z_max = -r_min;
  bool bad = false;
#pragma omp parallel for schedule(static) reduction(min                           \
                                                    : r_min, x_min, y_min, z_min) \
    reduction(max                                                                 \
              : r_max, x_max, y_max, z_max) reduction(||                          \
                                                      : bad)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = position[i];
    const double r = radius[i];
    if (!(r > 0.0) || !std::isfinite(r) || !std::isfinite(p.x()) || !std::isfinite(p.y()) ||
        !std::isfinite(p.z())) {
      bad = true;
      continue;
    }
    r_min = std::min(r_min, r);
    r_max = std::max(r_max, r);
    x_min = std::min(x_min, p.x());
    y_min = std::min(y_min, p.y());
    z_min = std::min(z_min, p.z());
    x_max = std::max(x_max, p.x());
    y_max = std::max(y_max, p.y());
    z_max = std::max(z_max, p.z());
  }
  if (bad) {
    // Name the first offender (the parallel pass only knows that there is one).
    for (std::size_t i = 0; i < n; ++i) {
      const double r = radius[i];
      if (!(r > 0.0) || !std::isfinite(r)) {
        throw InputError(
            fmt::format("neighbour search: particle {} has radius {} m; expected a positive length", i, r));
      }
      const Vec3& p = position[i];
      if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) {
        throw RunError(fmt::format("neighbour search: particle {} is at ({}, {}, {}): the run has blown up",
                                   i, p.x(), p.y(), p.z()));
      }
    }
  }

  level_cell_size_.clear();
  level_max_radius_.clear();
  if (n == 0) return;
  // Cells grow by level_ratio from level to level and the coarsest fits the largest cut-off diameter
  // exactly; the finest is the last division that still holds the smallest sphere (between 1 and level_ratio
  // times its cut-off diameter). Growing upwards from the smallest instead would leave the finest level
  // holding only the spheres of exactly the minimum size, and the next one too coarse for the rest.
  const double smallest_cut = 2.0 * r_min + skin_;
  double cell = 2.0 * r_max + skin_;
  level_cell_size_.push_back(cell);
  while (cell / level_ratio_ >= smallest_cut && static_cast<int>(level_cell_size_.size()) < max_levels) {
    cell /= level_ratio_;
    level_cell_size_.push_back(cell);
  }
  std::reverse(level_cell_size_.begin(), level_cell_size_.end());
  origin_ = Vec3(x_min, y_min, z_min);
  const Vec3 extent(x_max - x_min, y_max - y_min, z_max - z_min);
  if (!extent.allFinite()) {
    throw RunError(fmt::format("neighbour search: the particles span ({}, {}, {}) m: the run has blown up",
                               extent.x(), extent.y(), extent.z()));
  }
  // Particles are sorted by a 64-bit key (level, z, y, x) of their cell. Should the particles spread so
  // far that the finest cells' coordinates do not fit, every level is coarsened: the search stays exact
  // (it reaches as far as the radii need, whatever the cell size), only slower.
  const int level_bits = std::bit_width(static_cast<unsigned>(level_cell_size_.size() - 1));
  for (;;) {
    int axis_bits[3];
    for (int a = 0; a < 3; ++a) {
      const double cells = std::floor(extent[a] / level_cell_size_.front()) + 1.0;
      axis_bits[a] = cells < 0x1.0p30 ? std::bit_width(static_cast<std::uint32_t>(cells)) : 64;
    }
    if (axis_bits[0] <= 30 && axis_bits[1] <= 30 && axis_bits[2] <= 30 &&
        axis_bits[0] + axis_bits[1] + axis_bits[2] + level_bits <= 64) {
      key_shift_y_ = axis_bits[0];
      key_shift_z_ = axis_bits[0] + axis_bits[1];
      key_shift_level_ = key_shift_z_ + axis_bits[2];
      break;
    }
    for (double& c : level_cell_size_) c *= 2.0;
  }
  level_max_radius_.assign(level_cell_size_.size(), 0.0);
  level_particle_count_.assign(level_cell_size_.size(), 0);
}

void NeighborGrid::assign_cells(std::span<const Vec3> position, std::span<const double> radius) {
  const std::size_t n = position.size();
  const int levels = level_count();
#pragma omp for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double cut_diameter = 2.0 * radius[i] + skin_;
    int level = 0;
    while (level + 1 < levels && level_cell_size_[static_cast<std::size_t>(level)] < cut_diameter) ++level;
    const double cell = level_cell_size_[static_cast<std::size_t>(level)];
    const Vec3& p = position[i];
    const CellKey key{floor_to_int((p.x() - origin_.x()) / cell), floor_to_int((p.y() - origin_.y()) / cell),
                      floor_to_int((p.z() - origin_.z()) / cell)};
    sort_key_[i] = static_cast<std::uint64_t>(level) << key_shift_level_ |
                   static_cast<std::uint64_t>(key.z) << key_shift_z_ |
                   static_cast<std::uint64_t>(key.y) << key_shift_y_ | static_cast<std::uint64_t>(key.x);
  }
}

void NeighborGrid::radix_sort_keys(std::size_t n) {
  // Stable LSD radix sort of (key, index) on the bits in use: equal keys keep ascending index. Each thread
  // counts and scatters its own block; blocks are placed in thread order within each digit, which is the
  // order a serial pass would give, so the result does not depend on the thread count.
  constexpr int digit_bits = 11;
  constexpr std::size_t digit_values = std::size_t{1} << digit_bits;
  const int thread = omp_get_thread_num();
  const int threads = omp_get_num_threads();
  const auto [begin, end] = thread_block(n, thread, threads);
  const int key_bits = key_shift_level_ + std::bit_width(static_cast<unsigned>(level_cell_size_.size() - 1));
#pragma omp single
  {
    sort_key_scratch_.resize(n);
    index_scratch_.resize(n);
    radix_bucket_.resize(static_cast<std::size_t>(threads) * digit_values);
  }
  for (std::size_t i = begin; i < end; ++i) sorted_index_[i] = static_cast<std::int32_t>(i);
  std::uint64_t* key = sort_key_.data();
  std::uint64_t* key_out = sort_key_scratch_.data();
  std::int32_t* index = sorted_index_.data();
  std::int32_t* index_out = index_scratch_.data();
  std::size_t* bucket = radix_bucket_.data() + static_cast<std::size_t>(thread) * digit_values;
  int passes = 0;
  for (int shift = 0; shift < key_bits; shift += digit_bits, ++passes) {
    std::fill(bucket, bucket + digit_values, 0);
    for (std::size_t i = begin; i < end; ++i) ++bucket[(key[i] >> shift) & (digit_values - 1)];
#pragma omp barrier
#pragma omp single
    {
      std::size_t total = 0;
      for (std::size_t d = 0; d < digit_values; ++d) {
        for (std::size_t t = 0; t < static_cast<std::size_t>(threads); ++t) {
          total += std::exchange(radix_bucket_[t * digit_values + d], total);
        }
      }
    }
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t to = bucket[(key[i] >> shift) & (digit_values - 1)]++;
      key_out[to] = key[i];
      index_out[to] = index[i];
    }
    std::swap(key, key_out);
    std::swap(index, index_out);
#pragma omp barrier
  }
#pragma omp single
  if (passes % 2 == 1) {
    sort_key_.swap(sort_key_scratch_);
    sorted_index_.swap(index_scratch_);
  }
}

void NeighborGrid::sort_into_cells(std::span<const Vec3> position, std::span<const double> radius) {
  const std::size_t n = position.size();
  const std::size_t levels = level_cell_size_.size();
  const std::vector<std::uint64_t>& key = sort_key_;
  const std::vector<std::int32_t>& index = sorted_index_;

  // Cells are runs of one key; rows are runs of one (level, z, y), looked up through a table per level.
  const std::uint64_t x_mask = (std::uint64_t{1} << key_shift_y_) - 1;
  const std::uint64_t y_mask = (std::uint64_t{1} << (key_shift_z_ - key_shift_y_)) - 1;
  const std::uint64_t z_mask = (std::uint64_t{1} << (key_shift_level_ - key_shift_z_)) - 1;
  for (std::size_t i = 0; i < n; ++i) {
    const auto level = static_cast<std::size_t>(key[i] >> key_shift_level_);
    ++level_particle_count_[level];
    level_max_radius_[level] = std::max(level_max_radius_[level], radius[static_cast<std::size_t>(index[i])]);
  }
  level_row_table_.resize(levels);
  for (std::size_t level = 0; level < levels; ++level) {
    level_row_table_[level].reset(level_particle_count_[level]);
  }
  cell_start_.clear();
  cell_x_.clear();
  cell_key_.clear();
  cell_level_.clear();
  std::size_t row_first_cell = 0;
  for (std::size_t slot = 0; slot < n; ++slot) {
    const std::uint64_t k = key[slot];
    if (slot == 0 || k != key[slot - 1]) {
      const bool new_row = slot == 0 || (k >> key_shift_y_) != (key[slot - 1] >> key_shift_y_);
      if (new_row && slot > 0) {
        const CellKey& last = cell_key_.back();
        level_row_table_[static_cast<std::size_t>(cell_level_.back())].insert(
            last.y, last.z, static_cast<std::int32_t>(row_first_cell),
            static_cast<std::int32_t>(cell_x_.size()));
      }
      if (new_row) row_first_cell = cell_x_.size();
      const CellKey cell{static_cast<std::int32_t>(k & x_mask),
                         static_cast<std::int32_t>((k >> key_shift_y_) & y_mask),
                         static_cast<std::int32_t>((k >> key_shift_z_) & z_mask)};
      cell_start_.push_back(static_cast<std::int32_t>(slot));
      cell_x_.push_back(cell.x);
      cell_key_.push_back(cell);
      cell_level_.push_back(static_cast<std::int8_t>(k >> key_shift_level_));
    }
    slot_cell_[slot] = static_cast<std::int32_t>(cell_x_.size() - 1);
  }
  const CellKey& last = cell_key_.back();
  level_row_table_[static_cast<std::size_t>(cell_level_.back())].insert(
      last.y, last.z, static_cast<std::int32_t>(row_first_cell), static_cast<std::int32_t>(cell_x_.size()));
  cell_start_.push_back(static_cast<std::int32_t>(n));
}

void NeighborGrid::search_pairs(std::size_t particle_count) {
  // The threads' lists lie side by side: a list grows here in a local, so that its end is no cache line
  // the other threads write too.
  std::vector<std::int64_t>& kept = thread_pairs_[static_cast<std::size_t>(omp_get_thread_num())];
  std::vector<std::int64_t> found = std::move(kept);
  found.clear();
  const int levels = level_count();

  // The work per sphere is uneven (the finest spheres come first and search every coarser level too), so
  // the spheres are dealt out in chunks as threads get free: which thread finds a pair decides nothing,
  // the rows are sorted afterwards (assemble_rows).
#pragma omp for schedule(dynamic, kSearchChunk) nowait
  for (std::size_t s = 0; s < particle_count; ++s) {
    const SortedSphere sphere{sorted_x_[s], sorted_y_[s], sorted_z_[s], sorted_radius_[s]};
    const double own_cut = sphere.radius + skin_;
    const std::int32_t own_index = sorted_index_[s];
    const auto own_cell = static_cast<std::size_t>(slot_cell_[s]);
    const int own_level = cell_level_[own_cell];
    const CellKey own_key = cell_key_[own_cell];

    const auto keep = [&](std::size_t u) __attribute__((always_inline)) {
      const std::int32_t other_index = sorted_index_[u];
      found.push_back(own_index < other_index ? pack_pair(own_index, other_index)
                                              : pack_pair(other_index, own_index));
    };
    // The distance test, two candidates at a time where SSE2 is there (the same IEEE operations in the
    // same order as the scalar loop, so the same decisions).
    const auto test_range = [&](std::size_t u, std::size_t u_end) __attribute__((always_inline)) {
#if defined(__SSE2__)
      const __m128d px = _mm_set1_pd(sphere.x), py = _mm_set1_pd(sphere.y), pz = _mm_set1_pd(sphere.z);
      const __m128d cut_base = _mm_set1_pd(own_cut);
      for (; u + 2 <= u_end; u += 2) {
        const __m128d dx = _mm_sub_pd(px, _mm_loadu_pd(sorted_x_.data() + u));
        const __m128d dy = _mm_sub_pd(py, _mm_loadu_pd(sorted_y_.data() + u));
        const __m128d dz = _mm_sub_pd(pz, _mm_loadu_pd(sorted_z_.data() + u));
        const __m128d cut = _mm_add_pd(cut_base, _mm_loadu_pd(sorted_radius_.data() + u));
        const __m128d distance_squared =
            _mm_add_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)), _mm_mul_pd(dz, dz));
        const int close = _mm_movemask_pd(_mm_cmplt_pd(distance_squared, _mm_mul_pd(cut, cut)));
        if (close & 1) keep(u);
        if (close & 2) keep(u + 1);
      }
#endif
      for (; u < u_end; ++u) {
        const double dx = sphere.x - sorted_x_[u];
        const double dy = sphere.y - sorted_y_[u];
        const double dz = sphere.z - sorted_z_[u];
        const double cut = own_cut + sorted_radius_[u];
        if (dx * dx + dy * dy + dz * dz < cut * cut) keep(u);
      }
    };

    for (int level = own_level; level < levels; ++level) {
      const auto l = static_cast<std::size_t>(level);
      if (level_particle_count_[l] == 0) continue;
      // Everything in cell units of this level, computed as the cell keys were.
      const double cell = level_cell_size_[l];
      const double u[3] = {(sphere.x - origin_.x()) / cell, (sphere.y - origin_.y()) / cell,
                           (sphere.z - origin_.z()) / cell};
      const double reach = (own_cut + level_max_radius_[l]) / cell + reach_widening_cells;
      const double reach_squared = reach * reach;
      std::int32_t first[3], last[3];
      for (int a = 0; a < 3; ++a) {
        first[a] = floor_to_int(u[a] - reach);
        last[a] = floor_to_int(u[a] + reach);
      }
      const auto gap_squared = [](std::int32_t k, double v) {
        const double gap = std::max(0.0, std::max(k - v, v - (k + 1.0)));
        return gap * gap;
      };
      const RowTable& rows = level_row_table_[l];
      // One level: a pair is found from the cell that comes first in (z, y, x) order, i.e. the one first in
      // memory, so only rows from the own one on are searched, and in the own row only what follows the
      // sphere's own slot.
      const bool same_level = level == own_level;
      const std::int32_t z_first = same_level ? std::max(first[2], own_key.z) : first[2];
      for (std::int32_t z = z_first; z <= last[2]; ++z) {
        const double gz = gap_squared(z, u[2]);
        const bool own_plane = same_level && z == own_key.z;
        const std::int32_t y_first = own_plane ? std::max(first[1], own_key.y) : first[1];
        for (std::int32_t y = y_first; y <= last[1]; ++y) {
          // A row farther from the sphere's centre than the reach holds no partner.
          if (gz + gap_squared(y, u[1]) >= reach_squared) continue;
          if (own_plane && y == own_key.y) {
            std::size_t c = own_cell + 1;
            const auto row_end = static_cast<std::size_t>(rows.find(y, z)->end);
            while (c < row_end && cell_x_[c] <= last[0]) ++c;
            test_range(s + 1, static_cast<std::size_t>(cell_start_[c]));
            continue;
          }
          const RowTable::Slot* row = rows.find(y, z);
          if (row == nullptr) continue;
          // Rows of a packing are mostly gap-free runs of cells, so the cell of x = first[0] is usually
          // where a gap-free row would put it; step from that guess to the true place (any row).
          const auto row_begin = static_cast<std::size_t>(row->begin);
          const auto row_end = static_cast<std::size_t>(row->end);
          const std::int64_t offset = std::int64_t{first[0]} - cell_x_[row_begin];
          std::size_t c = row_begin + static_cast<std::size_t>(std::clamp<std::int64_t>(
                                          offset, 0, std::int64_t(row_end - row_begin)));
          while (c > row_begin && cell_x_[c - 1] >= first[0]) --c;
          while (c < row_end && cell_x_[c] < first[0]) ++c;
          std::size_t c_end = c;
          while (c_end < row_end && cell_x_[c_end] <= last[0]) ++c_end;
          test_range(static_cast<std::size_t>(cell_start_[c]), static_cast<std::size_t>(cell_start_[c_end]));
        }
      }
    }
  }
  kept = std::move(found);
}

void NeighborGrid::assemble_rows(std::size_t particle_count, PairList& out) {
  const int thread = omp_get_thread_num();
  const int threads = omp_get_num_threads();
  const std::size_t n = particle_count;
  const std::vector<std::int64_t>& found = thread_pairs_[static_cast<std::size_t>(thread)];
  std::vector<std::int32_t>& count = thread_counts_[static_cast<std::size_t>(thread)];
  count.assign(n, 0);
  for (const std::int64_t p : found) ++count[static_cast<std::size_t>(pair_first(p))];
#pragma omp barrier
#pragma omp for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t total = 0;
    for (int t = 0; t < threads; ++t) total += thread_counts_[static_cast<std::size_t>(t)][i];
    out.offset[i + 1] = total;
  }
#pragma omp single
  {
    for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
    out.partner.resize(static_cast<std::size_t>(out.offset[n]));
  }
#pragma omp for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::int32_t cursor = out.offset[i];
    for (int t = 0; t < threads; ++t) {
      const std::int32_t c = thread_counts_[static_cast<std::size_t>(t)][i];
      thread_counts_[static_cast<std::size_t>(t)][i] = cursor;
      cursor += c;
    }
  }
  for (const std::int64_t p : found) {
    out.partner[static_cast<std::size_t>(count[static_cast<std::size_t>(pair_first(p))]++)] = pair_second(p);
  }
#pragma omp barrier
  // The scatter order depends on the thread split; sorted rows do not.
#pragma omp for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    sort_row(out.partner.data() + out.offset[i], out.partner.data() + out.offset[i + 1]);
  }
}

void NeighborGrid::build(std::span<const Vec3> position, std::span<const double> radius, PairList& out) {
  plan_levels(position, radius);
  const std::size_t n = position.size();
  out.offset.assign(n + 1, 0);
  if (n == 0) {
    out.partner.clear();
    out.owner.clear();
    out.reverse_offset.assign(1, 0);
    out.reverse_pair.clear();
    build_position_.clear();
    return;
  }
  if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw InputError(fmt::format("neighbour search: {} particles exceed the 32-bit pair list", n));
  }
  sort_key_.resize(n);
  sorted_x_.resize(n);
  sorted_y_.resize(n);
  sorted_z_.resize(n);
  sorted_radius_.resize(n);
  sorted_index_.resize(n);
  slot_cell_.resize(n);
  build_position_.resize(n);
  const auto max_threads = static_cast<std::size_t>(omp_get_max_threads());
  if (thread_pairs_.size() < max_threads) thread_pairs_.resize(max_threads);
  if (thread_counts_.size() < max_threads) thread_counts_.resize(max_threads);

#pragma omp parallel
  {
    assign_cells(position, radius);
    radix_sort_keys(n);
#pragma omp for schedule(static) nowait
    for (std::size_t slot = 0; slot < n; ++slot) {
      const auto i = static_cast<std::size_t>(sorted_index_[slot]);
      const Vec3& p = position[i];
      sorted_x_[slot] = p.x();
      sorted_y_[slot] = p.y();
      sorted_z_[slot] = p.z();
      sorted_radius_[slot] = radius[i];
    }
#pragma omp single
    sort_into_cells(position, radius);
    search_pairs(n);
#pragma omp barrier
    assemble_rows(n, out);
    build_owner_and_reverse(out, thread_counts_);
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) build_position_[i] = position[i];
  }
}

// ---- free functions ----

std::vector<std::int32_t> match_pairs(const PairList& before, const PairList& now) {
  std::vector<std::int32_t> match(now.size(), -1);
  const std::size_t rows = now.particle_count();
  const std::size_t rows_before = before.particle_count();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < rows; ++i) {
    if (i >= rows_before) continue;
    std::int32_t a = before.offset[i];
    const std::int32_t a_end = before.offset[i + 1];
    for (std::int32_t k = now.offset[i]; k < now.offset[i + 1]; ++k) {
      const std::int32_t j = now.partner[static_cast<std::size_t>(k)];
      while (a < a_end && before.partner[static_cast<std::size_t>(a)] < j) ++a;
      if (a == a_end) break;
      if (before.partner[static_cast<std::size_t>(a)] == j) match[static_cast<std::size_t>(k)] = a;
    }
  }
  return match;
}

std::vector<std::int32_t> renumber_pairs(const PairList& list, std::span<const std::int32_t> new_index_of_old,
                                         PairList& out) {
  const std::size_t n = list.particle_count();
  if (new_index_of_old.size() != n) {
    throw InputError(fmt::format("renumber_pairs: a numbering of {} particles for a list of {}",
                                 new_index_of_old.size(), n));
  }
  const std::size_t m = list.size();
  // Rows of the new numbering, each entry carrying (partner, old pair index) packed so that sorting the
  // row by the packed value sorts by partner.
  std::vector<std::int32_t> row_count(n + 1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    const std::int32_t a = new_index_of_old[static_cast<std::size_t>(list.owner[k])];
    const std::int32_t b = new_index_of_old[static_cast<std::size_t>(list.partner[k])];
    ++row_count[static_cast<std::size_t>(std::min(a, b)) + 1];
  }
  out.offset.assign(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] = out.offset[i] + row_count[i + 1];
  std::vector<std::int64_t> entry(m);
  std::vector<std::int32_t> cursor(out.offset.begin(), out.offset.end() - 1);
  for (std::size_t k = 0; k < m; ++k) {
    const std::int32_t a = new_index_of_old[static_cast<std::size_t>(list.owner[k])];
    const std::int32_t b = new_index_of_old[static_cast<std::size_t>(list.partner[k])];
    const std::int32_t row = std::min(a, b);
    entry[static_cast<std::size_t>(cursor[static_cast<std::size_t>(row)]++)] =
        pack_pair(std::max(a, b), static_cast<std::int32_t>(k));
  }
  out.partner.resize(m);
  std::vector<std::int32_t> origin(m);
  for (std::size_t i = 0; i < n; ++i) {
    std::sort(entry.begin() + out.offset[i], entry.begin() + out.offset[i + 1]);
  }
  for (std::size_t k = 0; k < m; ++k) {
    out.partner[k] = pair_first(entry[k]);
    origin[k] = pair_second(entry[k]);
  }
  std::vector<std::vector<std::int32_t>> counts;
  build_owner_and_reverse(out, counts);
  return origin;
}

std::vector<std::int32_t> space_filling_order(std::span<const Vec3> position, double cell_size) {
  const std::size_t n = position.size();
  std::vector<std::int32_t> order(n);
  if (n == 0) return order;
  Vec3 lower = position[0];
  Vec3 upper = position[0];
  for (const Vec3& p : position) {
    if (!p.allFinite()) {
      throw RunError(fmt::format("space_filling_order: particle {} is at ({}, {}, {}): the run has blown up",
                                 &p - position.data(), p.x(), p.y(), p.z()));
    }
    lower = lower.cwiseMin(p);
    upper = upper.cwiseMax(p);
  }
  // 21 bits per axis; a wider spread coarsens the cells rather than failing (the order stays a permutation).
  constexpr double cells_per_axis = 2097151.0;
  const double extent = (upper - lower).maxCoeff();
  const double cell = std::max(cell_size, extent / cells_per_axis);
  std::vector<std::pair<std::uint64_t, std::int32_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c = ((position[i] - lower) / cell).array().floor().min(cells_per_axis);
    keyed[i] = {spread_bits_3(static_cast<std::uint64_t>(c.x())) |
                    spread_bits_3(static_cast<std::uint64_t>(c.y())) << 1 |
                    spread_bits_3(static_cast<std::uint64_t>(c.z())) << 2,
                static_cast<std::int32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < n; ++k) order[k] = keyed[k].second;
  return order;
}

}  // namespace debrislab::sim
