// The report's charts: the contour map's input checks and empty cells, and the PNG resolution.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "debrislab/render/image.hpp"
#include "debrislab/report/charts.hpp"
#include "debrislab/sim/error.hpp"
#include "scratch.hpp"
#include "synthetic.hpp"

using namespace debrislab::report;
namespace fs = std::filesystem;

namespace {

// A cone of deposit round the chute's axis on the valley's grid; cells outside it hold `empty`.
ThicknessGrid cone(const LabGeometry& geometry, double empty) {
  ThicknessGrid grid;
  grid.x0 = -geometry.crest_half_width();
  grid.cell = 0.02;
  grid.nx = static_cast<int>(std::lround(2.0 * geometry.crest_half_width() / grid.cell));
  grid.ny = static_cast<int>(std::lround(geometry.flume.valley_length / grid.cell));
  for (int iy = 0; iy < grid.ny; ++iy) {
    for (int ix = 0; ix < grid.nx; ++ix) {
      const double r = std::hypot(grid.x_centre(ix), grid.y_centre(iy) - geometry.flume.chute_centre_y);
      grid.thickness.push_back(r < 0.3 ? 0.2 * (1.0 - r / 0.3) : empty);
    }
  }
  return grid;
}

}  // namespace

TEST_CASE("a contour map draws cells without deposit alike, NaN or zero, and refuses a broken grid",
          "[report][charts]") {
  const fs::path dir = testing::scratch("contour");
  const LabGeometry geometry = testing::paper_geometry();
  const Figure zeros =
      draw_thickness_map(cone(geometry, 0.0), geometry, "t", (dir / "zeros").string(), 800, 400);
  const Figure nans =
      draw_thickness_map(cone(geometry, std::nan("")), geometry, "t", (dir / "nans").string(), 800, 400);
  const debrislab::render::Image a = debrislab::render::read_png(zeros.png_path);
  CHECK(debrislab::render::compare_images(a, debrislab::render::read_png(nans.png_path), 0).differing == 0);
  CHECK(fs::is_regular_file(zeros.vector_path));
  CHECK_THAT(zeros.caption, Catch::Contains("contours every 20 mm"));  // 0.2 m thick: a step of 20 mm
  // The deposit is drawn: the map is not all background.
  const debrislab::render::Image blank = [&] {
    ThicknessGrid none = cone(geometry, 0.0);
    for (double& t : none.thickness) t = 0.0;
    return debrislab::render::read_png(
        draw_thickness_map(none, geometry, "t", (dir / "none").string(), 800, 400).png_path);
  }();
  CHECK(debrislab::render::compare_images(a, blank, 0).differing > 10000);
  ThicknessGrid broken = cone(geometry, 0.0);
  broken.thickness.pop_back();
  CHECK_THROWS_WITH(draw_thickness_map(broken, geometry, "t", (dir / "broken").string(), 800, 400),
                    Catch::Contains("expected at least 2 x 2 cells of positive size and nx * ny values"));
  CHECK_FALSE(fs::exists(dir / "broken.png"));
}

TEST_CASE("a chart's PNG has dpi / 96 pixels a point, and its SVG is the same at any dpi",
          "[report][charts]") {
  const fs::path dir = testing::scratch("dpi");
  const LineChart chart{"c", "x", "y", {{"a", {0.0, 1.0, 2.0}, {0.0, 1.0, 0.5}}}, {}, false, false};
  const Figure screen = draw_line_chart(chart, (dir / "screen").string(), 600, 300);
  const Figure print = draw_line_chart(chart, (dir / "print").string(), 600, 300, 288.0);
  const debrislab::render::Image small = debrislab::render::read_png(screen.png_path);
  const debrislab::render::Image large = debrislab::render::read_png(print.png_path);
  CHECK(small.width == 600);
  CHECK(small.height == 300);
  CHECK(large.width == 1800);
  CHECK(large.height == 900);
  CHECK(fs::file_size(screen.vector_path) == fs::file_size(print.vector_path));
  CHECK_THROWS_AS(draw_line_chart(chart, (dir / "bad").string(), 600, 300, 0.0), debrislab::InputError);
}
