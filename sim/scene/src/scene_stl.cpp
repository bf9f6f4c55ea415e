// STL meshes for [[wall]] type = "stl". Both encodings are read; which one a file uses is decided from its
// size, not its first bytes, because many binary exporters start the 80-byte header with "solid" too.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "scene_toml.hpp"

namespace debrislab::sim {

namespace detail {

bool is_degenerate_triangle(const Triangle& triangle) {
  const Vec3 ab = triangle.b - triangle.a;
  const Vec3 ac = triangle.c - triangle.a;
  const Vec3 bc = triangle.c - triangle.b;
  const double longest_squared = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
  constexpr double relative_tolerance = 1e-12;
  return !(ab.cross(ac).norm() > relative_tolerance * longest_squared);
}

}  // namespace detail

namespace {

constexpr std::size_t binary_header_bytes = 80;
constexpr std::size_t binary_facet_bytes = 50;  // normal and 3 vertices as 12 float32, then a uint16

bool is_binary_stl(const std::string& bytes) {
  if (bytes.size() < binary_header_bytes + 4) return false;
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + binary_header_bytes, sizeof count);
  return bytes.size() == binary_header_bytes + 4 + binary_facet_bytes * std::size_t{count};
}

std::vector<Triangle> parse_binary_stl(const std::string& bytes, const std::string& path, double scale) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + binary_header_bytes, sizeof count);
  std::vector<Triangle> triangles;
  triangles.reserve(count);
  for (std::uint32_t facet = 0; facet < count; ++facet) {
    const char* record = bytes.data() + binary_header_bytes + 4 + binary_facet_bytes * facet;
    float values[12];
    std::memcpy(values, record, sizeof values);
    Vec3 corners[3];
    for (int corner = 0; corner < 3; ++corner) {
      for (int axis = 0; axis < 3; ++axis) {
        const float value = values[3 + 3 * corner + axis];
        if (!std::isfinite(value)) {
          throw InputError(fmt::format("{}: binary STL facet #{} has a non-finite coordinate ({})", path,
                                       facet + 1, value));
        }
        corners[corner][axis] = scale * static_cast<double>(value);
      }
    }
    Triangle triangle{corners[0], corners[1], corners[2]};
    if (detail::is_degenerate_triangle(triangle)) {
      throw InputError(
          fmt::format("{}: binary STL facet #{} has zero area: expected three distinct, "
                      "non-collinear vertices",
                      path, facet + 1));
    }
    triangles.push_back(triangle);
  }
  return triangles;
}

std::vector<Triangle> parse_ascii_stl(const std::string& text, const std::string& path, double scale) {
  std::vector<Triangle> triangles;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  bool in_solid = false;
  bool in_facet = false;
  int facet_line = 0;
  std::vector<Vec3> corners;
  const auto fail = [&](std::string_view message) -> void {
    throw InputError(fmt::format("{}:{}: ASCII STL: {}", path, line_number, message));
  };
  while (std::getline(lines, line)) {
    ++line_number;
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword)) continue;
    if (keyword == "solid") {
      if (in_solid) fail("'solid' inside another solid: expected 'endsolid' first");
      in_solid = true;
    } else if (keyword == "endsolid") {
      if (!in_solid || in_facet) fail("'endsolid' without an open solid, or inside a facet");
      in_solid = false;
    } else if (keyword == "facet") {
      if (!in_solid || in_facet) fail("'facet' outside 'solid ... endsolid' or inside another facet");
      in_facet = true;
      facet_line = line_number;
      corners.clear();
    } else if (keyword == "outer" || keyword == "endloop") {
      if (!in_facet) fail(fmt::format("'{}' outside a facet", keyword));
    } else if (keyword == "vertex") {
      if (!in_facet) fail("'vertex' outside a facet");
      Vec3 corner;
      std::string token;
      for (int axis = 0; axis < 3; ++axis) {
        double value = 0.0;
        if (!(words >> token)) fail("'vertex' needs three coordinates");
        try {
          std::size_t used = 0;
          value = std::stod(token, &used);
          if (used != token.size()) throw std::invalid_argument(token);
        } catch (const std::exception&) {
          fail(fmt::format("vertex coordinate '{}' is not a number", token));
        }
        if (!std::isfinite(value)) fail(fmt::format("vertex coordinate '{}' is not finite", token));
        corner[axis] = scale * value;
      }
      if (words >> token) fail(fmt::format("unexpected '{}' after the three vertex coordinates", token));
      corners.push_back(corner);
      if (corners.size() > 3) fail("more than three vertices in one facet: expected triangles");
    } else if (keyword == "endfacet") {
      if (!in_facet) fail("'endfacet' without 'facet'");
      if (corners.size() != 3) {
        fail(fmt::format("facet has {} vertices: expected 3", corners.size()));
      }
      Triangle triangle{corners[0], corners[1], corners[2]};
      if (detail::is_degenerate_triangle(triangle)) {
        throw InputError(
            fmt::format("{}:{}: ASCII STL facet has zero area: expected three distinct, "
                        "non-collinear vertices",
                        path, facet_line));
      }
      triangles.push_back(triangle);
      in_facet = false;
    } else {
      fail(
          fmt::format("unexpected '{}': expected solid, facet, outer loop, vertex, endloop, endfacet or "
                      "endsolid",
                      keyword));
    }
  }
  if (in_solid || in_facet) {
    throw InputError(fmt::format("{}:{}: ASCII STL ends inside a {}: the file is truncated", path,
                                 line_number, in_facet ? "facet" : "solid"));
  }
  return triangles;
}

}  // namespace

std::vector<Triangle> read_stl_file(const std::string& path, double scale) {
  const std::string bytes = detail::read_text_file(path, "STL file");
  std::vector<Triangle> triangles;
  if (is_binary_stl(bytes)) {
    triangles = parse_binary_stl(bytes, path, scale);
  } else {
    const std::size_t first = bytes.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || bytes.compare(first, 5, "solid") != 0) {
      throw InputError(fmt::format(
          "{}: not an STL file: expected ASCII STL (starting with 'solid') or binary STL (80-byte header, "
          "facet count, 50 bytes a facet; {} bytes does not match)",
          path, bytes.size()));
    }
    triangles = parse_ascii_stl(bytes, path, scale);
  }
  if (triangles.empty()) throw InputError(fmt::format("{}: STL file has no facets", path));
  return triangles;
}

}  // namespace debrislab::sim
