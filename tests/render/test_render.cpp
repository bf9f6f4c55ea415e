// The renderer: both GL backends, colours and framing of a view, error messages.
#include <cstdlib>
#include <string>

#include <catch2/catch.hpp>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/error.hpp"
#include "golden_scenes.hpp"

using namespace debrislab::render;

namespace {

/// Pixels that are not the white background.
std::size_t count_drawn_pixels(const Image& image) {
  std::size_t drawn = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const auto* p = image.pixel(x, y);
      if (p[0] < 250 || p[1] < 250 || p[2] < 250) ++drawn;
    }
  }
  return drawn;
}

Image render_deposit_top(GlBackend backend) {
  Renderer renderer(backend);
  return golden::render_scene(renderer, "deposit", "top");
}

}  // namespace

TEST_CASE("EGL and OSMesa render one scene to identical pixels", "[render][backend]") {
  // The renderers live one after the other: GLEW's entry points are process-wide (docs/rendering.md).
  const Image egl = render_deposit_top(GlBackend::egl);
  const Image osmesa = render_deposit_top(GlBackend::osmesa);
  REQUIRE(egl.width == 480);
  REQUIRE(egl.height == 270);
  // A black or empty image would also be "identical": require a real drawing first.
  REQUIRE(count_drawn_pixels(egl) > 480 * 270 / 10);
  const ImageComparison comparison = compare_images(osmesa, egl, 0);
  REQUIRE(comparison.same_size);
  CHECK(comparison.differing == 0);
}

TEST_CASE("a sphere lands at the framed centre in the colour of its diameter", "[render][view]") {
  Renderer renderer(GlBackend::egl);
  const FlumeGeometry lab = synthetic::paper_flume();
  SceneStyle style;
  style.show_legend = false;
  style.show_time = false;
  style.show_scale_bar = false;
  style.min_diameter_mm = 100.0;
  style.max_diameter_mm = 1000.0;
  // The top view is centred on x = 0 and the valley's middle, y = 1.25.
  ParticleSet one;
  one.position = {{0.0, lab.valley_length / 2.0, 0.3}};
  one.radius = {0.05};  // d = 100 mm: the low end of the map, viridis' dark purple (0x44, 0x01, 0x54)
  Image image = renderer.render_view(one, FacetSet{}, &lab, View::top, style, ImageSize{480, 270});
  const auto* centre = image.pixel(240, 135);
  CHECK(centre[2] > centre[1]);  // purple: blue above green
  CHECK(centre[0] > centre[1]);  // and red above green
  CHECK(centre[1] < 60);
  one.radius = {0.5};  // d = 1000 mm: the high end, yellow (0xFD, 0xE7, 0x25)
  image = renderer.render_view(one, FacetSet{}, &lab, View::top, style, ImageSize{480, 270});
  centre = image.pixel(240, 135);
  CHECK(centre[0] > 150);
  CHECK(centre[1] > 150);
  CHECK(centre[2] < 100);
  // Far from the sphere the background stays white.
  const auto* corner = image.pixel(5, 5);
  CHECK((corner[0] == 255 && corner[1] == 255 && corner[2] == 255));
}

TEST_CASE("the side view puts the landslide bank on the left", "[render][view]") {
  Renderer renderer(GlBackend::egl);
  const FlumeGeometry lab = synthetic::paper_flume();
  SceneStyle style;
  style.show_legend = false;
  style.show_time = false;
  style.show_scale_bar = false;
  ParticleSet near_bank;  // one sphere on the landslide (near, x < 0) bank
  near_bank.position = {{-0.2, lab.chute_centre_y, 0.25}};
  near_bank.radius = {0.04};
  const Image image =
      renderer.render_view(near_bank, FacetSet{}, &lab, View::side, style, ImageSize{480, 270});
  std::size_t left = 0;
  std::size_t right = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (image.pixel(x, y)[0] < 250) (x < image.width / 2 ? left : right) += 1;
    }
  }
  CHECK(left > 50);
  CHECK(right == 0);
}

TEST_CASE("a missing Mesa library is reported with its Debian package", "[render][backend]") {
  ::setenv("DEBRISLAB_OSMESA_LIBRARY", "/nonexistent/libOSMesa.so.8", 1);
  try {
    Renderer renderer(GlBackend::osmesa);
    ::unsetenv("DEBRISLAB_OSMESA_LIBRARY");
    FAIL("a renderer was created without libOSMesa");
  } catch (const debrislab::RunError& error) {
    ::unsetenv("DEBRISLAB_OSMESA_LIBRARY");
    const std::string message = error.what();
    CHECK(message.find("libosmesa6") != std::string::npos);
    CHECK(message.find("/nonexistent/libOSMesa.so.8") != std::string::npos);
  }
  ::setenv("DEBRISLAB_EGL_LIBRARY", "/nonexistent/libEGL.so.1", 1);
  try {
    Renderer renderer(GlBackend::egl);
    ::unsetenv("DEBRISLAB_EGL_LIBRARY");
    FAIL("a renderer was created without libEGL");
  } catch (const debrislab::RunError& error) {
    ::unsetenv("DEBRISLAB_EGL_LIBRARY");
    CHECK(std::string(error.what()).find("libegl1") != std::string::npos);
  }
}

TEST_CASE("bad names and inconsistent inputs are input errors", "[render]") {
  CHECK_THROWS_AS(parse_gl_backend("vulkan"), debrislab::InputError);
  CHECK(parse_gl_backend("osmesa") == GlBackend::osmesa);
  CHECK_THROWS_AS(parse_view("front"), debrislab::InputError);
  CHECK(parse_view("highspeed") == View::highspeed);
  Renderer renderer(GlBackend::egl);
  ParticleSet broken;
  broken.position = {{0, 0, 0}, {1, 1, 1}};
  broken.radius = {0.01};
  CHECK_THROWS_AS(
      renderer.render_view(broken, FacetSet{}, nullptr, View::top, SceneStyle{}, ImageSize{64, 36}),
      debrislab::InputError);
}
