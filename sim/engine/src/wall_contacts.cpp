#include "wall_contacts.hpp"

#include <algorithm>
#include <cmath>

namespace debrislab::sim {

namespace {

// Facets spanning the whole scene would make a grid of tiny cells pointless: cells are at least this big,
// and the grid has at most this many cells along an axis.
constexpr double kMinCellSize = 0.02;
constexpr std::int64_t kMaxCellsPerAxis = 128;

}  // namespace

FacetGrid::FacetGrid(std::span<const Facet> facets, double reach, std::span<const Vec3> sweep) {
  // Facet f at the start (f.a, f.b, f.c) and at the end (plus sweep[f]) of its path.
  const auto moved = [&](std::size_t fi) { return sweep.empty() ? Vec3(Vec3::Zero()) : sweep[fi]; };
  if (facets.empty()) {
    cell_offset_.assign(2, 0);
    return;
  }
  Vec3 lower = facets[0].a, upper = facets[0].a;
  for (std::size_t fi = 0; fi < facets.size(); ++fi) {
    const Facet& f = facets[fi];
    for (const Vec3* v : {&f.a, &f.b, &f.c}) {
      lower = lower.cwiseMin(*v).cwiseMin(*v + moved(fi));
      upper = upper.cwiseMax(*v).cwiseMax(*v + moved(fi));
    }
  }
  lower.array() -= reach;
  upper.array() += reach;
  const Vec3 extent = upper - lower;
  cell_size_ =
      std::max({2.0 * reach, kMinCellSize, extent.maxCoeff() / static_cast<double>(kMaxCellsPerAxis)});
  lower_ = lower;
  nx_ = static_cast<std::int64_t>(extent.x() / cell_size_) + 1;
  ny_ = static_cast<std::int64_t>(extent.y() / cell_size_) + 1;
  nz_ = static_cast<std::int64_t>(extent.z() / cell_size_) + 1;

  // Register each facet in every cell its box (grown by `reach`) overlaps, then keep the cells whose
  // centre-box distance to the facet's plane allows contact. Counting pass, then filling pass.
  const std::int64_t cell_count = nx_ * ny_ * nz_;
  std::vector<std::vector<std::int32_t>> per_cell(static_cast<std::size_t>(cell_count));
  for (std::size_t fi = 0; fi < facets.size(); ++fi) {
    const Facet& f = facets[fi];
    const Vec3 d = moved(fi);
    const Vec3 lo =
        f.a.cwiseMin(f.b).cwiseMin(f.c).cwiseMin(f.a + d).cwiseMin(f.b + d).cwiseMin(f.c + d).array() - reach;
    const Vec3 hi =
        f.a.cwiseMax(f.b).cwiseMax(f.c).cwiseMax(f.a + d).cwiseMax(f.b + d).cwiseMax(f.c + d).array() + reach;
    const double plane_travel = std::abs(d.dot(f.unit_normal));
    const auto index = [&](double v, double origin, std::int64_t n) {
      return std::clamp(static_cast<std::int64_t>((v - origin) / cell_size_), std::int64_t{0}, n - 1);
    };
    const double half_diagonal = 0.5 * std::sqrt(3.0) * cell_size_;
    for (std::int64_t iz = index(lo.z(), lower_.z(), nz_); iz <= index(hi.z(), lower_.z(), nz_); ++iz) {
      for (std::int64_t iy = index(lo.y(), lower_.y(), ny_); iy <= index(hi.y(), lower_.y(), ny_); ++iy) {
        for (std::int64_t ix = index(lo.x(), lower_.x(), nx_); ix <= index(hi.x(), lower_.x(), nx_); ++ix) {
          const Vec3 centre = lower_ + cell_size_ * Vec3(ix + 0.5, iy + 0.5, iz + 0.5);
          // On the path the plane passes every distance between the start's and the end's.
          const double start = (centre - f.a).dot(f.unit_normal);
          const double nearest =
              std::max(0.0, std::abs(start - 0.5 * d.dot(f.unit_normal)) - 0.5 * plane_travel);
          if (nearest > half_diagonal + reach) continue;
          per_cell[static_cast<std::size_t>((iz * ny_ + iy) * nx_ + ix)].push_back(
              static_cast<std::int32_t>(fi));
        }
      }
    }
  }
  cell_offset_.assign(static_cast<std::size_t>(cell_count) + 1, 0);
  for (std::int64_t c = 0; c < cell_count; ++c) {
    cell_offset_[static_cast<std::size_t>(c) + 1] =
        cell_offset_[static_cast<std::size_t>(c)] +
        static_cast<std::int32_t>(per_cell[static_cast<std::size_t>(c)].size());
  }
  cell_facet_.reserve(static_cast<std::size_t>(cell_offset_.back()));
  for (const auto& cell : per_cell) cell_facet_.insert(cell_facet_.end(), cell.begin(), cell.end());
}

std::int64_t FacetGrid::cell_key(const Vec3& p) const {
  const Vec3 q = (p - lower_) / cell_size_;
  const auto ix = static_cast<std::int64_t>(std::floor(q.x()));
  const auto iy = static_cast<std::int64_t>(std::floor(q.y()));
  const auto iz = static_cast<std::int64_t>(std::floor(q.z()));
  if (ix < 0 || iy < 0 || iz < 0 || ix >= nx_ || iy >= ny_ || iz >= nz_) return -1;
  return (iz * ny_ + iy) * nx_ + ix;
}

std::span<const std::int32_t> FacetGrid::near(const Vec3& p) const {
  const std::int64_t key = cell_key(p);
  if (key < 0) return {};
  const auto begin = static_cast<std::size_t>(cell_offset_[static_cast<std::size_t>(key)]);
  const auto end = static_cast<std::size_t>(cell_offset_[static_cast<std::size_t>(key) + 1]);
  return {cell_facet_.data() + begin, end - begin};
}

void choose_contacts(std::vector<FacetTouch>& touches, const Vec3& centre, double radius) {
  std::sort(touches.begin(), touches.end(), [](const FacetTouch& a, const FacetTouch& b) {
    if (a.feature != b.feature) return a.feature < b.feature;
    return a.candidate < b.candidate;
  });
  // Coincidence and coplanarity are judged at a scale far below any overlap that matters.
  const double tolerance = 1.0e-9 * radius;
  std::size_t kept = 0;
  for (std::size_t t = 0; t < touches.size(); ++t) {
    const FacetTouch& touch = touches[t];
    bool keep = true;
    if (touch.feature != Feature::face) {
      for (std::size_t k = 0; k < kept && keep; ++k) {
        const FacetTouch& other = touches[k];
        if ((touch.point - other.point).squaredNorm() <= tolerance * tolerance) keep = false;
        if (keep && other.feature == Feature::face) {
          // Unit normal of the kept face, pointing to the sphere.
          const Vec3 towards_sphere = (centre - other.point).normalized();
          if ((touch.point - other.point).dot(towards_sphere) <= tolerance) keep = false;
        }
      }
    }
    if (keep) touches[kept++] = touch;
  }
  touches.resize(kept);
}

}  // namespace debrislab::sim
