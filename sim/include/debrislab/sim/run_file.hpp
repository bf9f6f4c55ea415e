// The run file: one HDF5 file per run, written as the run goes, read by render/ and report/.
//
// Layout (every dataset chunked and extendible along its first axis, so that frames are appended):
//   /                      attributes: format_version, code_version, scene_text, scene_hash, scene_path,
//                          seed, time_step, thread_count
//   /particles/radius      [N] float64      per-particle constants
//   /particles/density     [N] float64
//   /particles/group       [N] int32        index into /particles attribute group_names
//   /particles/size_class  [N] int32        gradation size class (-1 where the scene has none)
//   /facets/vertices       [F,3,3] float64  triangle corners
//   /facets/group          [F] int32        index into /facets attribute group_names
//   /facets/wall           [F] int32        index of the wall (surface) the facet belongs to
//   /facets/removal_time   [F] float64      time the facet's wall is removed (+inf: never)
//   /frames/<stream>/time      [K] float64  one entry a frame; <stream> is "regular" or "highspeed"
//   /frames/<stream>/position  [K,N,3] float32
//   /frames/<stream>/velocity  [K,N,3] float32
//   /frames/<stream>/angular_velocity [K,N,3] float32
//   /series/<name>         [K,C] float64    time series (energy budget), column names as attribute
//   /events                attributes: named times (release, front_at_outlet, accumulation_complete, ...)
//   /checkpoint            the last complete engine state in float64, for --resume (named arrays)
// An XDMF sidecar (RUN.xdmf beside RUN.h5) describes the frames so that ParaView opens them as a time series.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace debrislab::runfile {

/// Frame streams: the regular output and the high-speed camera window (179 frames per second).
enum class Stream { regular, highspeed };

/// Run-wide attributes, written once when the file is created.
struct Header {
  std::string code_version;
  std::string scene_path;
  std::string scene_text;
  std::string scene_hash;  ///< hex SHA-256 of scene_text
  std::uint64_t seed = 0;
  double time_step = 0.0;
  int thread_count = 1;
  /// Named numeric scene parameters that later stages need (lab geometry: valley_depth, chute_width,
  /// outlet_x, start_angle_deg, ...), stored as attributes of /parameters.
  std::map<std::string, double> parameters;
  /// Named text labels (gradation name, group title), stored as attributes of /labels.
  std::map<std::string, std::string> labels;
};

/// Per-particle constants (index = particle id, the same in every frame).
struct Particles {
  std::vector<double> radius;
  std::vector<double> density;
  std::vector<std::int32_t> group;
  std::vector<std::int32_t> size_class;
  std::vector<std::string> group_names;
};

/// Wall geometry as triangles.
struct Facets {
  std::vector<std::array<std::array<double, 3>, 3>> vertices;
  std::vector<std::int32_t> group;
  std::vector<std::int32_t> wall;
  std::vector<double> removal_time;
  std::vector<std::string> group_names;
};

/// One frame: positions and velocities of every particle, float32 (frames are for viewing and metrics).
struct Frame {
  double time = 0.0;
  std::vector<std::array<float, 3>> position;
  std::vector<std::array<float, 3>> velocity;
  std::vector<std::array<float, 3>> angular_velocity;
};

/// The engine state in full precision: named float64 and int64 arrays, opaque to the run file.
struct Checkpoint {
  double time = 0.0;
  std::int64_t step = 0;
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
};

/// Writes a run file. Every append is flushed to disk before it returns, so a killed run leaves a
/// file that h5dump and Reader open up to its last complete frame.
class Writer {
 public:
  /// Creates (truncates) `path` and writes the header, particle constants and facets.
  Writer(const std::string& path, const Header& header, const Particles& particles, const Facets& facets);
  /// Opens an existing run file to continue it (debrislab simulate --resume): frames after `time` are dropped.
  static Writer reopen(const std::string& path, double time);
  ~Writer();
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;

  void append_frame(Stream stream, const Frame& frame);
  /// Appends one row to time series `name`; the first call fixes its column names.
  void append_series(const std::string& name, const std::vector<std::string>& columns,
                     const std::vector<double>& row);
  void set_event(const std::string& name, double time);
  /// Replaces the stored checkpoint (written atomically: the old one stays valid until the new one is complete).
  void write_checkpoint(const Checkpoint& checkpoint);
  const std::string& path() const;

 private:
  Writer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a run file, including one whose writer was killed.
class Reader {
 public:
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  const Header& header() const;
  const Particles& particles() const;
  const Facets& facets() const;
  /// Frame times of a stream, ascending (empty if the stream has no frames).
  std::vector<double> frame_times(Stream stream) const;
  Frame frame(Stream stream, std::size_t index) const;
  /// The frame whose time is nearest to `time`.
  Frame frame_at(Stream stream, double time) const;
  std::map<std::string, double> events() const;
  std::vector<std::string> series_columns(const std::string& name) const;
  std::vector<std::vector<double>> series(const std::string& name) const;
  bool has_checkpoint() const;
  Checkpoint checkpoint() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes the XDMF sidecar describing the frames of `run_path` (the path of the .xdmf file is returned).
std::string write_xdmf(const std::string& run_path);

}  // namespace debrislab::runfile
