// RGB images, PNG and animated PNG files, and the golden-image comparison.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace debrislab::render {

/// An 8-bit RGB image, rows from top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 bytes

  std::uint8_t* pixel(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const std::uint8_t* pixel(int x, int y) const {
    return &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
  }
};

/// The images tiled `columns` to a row, each shrunk `shrink` times by averaging shrink x shrink blocks, with
/// a white gutter of `gutter` pixels between and around them: a figure panel like the paper's Fig. 3 and 11.
/// The images must all be of one size (RunError otherwise).
Image compose_panel(const std::vector<Image>& images, int columns, int shrink, int gutter = 8);

/// zlib levels for PNG: 1 writes a 1080p frame several times faster than 6 for a file ~20% larger.
inline constexpr int png_fast_compression = 1;
inline constexpr int png_default_compression = 6;

/// Writes `image` as an 8-bit RGB PNG (the renderer's own writer, on zlib). Throws RunError on I/O failure.
void write_png(const Image& image, const std::string& path, int compression_level = png_default_compression);
/// Reads an 8-bit RGB or RGBA PNG (alpha dropped). Throws InputError naming the path.
Image read_png(const std::string& path);

/// Writes an animated PNG (APNG, which browsers play natively) frame by frame, so a long high-speed
/// sequence never sits in memory. Viewers without APNG support show the first frame.
class AnimatedPngWriter {
 public:
  /// `frames_per_second` sets each frame's delay; `frame_count` must be known up front (acTL chunk).
  AnimatedPngWriter(const std::string& path, int width, int height, int frame_count, double frames_per_second,
                    int compression_level = png_fast_compression);
  ~AnimatedPngWriter();
  AnimatedPngWriter(const AnimatedPngWriter&) = delete;
  AnimatedPngWriter& operator=(const AnimatedPngWriter&) = delete;
  /// Appends one frame of the size given to the constructor.
  void add_frame(const Image& frame);
  /// Writes the end of the file; throws RunError if fewer frames than announced were added.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The golden-image metric (tests/render/README.md): a pixel differs when any channel differs by more
/// than `channel_tolerance` levels; the error is the share of differing pixels.
struct ImageComparison {
  bool same_size = false;
  double error = 1.0;         ///< share of differing pixels, 0..1 (1 when the sizes differ)
  std::size_t differing = 0;  ///< number of differing pixels
  Image diff;                 ///< the golden dimmed to grey, differing pixels in red
};

inline constexpr int golden_channel_tolerance = 16;
/// The one default threshold of the golden tests: at most 0.5% of the pixels may differ. It absorbs the
/// 0.07-0.12% of pixels llvmpipe draws differently on a CPU without AVX (docs/rendering.md).
inline constexpr double golden_default_threshold = 0.005;

/// Compares `actual` with `expected` by the golden metric.
ImageComparison compare_images(const Image& actual, const Image& expected,
                               int channel_tolerance = golden_channel_tolerance);

}  // namespace debrislab::render
