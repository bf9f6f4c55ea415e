// The driver of one golden-image test (tests/render/README.md gives the protocol): draws an image, compares
// it with golden/<name>.png, and says how far apart they are.
//
//   <program> <its own options> --golden PATH --output DIR [--threshold T]
//
// A missing golden writes the output and fails. A failure keeps the actual and the diff image in DIR.
// DEBRISLAB_UPDATE_GOLDEN=1 in the environment writes the golden instead (the documented regeneration).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>

#include <fmt/format.h>

#include "debrislab/render/image.hpp"

namespace debrislab::test {

/// Draws the image to compare from the options given (`defaults` filled in for those left out).
using DrawGolden = std::function<render::Image(const std::map<std::string, std::string>& options)>;

/// The whole test: parses `argv` (the driver's own options are the keys of `own`, each with its default, ""
/// when required), draws, compares; returns the exit code (0 pass, 1 fail, 2 bad command line).
inline int golden_main(int argc, char** argv, const char* program,
                       const std::map<std::string, std::string>& own, const DrawGolden& draw) {
  namespace fs = std::filesystem;
  using namespace debrislab::render;
  std::map<std::string, std::string> options = own;
  options["--threshold"] = fmt::format("{}", golden_default_threshold);
  std::set<std::string> known = {"--golden", "--output", "--threshold"};
  for (const auto& [key, value] : own) known.insert(key);
  std::string names;
  for (const std::string& key : known) names += (names.empty() ? "" : ", ") + key;
  for (int i = 1; i < argc; i += 2) {
    if (known.count(argv[i]) == 0 || i + 1 == argc) {
      std::fprintf(stderr, "%s: %s %s: expected one of %s, each with a value\n", program, argv[i],
                   known.count(argv[i]) == 0 ? "is not an option" : "has no value", names.c_str());
      return 2;
    }
    options[argv[i]] = argv[i + 1];
  }
  for (const std::string& key : known) {
    if (options[key].empty()) {
      std::fprintf(stderr, "%s: missing %s (tests/support/golden_main.hpp)\n", program, key.c_str());
      return 2;
    }
  }
  const std::string golden_path = options["--golden"];
  const fs::path output_dir = options["--output"];
  char* threshold_end = nullptr;
  const double threshold = std::strtod(options["--threshold"].c_str(), &threshold_end);
  if (threshold_end == options["--threshold"].c_str() || *threshold_end != '\0' || !(threshold >= 0.0)) {
    std::fprintf(stderr, "%s: --threshold %s: expected a non-negative number\n", program,
                 options["--threshold"].c_str());
    return 2;
  }
  const std::string name = fs::path(golden_path).stem().string();
  try {
    fs::create_directories(output_dir);
    const Image actual = draw(options);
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

}  // namespace debrislab::test
