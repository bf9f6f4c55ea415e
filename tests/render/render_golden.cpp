// One golden-image test: renders a small deterministic scene and compares it with golden/<name>.png
// by the metric of tests/render/README.md. Registered per image by debrislab_golden_test() in CMakeLists.txt.
//
//   render_golden --scene S --view V --golden PATH --output DIR [--threshold T] [--backend egl|osmesa]
//
// A missing golden writes the output and fails. A failure keeps the actual and the diff image in DIR.
// DEBRISLAB_UPDATE_GOLDEN=1 in the environment writes the golden instead (the documented regeneration).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>

#include <fmt/format.h>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/synthetic.hpp"
#include "golden_scenes.hpp"

namespace fs = std::filesystem;
using namespace debrislab::render;

int main(int argc, char** argv) {
  std::map<std::string, std::string> options = {{"--threshold", fmt::format("{}", golden_default_threshold)},
                                                {"--backend", "egl"}};
  const std::set<std::string> known = {"--scene",  "--view",      "--golden",
                                       "--output", "--threshold", "--backend"};
  for (int i = 1; i < argc; i += 2) {
    if (known.count(argv[i]) == 0 || i + 1 == argc) {
      std::fprintf(stderr,
                   "render_golden: %s %s: expected one of --scene, --view, --golden, --output, --threshold, "
                   "--backend, each with a value\n",
                   argv[i], known.count(argv[i]) == 0 ? "is not an option" : "has no value");
      return 2;
    }
    options[argv[i]] = argv[i + 1];
  }
  for (const char* required : {"--scene", "--view", "--golden", "--output"}) {
    if (options.count(required) == 0) {
      std::fprintf(stderr, "render_golden: missing %s (see the comment at the top of render_golden.cpp)\n",
                   required);
      return 2;
    }
  }
  const std::string golden_path = options["--golden"];
  const fs::path output_dir = options["--output"];
  char* threshold_end = nullptr;
  const double threshold = std::strtod(options["--threshold"].c_str(), &threshold_end);
  if (threshold_end == options["--threshold"].c_str() || *threshold_end != '\0' || !(threshold >= 0.0)) {
    std::fprintf(stderr, "render_golden: --threshold %s: expected a non-negative number\n",
                 options["--threshold"].c_str());
    return 2;
  }
  const std::string name = fs::path(golden_path).stem().string();
  try {
    Renderer renderer(parse_gl_backend(options["--backend"]));
    const Image actual = golden::render_scene(renderer, options["--scene"], options["--view"]);
    fs::create_directories(output_dir);
    const std::string actual_path = (output_dir / (name + ".png")).string();
    const std::string diff_path = (output_dir / (name + ".diff.png")).string();
    const char* update = std::getenv("DEBRISLAB_UPDATE_GOLDEN");
    if (update != nullptr && std::string(update) == "1") {
      write_png(actual, golden_path, png_default_compression);
      std::printf("golden written: %s\n", golden_path.c_str());
      return 0;
    }
    write_png(actual, actual_path, png_default_compression);
    if (!fs::exists(golden_path)) {
      std::fprintf(stderr,
                   "golden %s is missing; the output is in %s. Check it, then copy it there or run "
                   "DEBRISLAB_UPDATE_GOLDEN=1 ctest -L golden (golden/README.md)\n",
                   golden_path.c_str(), actual_path.c_str());
      return 1;
    }
    const Image expected = read_png(golden_path);
    const ImageComparison comparison = compare_images(actual, expected);
    if (!comparison.same_size) {
      std::fprintf(stderr, "%s FAILED: actual %d x %d, golden %d x %d\n  golden %s\n  actual %s\n",
                   name.c_str(), actual.width, actual.height, expected.width, expected.height,
                   golden_path.c_str(), actual_path.c_str());
      return 1;
    }
    std::printf("%s: %zu of %d pixels differ by more than %d levels, error %.5f, threshold %.5f\n",
                name.c_str(), comparison.differing, actual.width * actual.height, golden_channel_tolerance,
                comparison.error, threshold);
    if (comparison.error > threshold) {
      write_png(comparison.diff, diff_path, png_default_compression);
      std::fprintf(stderr, "%s FAILED: error %.5f > threshold %.5f\n  golden %s\n  actual %s\n  diff   %s\n",
                   name.c_str(), comparison.error, threshold, golden_path.c_str(), actual_path.c_str(),
                   diff_path.c_str());
      return 1;
    }
    fs::remove(actual_path);
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), error.what());
    return 1;
  }
}
