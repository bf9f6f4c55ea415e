// The run file as the renderer's plain data: particle sets per frame, the walls present at a time and the
// lab's flume from the run's parameters. With export.hpp, the only part of render/ that knows the run file.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "debrislab/render/scene.hpp"

namespace debrislab::render {

/// Frame streams of a run (runfile::Stream without the dependency).
enum class FrameStream { regular, highspeed };

/// An open run file, read frame by frame.
class RunInput {
 public:
  /// Opens `path`; throws InputError when it is not a readable run file.
  explicit RunInput(const std::string& path);
  ~RunInput();
  RunInput(RunInput&&) noexcept;
  RunInput& operator=(RunInput&&) noexcept;

  const std::string& path() const;
  /// The lab's flume as the run file stores it (FlumeGeometry::from_parameters); null for a run that is not
  /// a lab run. A run file with part of the geometry is refused when it is opened.
  const FlumeGeometry* lab() const;
  /// lab(), for figures that exist only for the lab (deposit, contour map, outlines, profiles); InputError
  /// naming the run file when it is not a lab run.
  const FlumeGeometry& flume() const;
  /// A label of the run for captions (the scene's title or group label, else the file name).
  std::string caption() const;
  std::vector<double> frame_times(FrameStream stream) const;
  /// The particles of frame `index` of `stream`.
  ParticleSet particles(FrameStream stream, std::size_t index) const;
  /// The particles of the frame of time `time` (runfile::Reader::frame_index_at: within half a time step, the
  /// regular stream first); InputError naming the nearest frames when the run has none at that time.
  ParticleSet particles_at(double time) const;
  /// The walls still present at `time` (the bin gate is gone after its removal time).
  FacetSet facets_at(double time) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace debrislab::render
