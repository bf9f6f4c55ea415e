// PNG and APNG files written by the renderer's own zlib writer, and the golden metric.
#include <zlib.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "debrislab/render/image.hpp"

using namespace debrislab::render;

namespace {

Image gradient(int width, int height, int seed) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      auto* p = image.pixel(x, y);
      p[0] = static_cast<std::uint8_t>(x * 3 + seed);
      p[1] = static_cast<std::uint8_t>(y * 5);
      p[2] = static_cast<std::uint8_t>((x * y + seed * 7) % 256);
    }
  }
  return image;
}

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / name).string();
}

struct Chunk {
  std::string type;
  std::vector<std::uint8_t> data;
  bool crc_ok = false;
};

std::uint32_t be32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

std::vector<Chunk> read_chunks(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  std::vector<Chunk> chunks;
  std::size_t at = 8;
  while (at + 12 <= bytes.size()) {
    const std::uint32_t length = be32(&bytes[at]);
    Chunk chunk;
    chunk.type.assign(reinterpret_cast<const char*>(&bytes[at + 4]), 4);
    chunk.data.assign(bytes.begin() + static_cast<long>(at + 8),
                      bytes.begin() + static_cast<long>(at + 8 + length));
    const uLong crc = crc32(0L, &bytes[at + 4], 4 + length);
    chunk.crc_ok = crc == be32(&bytes[at + 8 + length]);
    chunks.push_back(chunk);
    at += 12 + length;
  }
  return chunks;
}

}  // namespace

TEST_CASE("a PNG reads back to the same pixels at every compression level", "[render][png]") {
  std::filesystem::create_directories(temp_path(""));
  const Image image = gradient(67, 41, 3);
  for (int level : {0, png_fast_compression, png_default_compression, 9}) {
    const std::string path = temp_path("roundtrip.png");
    write_png(image, path, level);
    const Image back = read_png(path);
    REQUIRE(back.width == image.width);
    REQUIRE(back.height == image.height);
    CHECK(back.rgb == image.rgb);
  }
}

TEST_CASE("an animated PNG holds every frame in APNG chunks with valid checksums", "[render][png]") {
  std::filesystem::create_directories(temp_path(""));
  const std::string path = temp_path("animation.png");
  AnimatedPngWriter writer(path, 32, 20, 3, 179.0);
  for (int frame = 0; frame < 3; ++frame) writer.add_frame(gradient(32, 20, frame * 40));
  writer.finish();
  const std::vector<Chunk> chunks = read_chunks(path);
  REQUIRE(chunks.size() == 1 + 1 + 3 + 1 + 2 + 1);  // IHDR acTL (fcTL IDAT) (fcTL fdAT)x2 IEND
  CHECK(chunks.front().type == "IHDR");
  CHECK(chunks[1].type == "acTL");
  CHECK(be32(chunks[1].data.data()) == 3);
  CHECK(chunks.back().type == "IEND");
  std::vector<std::uint32_t> sequence;
  int fctl = 0;
  for (const Chunk& chunk : chunks) {
    CHECK(chunk.crc_ok);
    if (chunk.type == "fcTL") {
      ++fctl;
      sequence.push_back(be32(chunk.data.data()));
      CHECK(chunk.data[20] * 256 + chunk.data[21] == 1);  // delay 1 / 179 s
      CHECK(chunk.data[22] * 256 + chunk.data[23] == 179);
    }
    if (chunk.type == "fdAT") sequence.push_back(be32(chunk.data.data()));
  }
  CHECK(fctl == 3);
  CHECK(sequence == std::vector<std::uint32_t>{0, 1, 2, 3, 4});
  // A reader without APNG support sees the first frame.
  CHECK(read_png(path).rgb == gradient(32, 20, 0).rgb);
}

TEST_CASE("an animated PNG refuses a frame of the wrong size and a short sequence", "[render][png]") {
  std::filesystem::create_directories(temp_path(""));
  AnimatedPngWriter writer(temp_path("short.png"), 8, 8, 2, 10.0);
  CHECK_THROWS(writer.add_frame(gradient(9, 8, 0)));
  writer.add_frame(gradient(8, 8, 0));
  CHECK_THROWS(writer.finish());
}

TEST_CASE("the golden metric counts pixels beyond the channel tolerance", "[render][golden]") {
  const Image expected = gradient(40, 30, 1);
  Image actual = expected;
  CHECK(compare_images(actual, expected).differing == 0);
  CHECK(compare_images(actual, expected).error == 0.0);
  actual.pixel(3, 4)[1] = static_cast<std::uint8_t>(expected.pixel(3, 4)[1] + golden_channel_tolerance);
  CHECK(compare_images(actual, expected).differing == 0);  // at the tolerance: same
  actual.pixel(5, 6)[2] = static_cast<std::uint8_t>(expected.pixel(5, 6)[2] ^ 0x80);
  const ImageComparison one = compare_images(actual, expected);
  CHECK(one.differing == 1);
  CHECK(one.error == Approx(1.0 / (40 * 30)).epsilon(1e-12));
  CHECK(one.diff.pixel(5, 6)[0] == 255);
  CHECK(one.diff.pixel(5, 6)[1] == 0);
  const ImageComparison other_size = compare_images(gradient(41, 30, 1), expected);
  CHECK_FALSE(other_size.same_size);
  CHECK(other_size.error == 1.0);
}
