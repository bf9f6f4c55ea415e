// Plan outline and area of the deposit with CGAL's 2D alpha shapes (CGAL stays out of sim, see
// docs/design.md).
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

#include "debrislab/report/metrics.hpp"

namespace debrislab::report {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_2<Kernel>;
// Face info: index among the interior faces, -1 outside the shape.
using FaceBase = CGAL::Triangulation_face_base_with_info_2<long, Kernel>;
using DataStructure = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, DataStructure>;
using CgalPoint = Kernel::Point_2;

constexpr int kRimPoints = 6;

double x_of(const CgalPoint& p) {
  return p.x();
}
double y_of(const CgalPoint& p) {
  return p.y();
}
double x_of(const Point2& p) {
  return p[0];
}
double y_of(const Point2& p) {
  return p[1];
}

/// The length of a closed polygon's boundary.
template <class Point>
double polygon_perimeter(const std::vector<Point>& polygon) {
  double length = 0.0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Point& a = polygon[k];
    const Point& b = polygon[(k + 1) % polygon.size()];
    length += std::hypot(x_of(b) - x_of(a), y_of(b) - y_of(a));
  }
  return length;
}

/// The area a closed polygon encloses (either orientation).
template <class Point>
double polygon_area(const std::vector<Point>& polygon) {
  double twice = 0.0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Point& a = polygon[k];
    const Point& b = polygon[(k + 1) % polygon.size()];
    twice += x_of(a) * y_of(b) - x_of(b) * y_of(a);
  }
  return std::abs(twice) / 2.0;
}

// Keeps every point that an empty disc of radius alpha could touch, and one point per cell elsewhere.
// An empty alpha disc holds a whole empty cell of edge alpha / 2 within 2 alpha of the point it touches, so a
// point whose cell has no empty cell within that reach can only lie inside the shape: there one point per
// cell keeps the interior triangulated with triangles far smaller than alpha, and the outline and area stay
// the same while a deposit of 100,000 particles costs a fraction of the triangulation.
std::vector<CgalPoint> thin_interior(const std::vector<CgalPoint>& points, double alpha_radius) {
  const double cell = alpha_radius / 2.0;
  const long reach = static_cast<long>(std::ceil(2.0 * alpha_radius / cell)) + 1;
  double min_x = points.front().x(), min_y = points.front().y(), max_x = min_x, max_y = min_y;
  for (const CgalPoint& p : points) {
    min_x = std::min(min_x, p.x()), max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y()), max_y = std::max(max_y, p.y());
  }
  // Grid padded by `reach` empty cells on every side: outside the points counts as empty.
  const long nx = static_cast<long>((max_x - min_x) / cell) + 1 + 2 * reach;
  const long ny = static_cast<long>((max_y - min_y) / cell) + 1 + 2 * reach;
  auto cell_of = [&](const CgalPoint& p) {
    const long ix = static_cast<long>((p.x() - min_x) / cell) + reach;
    const long iy = static_cast<long>((p.y() - min_y) / cell) + reach;
    return iy * nx + ix;
  };
  std::vector<char> occupied(static_cast<std::size_t>(nx * ny), 0);
  for (const CgalPoint& p : points) occupied[static_cast<std::size_t>(cell_of(p))] = 1;
  // Near-empty cells: within `reach` cells of an empty one (a separable dilation of the empty set).
  std::vector<char> row_near(occupied.size(), 0);
  for (long iy = 0; iy < ny; ++iy) {
    long last_empty = -(1L << 40);
    for (long ix = 0; ix < nx; ++ix) {
      if (occupied[static_cast<std::size_t>(iy * nx + ix)] == 0) last_empty = ix;
      if (ix - last_empty <= reach) row_near[static_cast<std::size_t>(iy * nx + ix)] = 1;
    }
    last_empty = 1L << 40;
    for (long ix = nx - 1; ix >= 0; --ix) {
      if (occupied[static_cast<std::size_t>(iy * nx + ix)] == 0) last_empty = ix;
      if (last_empty - ix <= reach) row_near[static_cast<std::size_t>(iy * nx + ix)] = 1;
    }
  }
  std::vector<char> near(occupied.size(), 0);
  for (long ix = 0; ix < nx; ++ix) {
    long last = -(1L << 40);
    for (long iy = 0; iy < ny; ++iy) {
      if (row_near[static_cast<std::size_t>(iy * nx + ix)] != 0) last = iy;
      if (iy - last <= reach) near[static_cast<std::size_t>(iy * nx + ix)] = 1;
    }
    last = 1L << 40;
    for (long iy = ny - 1; iy >= 0; --iy) {
      if (row_near[static_cast<std::size_t>(iy * nx + ix)] != 0) last = iy;
      if (last - iy <= reach) near[static_cast<std::size_t>(iy * nx + ix)] = 1;
    }
  }
  std::vector<CgalPoint> kept;
  std::vector<char> represented(occupied.size(), 0);
  for (const CgalPoint& p : points) {
    const auto k = static_cast<std::size_t>(cell_of(p));
    if (near[k] != 0) {
      kept.push_back(p);
    } else if (represented[k] == 0) {
      represented[k] = 1;
      const long ix = static_cast<long>(k) % nx;
      const long iy = static_cast<long>(k) / nx;
      kept.emplace_back(min_x + (ix - reach + 0.5) * cell, min_y + (iy - reach + 0.5) * cell);
    }
  }
  return kept;
}

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t k) {
  while (parent[k] != k) k = parent[k] = parent[parent[k]];
  return k;
}

}  // namespace

PlanOutline plan_outline(const ParticleConstants& particles, const ParticleState& state,
                         const std::vector<std::size_t>& selection, double alpha_radius) {
  PlanOutline outline;
  if (selection.empty()) return outline;
  std::vector<CgalPoint> points;
  points.reserve(selection.size() * (kRimPoints + 1));
  for (const std::size_t i : selection) {
    const double x = state.position[i][0];
    const double y = state.position[i][1];
    const double r = particles.radius[i];
    points.emplace_back(x, y);
    for (int k = 0; k < kRimPoints; ++k) {
      const double angle = 2.0 * std::numbers::pi * k / kRimPoints;
      points.emplace_back(x + r * std::cos(angle), y + r * std::sin(angle));
    }
  }
  std::vector<CgalPoint> hull;
  CGAL::convex_hull_2(points.begin(), points.end(), std::back_inserter(hull));
  outline.convex_hull_area = polygon_area(hull);

  points = thin_interior(points, alpha_radius);
  // The regularized alpha shape straight from the Delaunay triangulation (Edelsbrunner, Kirkpatrick and
  // Seidel 1983, "On the shape of a set of points in the plane", IEEE Trans. Inf. Theory 29): a triangle
  // belongs to it when its circumradius is at most alpha; its boundary is the edges between a triangle in and
  // one out. The same classification as CGAL::Alpha_shape_2 in REGULARIZED mode, without building the whole
  // alpha spectrum, which took ten times as long as the triangulation.
  Delaunay triangulation(points.begin(), points.end());
  const double alpha_squared = alpha_radius * alpha_radius;
  for (auto f = triangulation.all_faces_begin(); f != triangulation.all_faces_end(); ++f) f->info() = -1;
  // Interior faces in the triangulation's own (deterministic) order; components by union-find over shared
  // edges.
  std::vector<Delaunay::Face_handle> faces;
  for (auto f = triangulation.finite_faces_begin(); f != triangulation.finite_faces_end(); ++f) {
    const double radius_squared =
        CGAL::squared_radius(f->vertex(0)->point(), f->vertex(1)->point(), f->vertex(2)->point());
    if (radius_squared > alpha_squared) continue;
    f->info() = static_cast<long>(faces.size());
    faces.push_back(f);
  }
  std::vector<std::size_t> parent(faces.size());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  for (std::size_t k = 0; k < faces.size(); ++k) {
    for (int side = 0; side < 3; ++side) {
      const long neighbour = faces[k]->neighbor(side)->info();
      if (neighbour < 0) continue;
      parent[find_root(parent, k)] = find_root(parent, static_cast<std::size_t>(neighbour));
    }
  }
  struct Component {
    double area = 0.0;
    double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
    bool empty = true;
  };
  std::map<std::size_t, Component> components;
  for (std::size_t k = 0; k < faces.size(); ++k) {
    const auto triangle = triangulation.triangle(faces[k]);
    const double area = std::abs(triangle.area());
    outline.area += area;
    Component& c = components[find_root(parent, k)];
    c.area += area;
    for (int corner = 0; corner < 3; ++corner) {
      const CgalPoint& p = triangle[corner];
      if (c.empty) {
        c.min_x = c.max_x = p.x();
        c.min_y = c.max_y = p.y();
        c.empty = false;
      }
      c.min_x = std::min(c.min_x, p.x());
      c.max_x = std::max(c.max_x, p.x());
      c.min_y = std::min(c.min_y, p.y());
      c.max_y = std::max(c.max_y, p.y());
    }
  }
  const Component* largest = nullptr;
  for (const auto& [root, component] : components) {
    if (largest == nullptr || component.area > largest->area) largest = &component;
  }
  if (largest != nullptr) {
    outline.main_min_x = largest->min_x;
    outline.main_max_x = largest->max_x;
    outline.main_min_y = largest->min_y;
    outline.main_max_y = largest->max_y;
  }

  // Boundary edges chained into loops (a pinch vertex of degree 4 is passed through once per loop).
  std::map<Delaunay::Vertex_handle, std::vector<Delaunay::Vertex_handle>> neighbours;
  std::vector<Delaunay::Vertex_handle> order;
  for (const auto& face : faces) {
    for (int side = 0; side < 3; ++side) {
      if (face->neighbor(side)->info() >= 0) continue;  // an inner edge
      const auto a = face->vertex(Delaunay::cw(side));
      const auto b = face->vertex(Delaunay::ccw(side));
      if (neighbours[a].empty()) order.push_back(a);
      if (neighbours[b].empty()) order.push_back(b);
      neighbours[a].push_back(b);
      neighbours[b].push_back(a);
    }
  }
  for (const auto start : order) {
    if (neighbours[start].empty()) continue;
    std::vector<Point2> loop;
    auto current = start;
    while (!neighbours[current].empty()) {
      loop.push_back({current->point().x(), current->point().y()});
      const auto next = neighbours[current].back();
      neighbours[current].pop_back();
      auto& back = neighbours[next];
      back.erase(std::find(back.begin(), back.end(), current));
      current = next;
    }
    if (loop.size() >= 3) outline.loops.push_back(std::move(loop));
  }
  if (const std::vector<Point2>* outer = outline.outer_loop()) {
    std::vector<CgalPoint> boundary, boundary_hull;
    for (const Point2& p : *outer) boundary.emplace_back(p[0], p[1]);
    CGAL::convex_hull_2(boundary.begin(), boundary.end(), std::back_inserter(boundary_hull));
    outline.outer_perimeter = polygon_perimeter(*outer);
    outline.outer_hull_perimeter = polygon_perimeter(boundary_hull);
  }
  return outline;
}

const std::vector<Point2>* PlanOutline::outer_loop() const {
  const std::vector<Point2>* outer = nullptr;
  for (const auto& loop : loops) {
    if (outer == nullptr || polygon_area(loop) > polygon_area(*outer)) outer = &loop;
  }
  return outer;
}

}  // namespace debrislab::report
