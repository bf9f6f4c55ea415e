// Helpers of the report's writer tests: a fresh scratch folder, and counting the pixels of a PNG.
#pragma once

#include <cairo.h>

#include <filesystem>
#include <functional>
#include <string>

namespace debrislab::report::testing {

/// An empty folder <build>/Testing/Temporary/report/<name>.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "report" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// How many pixels of the PNG at `path` `counts` (r, g, b in 0-255); -1 when it cannot be read.
inline long count_pixels(const std::filesystem::path& path,
                         const std::function<bool(int r, int g, int b)>& counts) {
  cairo_surface_t* image = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(image) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(image);
    return -1;
  }
  const int width = cairo_image_surface_get_width(image);
  const int height = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* pixels = cairo_image_surface_get_data(image);
  long n = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const unsigned char* p = pixels + y * stride + 4 * x;  // ARGB32 / RGB24: B, G, R in memory order
      n += counts(p[2], p[1], p[0]) ? 1 : 0;
    }
  }
  cairo_surface_destroy(image);
  return n;
}

}  // namespace debrislab::report::testing
