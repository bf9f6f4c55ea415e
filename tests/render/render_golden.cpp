// One golden-image test of a view: renders a small deterministic scene and compares it with golden/<name>.png
// (tests/render/README.md). Registered per image by debrislab_golden_test() in tests/CMakeLists.txt.
//
//   render_golden --scene S --view V [--backend egl|osmesa] --golden PATH --output DIR [--threshold T]
#include "debrislab/render/renderer.hpp"
#include "golden_scenes.hpp"
#include "support/golden_main.hpp"

int main(int argc, char** argv) {
  using namespace debrislab::render;
  return debrislab::test::golden_main(
      argc, argv, "render_golden", {{"--scene", ""}, {"--view", ""}, {"--backend", "egl"}},
      [](const std::map<std::string, std::string>& options) {
        Renderer renderer(parse_gl_backend(options.at("--backend")));
        return golden::render_scene(renderer, options.at("--scene"), options.at("--view"));
      });
}
