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
