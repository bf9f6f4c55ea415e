// PNG and APNG writing on zlib (the APNG chunks follow the APNG 1.0 specification,
// https://wiki.mozilla.org/APNG_Specification), PNG reading through VTK, and the golden metric.
#include "debrislab/render/image.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"

namespace debrislab::render {
namespace {

void put_u32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  out.push_back(static_cast<std::uint8_t>(value >> 24));
  out.push_back(static_cast<std::uint8_t>(value >> 16));
  out.push_back(static_cast<std::uint8_t>(value >> 8));
  out.push_back(static_cast<std::uint8_t>(value));
}

void put_u16(std::vector<std::uint8_t>& out, std::uint16_t value) {
  out.push_back(static_cast<std::uint8_t>(value >> 8));
  out.push_back(static_cast<std::uint8_t>(value));
}

/// Writes length, type, data and CRC of one chunk.
void write_chunk(std::FILE* file, const std::string& path, const char type[4], const std::uint8_t* data,
                 std::size_t size) {
  std::vector<std::uint8_t> head;
  put_u32(head, static_cast<std::uint32_t>(size));
  head.insert(head.end(), type, type + 4);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32(crc, head.data() + 4, 4);
  if (size > 0) crc = crc32_z(crc, data, size);
  std::vector<std::uint8_t> tail;
  put_u32(tail, static_cast<std::uint32_t>(crc));
  errno = 0;
  const bool ok = std::fwrite(head.data(), 1, head.size(), file) == head.size() &&
                  (size == 0 || std::fwrite(data, 1, size, file) == size) &&
                  std::fwrite(tail.data(), 1, tail.size(), file) == tail.size();
  if (!ok) {
    throw RunError(fmt::format("cannot write PNG image {}: {}", path,
                               errno != 0 ? std::strerror(errno) : "the write failed"));
  }
}

/// Filters every row (choosing None, Sub or Up by the smallest sum of absolute residuals, the usual
/// heuristic of the PNG specification section 12.8) and deflates the result.
std::vector<std::uint8_t> compress_image(const Image& image, int level) {
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  std::vector<std::uint8_t> filtered((stride + 1) * image.height);
  std::vector<std::uint8_t> sub(stride);
  std::vector<std::uint8_t> up(stride);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* row = image.rgb.data() + y * stride;
    const std::uint8_t* previous = y > 0 ? row - stride : nullptr;
    std::uint64_t cost_none = 0;
    std::uint64_t cost_sub = 0;
    std::uint64_t cost_up = 0;
    for (std::size_t i = 0; i < stride; ++i) {
      sub[i] = static_cast<std::uint8_t>(row[i] - (i >= 3 ? row[i - 3] : 0));
      up[i] = static_cast<std::uint8_t>(row[i] - (previous != nullptr ? previous[i] : 0));
      cost_none += std::min<int>(row[i], 256 - row[i]);
      cost_sub += std::min<int>(sub[i], 256 - sub[i]);
      cost_up += std::min<int>(up[i], 256 - up[i]);
    }
    std::uint8_t* out = filtered.data() + y * (stride + 1);
    const std::uint8_t* chosen = row;
    out[0] = 0;
    if (cost_sub < cost_none && cost_sub <= cost_up) {
      out[0] = 1;
      chosen = sub.data();
    } else if (cost_up < cost_none) {
      out[0] = 2;
      chosen = up.data();
    }
    std::memcpy(out + 1, chosen, stride);
  }
  uLongf size = compressBound(filtered.size());
  std::vector<std::uint8_t> deflated(size);
  if (compress2(deflated.data(), &size, filtered.data(), filtered.size(), level) != Z_OK) {
    throw RunError("zlib failed to compress a PNG image");
  }
  deflated.resize(size);
  return deflated;
}

void check_image(const Image& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw RunError(fmt::format("cannot write {}: image of {} x {} pixels holds {} bytes, expected w * h * 3",
                               path, image.width, image.height, image.rgb.size()));
  }
}

constexpr std::array<std::uint8_t, 8> png_signature = {137, 80, 78, 71, 13, 10, 26, 10};

void write_header(std::FILE* file, const std::string& path, int width, int height) {
  if (std::fwrite(png_signature.data(), 1, png_signature.size(), file) != png_signature.size()) {
    throw RunError(fmt::format("cannot write PNG file {}", path));
  }
  std::vector<std::uint8_t> ihdr;
  put_u32(ihdr, static_cast<std::uint32_t>(width));
  put_u32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, truecolour RGB, deflate, adaptive filter, no interlace
  write_chunk(file, path, "IHDR", ihdr.data(), ihdr.size());
}

}  // namespace

Image compose_panel(const std::vector<Image>& images, int columns, int shrink, int gutter) {
  if (images.empty() || columns < 1 || shrink < 1 || gutter < 0)
    throw RunError("compose_panel: expected images, at least one column and a positive shrink factor");
  const int width = images.front().width / shrink;
  const int height = images.front().height / shrink;
  for (const Image& image : images) {
    if (image.width != images.front().width || image.height != images.front().height)
      throw RunError(fmt::format("compose_panel: images of {}x{} and {}x{} pixels (expected one size)",
                                 images.front().width, images.front().height, image.width, image.height));
  }
  const int count = static_cast<int>(images.size());
  const int used_columns = std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  Image panel;
  panel.width = used_columns * width + (used_columns + 1) * gutter;
  panel.height = rows * height + (rows + 1) * gutter;
  panel.rgb.assign(static_cast<std::size_t>(panel.width) * panel.height * 3, 255);
  for (int k = 0; k < count; ++k) {
    const Image& image = images[static_cast<std::size_t>(k)];
    const int left = gutter + (k % columns) * (width + gutter);
    const int top = gutter + (k / columns) * (height + gutter);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        for (int c = 0; c < 3; ++c) {
          int sum = 0;
          for (int dy = 0; dy < shrink; ++dy) {
            for (int dx = 0; dx < shrink; ++dx) sum += image.pixel(x * shrink + dx, y * shrink + dy)[c];
          }
          panel.pixel(left + x, top + y)[c] =
              static_cast<std::uint8_t>((sum + shrink * shrink / 2) / (shrink * shrink));
        }
      }
    }
  }
  return panel;
}

void write_png(const Image& image, const std::string& path, int compression_level) {
  check_image(image, path);
  const std::vector<std::uint8_t> deflated = compress_image(image, compression_level);
  OutputFile output(path, "PNG image");
  std::FILE* file = open_output(output);
  try {
    write_header(file, path, image.width, image.height);
    write_chunk(file, path, "IDAT", deflated.data(), deflated.size());
    write_chunk(file, path, "IEND", nullptr, 0);
  } catch (...) {
    std::fclose(file);
    throw;
  }
  close_output(output, file);
  output.commit();
}

Image read_png(const std::string& path) {
  vtkNew<vtkPNGReader> reader;
  if (reader->CanReadFile(path.c_str()) == 0) {
    throw InputError(fmt::format("{}: not a readable PNG file", path));
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkImageData* data = reader->GetOutput();
  const int* dims = data->GetDimensions();
  const int components = data->GetNumberOfScalarComponents();
  if (data->GetScalarType() != VTK_UNSIGNED_CHAR || components < 3) {
    throw InputError(fmt::format("{}: expected an 8-bit RGB or RGBA PNG, found {} components of type {}",
                                 path, components, data->GetScalarTypeAsString()));
  }
  Image image;
  image.width = dims[0];
  image.height = dims[1];
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  const auto* source = static_cast<const std::uint8_t*>(data->GetScalarPointer());
  for (int y = 0; y < image.height; ++y) {
    // VTK's first row is the bottom one.
    const std::uint8_t* row =
        source + static_cast<std::size_t>(image.height - 1 - y) * image.width * components;
    for (int x = 0; x < image.width; ++x) {
      std::memcpy(image.pixel(x, y), row + static_cast<std::size_t>(x) * components, 3);
    }
  }
  return image;
}

struct AnimatedPngWriter::Impl {
  explicit Impl(const std::string& path) : path(path), output(path, "animated PNG") {}
  std::string path;
  OutputFile output;  // renamed into place by finish(): an animation cut short leaves none
  std::FILE* file = nullptr;
  int width = 0;
  int height = 0;
  int frame_count = 0;
  int frames_written = 0;
  std::uint32_t sequence = 0;  // shared by fcTL and fdAT chunks
  std::uint16_t delay_numerator = 1;
  std::uint16_t delay_denominator = 179;
  int compression_level = png_fast_compression;
};

AnimatedPngWriter::AnimatedPngWriter(const std::string& path, int width, int height, int frame_count,
                                     double frames_per_second, int compression_level)
    : impl_(std::make_unique<Impl>(path)) {
  if (frame_count < 1 || width < 1 || height < 1 || !(frames_per_second > 0.0)) {
    throw RunError(
        fmt::format("animated PNG {}: need at least one frame of positive size at a positive rate, "
                    "got {} frames of {} x {} at {} fps",
                    path, frame_count, width, height, frames_per_second));
  }
  impl_->width = width;
  impl_->height = height;
  impl_->frame_count = frame_count;
  impl_->compression_level = compression_level;
  // The delay is a fraction of 16-bit integers: 1/179 s is exact for the high-speed camera.
  const double rounded = std::round(frames_per_second);
  if (std::abs(frames_per_second - rounded) < 1e-9 && rounded <= 65535.0) {
    impl_->delay_numerator = 1;
    impl_->delay_denominator = static_cast<std::uint16_t>(rounded);
  } else {
    impl_->delay_numerator =
        static_cast<std::uint16_t>(std::clamp(std::round(1000.0 / frames_per_second), 1.0, 65535.0));
    impl_->delay_denominator = 1000;
  }
  impl_->file = open_output(impl_->output);
  write_header(impl_->file, path, width, height);
  std::vector<std::uint8_t> actl;
  put_u32(actl, static_cast<std::uint32_t>(frame_count));
  put_u32(actl, 0);  // loop forever
  write_chunk(impl_->file, path, "acTL", actl.data(), actl.size());
}

AnimatedPngWriter::~AnimatedPngWriter() {
  if (impl_ && impl_->file != nullptr) std::fclose(impl_->file);
}

void AnimatedPngWriter::add_frame(const Image& frame) {
  Impl& s = *impl_;
  if (s.file == nullptr) throw RunError(fmt::format("animated PNG {} is already finished", s.path));
  if (frame.width != s.width || frame.height != s.height) {
    throw RunError(fmt::format("animated PNG {}: frame {} is {} x {}, the animation is {} x {}", s.path,
                               s.frames_written, frame.width, frame.height, s.width, s.height));
  }
  if (s.frames_written >= s.frame_count) {
    throw RunError(fmt::format("animated PNG {}: more than the announced {} frames", s.path, s.frame_count));
  }
  check_image(frame, s.path);
  std::vector<std::uint8_t> fctl;
  put_u32(fctl, s.sequence++);
  put_u32(fctl, static_cast<std::uint32_t>(s.width));
  put_u32(fctl, static_cast<std::uint32_t>(s.height));
  put_u32(fctl, 0);
  put_u32(fctl, 0);
  put_u16(fctl, s.delay_numerator);
  put_u16(fctl, s.delay_denominator);
  fctl.push_back(0);  // dispose: none
  fctl.push_back(0);  // blend: source
  write_chunk(s.file, s.path, "fcTL", fctl.data(), fctl.size());
  const std::vector<std::uint8_t> deflated = compress_image(frame, s.compression_level);
  if (s.frames_written == 0) {
    // The first frame is the default image, so a viewer without APNG support shows it.
    write_chunk(s.file, s.path, "IDAT", deflated.data(), deflated.size());
  } else {
    std::vector<std::uint8_t> fdat;
    fdat.reserve(deflated.size() + 4);
    put_u32(fdat, s.sequence++);
    fdat.insert(fdat.end(), deflated.begin(), deflated.end());
    write_chunk(s.file, s.path, "fdAT", fdat.data(), fdat.size());
  }
  ++s.frames_written;
}

void AnimatedPngWriter::finish() {
  Impl& s = *impl_;
  if (s.file == nullptr) return;
  if (s.frames_written != s.frame_count) {
    throw RunError(fmt::format("animated PNG {}: {} frames announced, {} added", s.path, s.frame_count,
                               s.frames_written));
  }
  write_chunk(s.file, s.path, "IEND", nullptr, 0);
  std::FILE* file = s.file;
  s.file = nullptr;
  close_output(s.output, file);
  s.output.commit();
}

ImageComparison compare_images(const Image& actual, const Image& expected, int channel_tolerance) {
  ImageComparison result;
  result.same_size = actual.width == expected.width && actual.height == expected.height;
  if (!result.same_size) return result;
  result.diff.width = expected.width;
  result.diff.height = expected.height;
  result.diff.rgb.resize(expected.rgb.size());
  for (int y = 0; y < expected.height; ++y) {
    for (int x = 0; x < expected.width; ++x) {
      const std::uint8_t* a = actual.pixel(x, y);
      const std::uint8_t* e = expected.pixel(x, y);
      std::uint8_t* d = result.diff.pixel(x, y);
      int largest = 0;
      for (int c = 0; c < 3; ++c) largest = std::max(largest, std::abs(int{a[c]} - int{e[c]}));
      if (largest > channel_tolerance) {
        ++result.differing;
        d[0] = 255;
        d[1] = 0;
        d[2] = 0;
      } else {
        // Golden in light grey, so the red differences stand out.
        const auto grey = static_cast<std::uint8_t>(160 + (e[0] + e[1] + e[2]) / 3 * 95 / 255);
        d[0] = d[1] = d[2] = grey;
      }
    }
  }
  result.error =
      static_cast<double>(result.differing) / (static_cast<double>(expected.width) * expected.height);
  return result;
}

}  // namespace debrislab::render
