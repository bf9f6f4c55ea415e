// Plan outlines (CGAL alpha shapes) and vector export of charts.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <catch2/catch.hpp>

#include "debrislab/render/figures.hpp"
#include "debrislab/render/renderer.hpp"
#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/error.hpp"
#include "golden_scenes.hpp"

using namespace debrislab::render;

namespace {

double polygon_area(const Polygon2& polygon) {
  double twice = 0.0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % polygon.size()];
    twice += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * twice;
}

/// Grid points with spacing `h` inside a disc of radius `r` centred at (cx, cy).
std::vector<Point2> disc(double cx, double cy, double r, double h) {
  std::vector<Point2> points;
  for (double x = -r; x <= r; x += h) {
    for (double y = -r; y <= r; y += h) {
      if (x * x + y * y <= r * r) points.push_back({cx + x, cy + y});
    }
  }
  return points;
}

}  // namespace

TEST_CASE("the plan outline of a filled disc is one polygon of the disc's area", "[render][outline]") {
  const double radius = 0.3;
  const auto polygons = plan_outline(disc(0.0, 1.0, radius, 0.01), 0.03);
  REQUIRE(polygons.size() == 1);
  // The outline runs through the outermost grid points: between the circles of radius r - h and r.
  const double area = std::abs(polygon_area(polygons.front()));
  CHECK(area > M_PI * (radius - 0.01) * (radius - 0.01));
  CHECK(area < M_PI * radius * radius);
  CHECK(polygon_area(polygons.front()) > 0.0);  // counter-clockwise
}

TEST_CASE("two separate heaps give two outlines, the larger first", "[render][outline]") {
  auto points = disc(0.0, 0.0, 0.2, 0.01);
  const auto small = disc(1.0, 0.0, 0.1, 0.01);
  points.insert(points.end(), small.begin(), small.end());
  const auto polygons = plan_outline(points, 0.03);
  REQUIRE(polygons.size() == 2);
  CHECK(std::abs(polygon_area(polygons[0])) > std::abs(polygon_area(polygons[1])));
  const double small_area = std::abs(polygon_area(polygons[1]));
  CHECK(small_area > M_PI * 0.09 * 0.09);  // between the circles of radius r - h and r
  CHECK(small_area < M_PI * 0.1 * 0.1);
  CHECK_THROWS_AS(plan_outline(points, 0.0), debrislab::InputError);
}

TEST_CASE("charts are exported as SVG and PDF through GL2PS", "[render][chart]") {
  const std::filesystem::path dir = std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary";
  std::filesystem::create_directories(dir);
  Renderer renderer(GlBackend::egl);
  const std::string svg = (dir / "gradation.svg").string();
  std::filesystem::remove(svg);
  renderer.export_chart(golden::golden_line_chart("gradation"), golden::golden_size, svg);
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("<svg") != std::string::npos);
  CHECK(text.find("mass passing") != std::string::npos);  // the axis title is text, not pixels
  const std::string pdf = (dir / "timing.pdf").string();
  std::filesystem::remove(pdf);
  renderer.export_chart(golden::golden_bar_chart(), golden::golden_size, pdf);
  std::ifstream pdf_in(pdf, std::ios::binary);
  std::string head(5, '\0');
  pdf_in.read(head.data(), 5);
  CHECK(head == "%PDF-");
  CHECK_THROWS_AS(
      renderer.export_chart(golden::golden_bar_chart(), golden::golden_size, (dir / "x.png").string()),
      debrislab::InputError);
}

TEST_CASE("a contour map draws NaN cells as bare ground and refuses a broken grid", "[render][contour]") {
  Renderer renderer(GlBackend::egl);
  const FlumeGeometry lab = synthetic::paper_flume();
  ThicknessGrid grid = synthetic::mound_thickness(lab, 0.02);
  ThicknessGrid with_nan = grid;
  std::size_t replaced = 0;
  for (double& value : with_nan.thickness) {
    if (value == 0.0) {
      value = std::nan("");
      ++replaced;
    }
  }
  REQUIRE(replaced > 0);
  const Image zeros = renderer.render_contour_map(grid, lab, ContourMapStyle{}, ImageSize{240, 135});
  const Image nans = renderer.render_contour_map(with_nan, lab, ContourMapStyle{}, ImageSize{240, 135});
  CHECK(compare_images(nans, zeros, 0).differing == 0);
  ThicknessGrid broken = grid;
  broken.thickness.pop_back();
  CHECK_THROWS_AS(renderer.render_contour_map(broken, lab, ContourMapStyle{}, ImageSize{240, 135}),
                  debrislab::InputError);
}
