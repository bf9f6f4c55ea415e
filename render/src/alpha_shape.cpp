// Plan outlines as CGAL 2D alpha shapes (CGAL manual, "2D Alpha Shapes"): the regularised shape of the
// points for a disc of radius alpha_radius, its boundary edges chained into closed polygons.
#include <CGAL/Alpha_shape_2.h>
#include <CGAL/Alpha_shape_face_base_2.h>
#include <CGAL/Alpha_shape_vertex_base_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "debrislab/render/figures.hpp"
#include "debrislab/sim/error.hpp"

namespace debrislab::render {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Alpha_shape_vertex_base_2<Kernel>;
using FaceBase = CGAL::Alpha_shape_face_base_2<Kernel>;
using Storage = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Triangulation = CGAL::Delaunay_triangulation_2<Kernel, Storage>;
using AlphaShape = CGAL::Alpha_shape_2<Triangulation>;

double signed_area(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % polygon.size()];
    twice += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * twice;
}

}  // namespace

std::vector<Polygon2> plan_outline(const std::vector<Point2>& points, double alpha_radius) {
  if (!(alpha_radius > 0.0)) {
    throw InputError(fmt::format("plan outline alpha radius {} m: expected a positive radius", alpha_radius));
  }
  if (points.size() < 3) return {};
  std::vector<Kernel::Point_2> input;
  input.reserve(points.size());
  for (const Point2& p : points) input.emplace_back(p[0], p[1]);
  AlphaShape shape(input.begin(), input.end(), alpha_radius * alpha_radius, AlphaShape::REGULARIZED);

  // Directed boundary edges, keyed by their start point (ordered map: deterministic walk).
  std::multimap<Point2, Point2> next;
  for (auto edge = shape.alpha_shape_edges_begin(); edge != shape.alpha_shape_edges_end(); ++edge) {
    if (shape.classify(*edge) != AlphaShape::REGULAR) continue;
    // Orient each edge with the interior face on its left, so polygons chain head to tail.
    auto face = edge->first;
    int index = edge->second;
    if (shape.classify(face) != AlphaShape::INTERIOR) {
      const auto opposite = face->neighbor(index);
      index = shape.tds().mirror_index(face, index);
      face = opposite;
    }
    const auto& a = face->vertex(Triangulation::ccw(index))->point();
    const auto& b = face->vertex(Triangulation::cw(index))->point();
    next.emplace(Point2{a.x(), a.y()}, Point2{b.x(), b.y()});
  }
  std::vector<Polygon2> polygons;
  while (!next.empty()) {
    Polygon2 polygon;
    const Point2 start = next.begin()->first;
    Point2 at = start;
    while (true) {
      auto edge = next.find(at);
      if (edge == next.end()) break;
      polygon.push_back(at);
      at = edge->second;
      next.erase(edge);
      if (at == start) break;
    }
    if (polygon.size() >= 3) polygons.push_back(std::move(polygon));
  }
  std::sort(polygons.begin(), polygons.end(), [](const Polygon2& a, const Polygon2& b) {
    const double area_a = std::abs(signed_area(a));
    const double area_b = std::abs(signed_area(b));
    if (area_a != area_b) return area_a > area_b;
    return a.front() < b.front();  // total tie-break
  });
  return polygons;
}

}  // namespace debrislab::render
