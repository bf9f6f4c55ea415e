// Animated PNG by re-packing the frames' compressed data (APNG 1.0 specification, Mozilla 2008,
// https://wiki.mozilla.org/APNG_Specification): no decoding, so the frames keep their exact pixels.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/report/document.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"

namespace debrislab::report {

namespace {

using Bytes = std::vector<std::uint8_t>;
constexpr std::array<std::uint8_t, 8> kSignature = {137, 80, 78, 71, 13, 10, 26, 10};

struct Chunk {
  std::string type;
  Bytes data;
};

std::uint32_t crc32(const std::string& type, const Bytes& data) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? 0xEDB88320U ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFU;
  auto feed = [&](std::uint8_t byte) { c = table[(c ^ byte) & 0xFFU] ^ (c >> 8); };
  for (const char ch : type) feed(static_cast<std::uint8_t>(ch));
  for (const std::uint8_t byte : data) feed(byte);
  return c ^ 0xFFFFFFFFU;
}

void put32(Bytes& out, std::uint32_t v) {
  const std::uint8_t big_endian[4] = {static_cast<std::uint8_t>(v >> 24), static_cast<std::uint8_t>(v >> 16),
                                      static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v)};
  out.insert(out.end(), big_endian, big_endian + 4);
}
void put16(Bytes& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v >> 8));
  out.push_back(static_cast<std::uint8_t>(v));
}

std::vector<Chunk> read_chunks(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("animation frame '" + path + "': cannot be opened; expected a PNG file");
  const Bytes bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8 || !std::equal(kSignature.begin(), kSignature.end(), bytes.begin())) {
    throw InputError("animation frame '" + path + "': not a PNG file (bad signature)");
  }
  std::vector<Chunk> chunks;
  std::size_t at = 8;
  while (at + 12 <= bytes.size()) {
    const std::uint32_t length = (std::uint32_t{bytes[at]} << 24) | (std::uint32_t{bytes[at + 1]} << 16) |
                                 (std::uint32_t{bytes[at + 2]} << 8) | std::uint32_t{bytes[at + 3]};
    if (at + 12 + length > bytes.size()) break;
    Chunk chunk;
    chunk.type.assign(bytes.begin() + static_cast<long>(at) + 4, bytes.begin() + static_cast<long>(at) + 8);
    chunk.data.assign(bytes.begin() + static_cast<long>(at) + 8,
                      bytes.begin() + static_cast<long>(at + 8 + length));
    chunks.push_back(std::move(chunk));
    at += 12 + length;
    if (chunks.back().type == "IEND") break;
  }
  if (chunks.empty() || chunks.front().type != "IHDR" || chunks.front().data.size() != 13) {
    throw InputError("animation frame '" + path + "': PNG without a valid IHDR chunk");
  }
  const bool has_data =
      std::any_of(chunks.begin(), chunks.end(), [](const Chunk& c) { return c.type == "IDAT"; });
  if (!has_data || chunks.back().type != "IEND") {
    throw InputError("animation frame '" + path + "': truncated PNG (" + std::to_string(bytes.size()) +
                     " bytes, no " + (has_data ? "IEND" : "IDAT") + " chunk); expected a complete PNG file");
  }
  return chunks;
}

void write_chunk(Bytes& out, const std::string& type, const Bytes& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  out.insert(out.end(), type.begin(), type.end());
  out.insert(out.end(), data.begin(), data.end());
  put32(out, crc32(type, data));
}

}  // namespace

void write_animated_png(const std::vector<std::string>& frame_paths, double fps, const std::string& path) {
  if (frame_paths.empty()) throw InputError("animation '" + path + "': no frames given");
  if (!(fps > 0.0)) throw InputError("animation '" + path + "': playback fps must be > 0");
  const std::vector<Chunk> first = read_chunks(frame_paths.front());
  const Bytes& header = first.front().data;
  Bytes out(kSignature.begin(), kSignature.end());
  write_chunk(out, "IHDR", header);
  Bytes control;
  put32(control, static_cast<std::uint32_t>(frame_paths.size()));
  put32(control, 0);  // loop for ever
  write_chunk(out, "acTL", control);
  for (const Chunk& c : first) {  // palette, transparency, colour space: what precedes the image data
    if (c.type == "IDAT") break;
    if (c.type != "IHDR") write_chunk(out, c.type, c.data);
  }
  const auto delay_ms = static_cast<std::uint16_t>(std::lround(1000.0 / fps));
  std::uint32_t sequence = 0;
  for (std::size_t f = 0; f < frame_paths.size(); ++f) {
    const std::vector<Chunk> chunks = f == 0 ? first : read_chunks(frame_paths[f]);
    if (chunks.front().data != header) {
      throw InputError("animation frame '" + frame_paths[f] + "': size or pixel format differs from '" +
                       frame_paths.front() + "'; expected identical PNG frames");
    }
    Bytes frame_control;
    put32(frame_control, sequence++);
    frame_control.insert(frame_control.end(), header.begin(), header.begin() + 8);  // width, height
    put32(frame_control, 0);                                                        // x, y offset
    put32(frame_control, 0);
    put16(frame_control, delay_ms);
    put16(frame_control, 1000);
    frame_control.push_back(0);  // dispose: none
    frame_control.push_back(0);  // blend: source
    write_chunk(out, "fcTL", frame_control);
    for (const Chunk& c : chunks) {
      if (c.type != "IDAT") continue;
      if (f == 0) {
        write_chunk(out, "IDAT", c.data);
      } else {
        Bytes data;
        put32(data, sequence++);
        data.insert(data.end(), c.data.begin(), c.data.end());
        write_chunk(out, "fdAT", data);
      }
    }
  }
  write_chunk(out, "IEND", {});
  write_output_file(path, std::string_view(reinterpret_cast<const char*>(out.data()), out.size()),
                    "animation");
}

}  // namespace debrislab::report
