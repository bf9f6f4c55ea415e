// The XDMF sidecar's contents, from what the run file holds: written by the Writer when it creates the file,
// at every checkpoint and when it closes, and by write_xdmf() for any run file.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "debrislab/sim/run_file.hpp"

namespace debrislab::runfile::detail {

/// One frame stream as stored: the committed frames' times, and the extent along K of each frame array
/// (position, velocity, angular_velocity), which can exceed the frame count while the run is written.
struct XdmfStream {
  std::vector<double> times;
  std::array<std::uint64_t, 3> stored_rows{};
};

struct XdmfLayout {
  std::string h5_name;  ///< the run file's name, relative to the sidecar
  std::size_t particles = 0;
  bool has_particle_index = false;  ///< /particles/index exists (run files since it was added)
  const Facets* facets = nullptr;
  std::array<XdmfStream, 2> streams;  ///< Stream::regular, Stream::highspeed
};

/// The sidecar's XML.
std::string xdmf_text(const XdmfLayout& layout);

/// Writes `text` to the sidecar of `run_path` (RUN.h5 -> RUN.xdmf), under a temporary name renamed over it;
/// returns the sidecar's path. Failures throw RunError naming the file and the cause.
std::string write_xdmf_text(const std::string& run_path, const std::string& text);

}  // namespace debrislab::runfile::detail
