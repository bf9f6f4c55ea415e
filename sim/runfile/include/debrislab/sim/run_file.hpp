// The run file: one HDF5 file per run, written as the run goes, read by render/ and report/.
//
// Layout (HDF5 1.8 file format, readable by h5dump, h5py and ParaView's HDF5):
//   /                      attributes: format ("debrislab run file"), format_version, code_version,
//                          scene_text, scene_hash, scene_path, seed, time_step, thread_count,
//                          input_files (the SHA-256 and path of each file the scene read besides its
//                          text; absent in run files written before it was recorded)
//   /parameters/<name>     scalar float64: named scene parameters (Header::parameters), each with the
//                          attributes unit and description (run_parameters.hpp; format 1: attributes of
//                          /parameters, no units)
//   /labels                attributes: named text labels (Header::labels)
//   /particles/radius      [N] float64      per-particle constants (contiguous)
//   /particles/density     [N] float64
//   /particles/group       [N] int32        index into /particles attribute group_names
//   /particles/size_class  [N] int32        gradation size class (-1 where the scene has none)
//   /particles/size_class_lower_diameter, size_class_upper_diameter [K] float64  each class's diameter
//                          range [m] at the run's scale (lab runs)
//   /facets/vertices       [F,3,3] float64  triangle corners
//   /facets/group          [F] int32        index into /facets attribute group_names
//   /facets/wall           [F] int32        index of the wall (surface) the facet belongs to
//   /facets/removal_time   [F] float64      time the facet's wall is removed (+inf: never)
//                          attributes group_names, wall_names (one a wall; boundary_* walls are not drawn)
//   /facets/wall_velocity  [W,3] float64    a wall's prescribed velocity [m/s] (0: still), one row a wall;
//   /facets/wall_motion_start, wall_motion_end [W] float64  when it moves [s]: the vertices above are its
//                          place before the motion, and it stands still after wall_motion_end (+inf: never)
//   /frames/<stream>/time      [K] float64  one entry a frame; <stream> is "regular" or "highspeed"
//   /frames/<stream>/position  [K,N,3] float32   chunked 16 frames a chunk, extendible along K
//   /frames/<stream>/velocity  [K,N,3] float32
//   /frames/<stream>/angular_velocity [K,N,3] float32
//   /series/<name>         [K,C] float64    time series (energy budget), column names as attribute "columns"
//                                           and their units as attribute "units";
//                                           the first column is the time; "lost" (when particles were
//                                           deleted as they left the domain): one row each
//                                           (debrislab/sim/run.hpp)
//   /events                attributes: named times (release, front_at_outlet, accumulation_complete, end,
//                          failed) and wall_time_s, the wall-clock seconds the run took (resumes included)
//   /checkpoint            the last complete engine state in float64, for --resume: attributes time, step;
//                          datasets reals/<name> [n] float64 and integers/<name> [n] int64
// Every dataset but the checkpoint's carries the text attributes unit (SI, "1" for a number or an index) and
// description (docs/format.md lists them).
// An XDMF sidecar (RUN.xdmf beside RUN.h5) describes the frames so that ParaView opens them as a time series
// (sim/runfile/src/xdmf.cpp); the writer writes it when it creates the file, at every checkpoint and when it
// closes.
//   /particles/index       [N] int32        0 .. N-1, the sidecar's point cells
//
// Crash safety (a run killed with SIGKILL). The file is written without SWMR: the file of a killed SWMR
// writer keeps its "open for writing" superblock flag and h5dump 1.10 refuses it until `h5clear -s`; a file
// in the HDF5 1.8 format has no such flag. Instead:
//  - the file is created as RUN.h5.partial and renamed over RUN.h5 when its first checkpoint is on disk (or
//    when it closes without one), so a run killed before it could be resumed leaves an earlier RUN.h5 as
//    it was, and never a broken one;
//  - frames and series rows go into chunks allocated ahead (16 frames, 1024 rows at a time) and filled with
//    NaN in the time column: an append is plain raw writes, the arrays first and then the time that commits
//    the frame, and changes no HDF5 metadata; the rows a reader counts are the leading ones with a finite
//    (for frames: increasing) time, so a half-written frame stays invisible;
//  - every object starts on a 4 KiB page and metadata blocks are smaller than a page: Linux stops a killed
//    write only between pages, so a metadata block (rewritten when a chunk is allocated, an event set, a
//    checkpoint swapped) is left old or new, not torn. What is left to chance: a chunk-index split (first
//    after 1280 frames of a stream) rewrites several blocks at once;
//  - new objects (a checkpoint, a series) are built unlinked and flushed before a link points to them; the
//    new checkpoint replaces /checkpoint in one rewrite of the root group's header (the old one is kept as
//    /checkpoint_old until the next checkpoint), so a kill while checkpointing leaves the previous one.
// Every append ends with H5Fflush. Files of killed runs may hold up to 15 allocated, unused frames (extents
// larger than the frame count, time NaN); a closed file holds exactly its frames.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/sim/checkpoint.hpp"

namespace debrislab::runfile {

/// The layout version written to the root attribute format_version; Reader refuses newer files.
inline constexpr int format_version = 2;

/// Lower-case hex SHA-256 (FIPS 180-4) of `text`; Header::scene_hash is this of the scene text.
std::string sha256_hex(std::string_view text);

/// What Header::input_files records of the files at `paths`: a line "<SHA-256 of its bytes>  <path>" each,
/// in order, as sha256sum writes them (so that `sha256sum -c` checks them). Throws InputError naming a file
/// that cannot be read.
std::string input_file_lines(const std::vector<std::string>& paths);
/// One line of an input_file_lines() record.
struct InputFile {
  std::string sha256;  ///< hex digest of the file's bytes
  std::string path;
};
/// The lines of an input_file_lines() record, in order (a line without the two-space separator is skipped).
std::vector<InputFile> parse_input_file_lines(std::string_view record);
/// Whether two records of input_file_lines() name the same contents in the same order; the paths may differ
/// (a folder moved or mounted elsewhere).
bool same_input_contents(std::string_view a, std::string_view b);

/// Frame streams: the regular output and the high-speed camera window (179 frames per second).
enum class Stream { regular, highspeed };
/// The stream's name, which is its group under /frames: "regular" or "highspeed".
const char* to_string(Stream stream);

/// Run-wide attributes, written once when the file is created.
struct Header {
  std::string code_version;  ///< empty: the git revision of this build
  std::string scene_path;
  std::string scene_text;
  std::string scene_hash;  ///< hex SHA-256 of scene_text (empty: computed by Writer)
  /// The files the scene read besides its text (input_file_lines of Scene::input_files); nullopt when read
  /// from a run file made before they were recorded. A writer records "" for nullopt.
  std::optional<std::string> input_files;
  std::uint64_t seed = 0;
  double time_step = 0.0;
  int thread_count = 1;
  /// Named numeric scene parameters that later stages need (lab geometry: valley_depth, chute_width,
  /// outlet_x, start_angle_deg, ...), each one of run_parameters.hpp, stored as datasets /parameters/<name>.
  std::map<std::string, double> parameters;
  /// Named text labels (gradation name, group title), stored as attributes of /labels.
  std::map<std::string, std::string> labels;
};

/// The code version this build writes into a run file's code_version: its git revision (`git describe`).
std::string build_code_version();
/// The label of a run file that names each other version that continued it: "<version> at t = <time> s" (or
/// "<version> before the release", for a lab run resumed while its fill settled), one entry a change of
/// version, joined by "; " (Writer::reopen adds them).
inline constexpr const char* resumed_by_label = "resumed_by";
/// The version that wrote to a run file last: the last one its label resumed_by names, else code_version.
std::string last_writer_version(const Header& header);
/// Whether a run's events (Reader::events) are those of a lab run that reached its end before its debris came
/// to rest: its flow began with "release", it has its "end" and no "accumulation_complete".
bool ended_in_motion(const std::map<std::string, double>& events);

/// Per-particle constants (index = particle id, the same in every frame).
struct Particles {
  std::vector<double> radius;
  std::vector<double> density;
  std::vector<std::int32_t> group;
  std::vector<std::int32_t> size_class;
  std::vector<std::string> group_names;
  /// The diameter range [lower, upper) of each size class (index = size_class) at the run's scale [m]; empty
  /// when the run has no gradation.
  std::vector<double> size_class_lower_diameter;
  std::vector<double> size_class_upper_diameter;
};

/// Wall geometry as triangles.
struct Facets {
  std::vector<std::array<std::array<double, 3>, 3>> vertices;
  std::vector<std::int32_t> group;
  std::vector<std::int32_t> wall;
  std::vector<double> removal_time;
  std::vector<std::string> group_names;
  /// Name of every wall (index = Facets::wall). Walls named boundary_* bound the lab (a fence that keeps
  /// debris in the domain) and are no part of the model's geometry: the renderer leaves them out.
  std::vector<std::string> wall_names;
  /// A wall's prescribed translation (sim::WallMotion), one entry a wall: `wall_velocity` from
  /// `wall_motion_start` to `wall_motion_end`; the vertices are its place before it moves. Empty for a file
  /// written before walls could move: then every wall stands still.
  std::vector<std::array<double, 3>> wall_velocity;
  std::vector<double> wall_motion_start;
  std::vector<double> wall_motion_end;

  /// Whether facet `facet` belongs to a boundary_* wall (no part of the model: not drawn, not exported).
  bool is_boundary(std::size_t facet) const {
    const auto index = static_cast<std::size_t>(wall[facet]);
    return index < wall_names.size() && wall_names[index].starts_with("boundary_");
  }
  /// How far wall `wall` is from its stored vertices at time `t` [m].
  std::array<double, 3> displacement(std::size_t wall, double t) const {
    if (wall >= wall_velocity.size()) return {0.0, 0.0, 0.0};
    const double start = wall_motion_start[wall], end = wall_motion_end[wall];
    const double moving = t <= start ? 0.0 : (t < end ? t - start : end - start);
    const auto& v = wall_velocity[wall];
    return {moving * v[0], moving * v[1], moving * v[2]};
  }
};

/// One frame: positions and velocities of every particle, float32 (frames are for viewing and metrics).
struct Frame {
  double time = 0.0;
  std::vector<std::array<float, 3>> position;
  std::vector<std::array<float, 3>> velocity;
  std::vector<std::array<float, 3>> angular_velocity;
};

/// The engine state in full precision (debrislab/sim/checkpoint.hpp), stored as /checkpoint.
using debrislab::Checkpoint;

/// Writes a run file. Every append is flushed to disk before it returns, so a killed run leaves a
/// file that h5dump and Reader open up to its last complete frame. Failures throw RunError naming the file.
/// Not thread-safe (the HDF5 library is the serial build): call it from one thread.
class Writer {
 public:
  /// Creates (truncates) `path` and writes the header, particle constants and facets.
  Writer(const std::string& path, const Header& header, const Particles& particles, const Facets& facets);
  /// Opens an existing run file to continue it (debrislab simulate --resume): frames, series rows and events
  /// after `time` are dropped (all of them for `time` = -inf, a lab run resumed before its release); header,
  /// parameters, constants and checkpoint stay. When this build is another version than the one that wrote
  /// last, the label resumed_by gets "<this version> at t = <time> s" (or "... before the release").
  static Writer reopen(const std::string& path, double time);
  ~Writer();
  Writer(Writer&&) noexcept;
  Writer& operator=(Writer&&) noexcept;

  /// Appends a frame: every array has one entry a particle and its time exceeds the stream's last time.
  void append_frame(Stream stream, const Frame& frame);
  /// Appends one row to time series `name`; the first call fixes its column names, the first of which
  /// must be "time", and their units (one a column; reopen drops the rows after the resume time).
  void append_series(const std::string& name, const std::vector<std::string>& columns,
                     const std::vector<std::string>& units, const std::vector<double>& row);
  /// Records (or overwrites) the time of a named event.
  void set_event(const std::string& name, double time);
  /// Records (or overwrites) a parameter of the header that is known only once the run is under way (what a
  /// lab run's settling measured); like Header::parameters, one of run_parameters.hpp.
  void set_parameter(const std::string& name, double value);
  /// Replaces the stored checkpoint (written atomically: the old one stays valid until the new one is
  /// complete).
  void write_checkpoint(const Checkpoint& checkpoint);
  /// Flushes and closes the file and writes the XDMF sidecar again; the destructor does the same, ignoring
  /// errors.
  void close();
  const std::string& path() const;

 private:
  Writer();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A particle the run deleted as it left the domain: its index and the time it left.
struct LostRecord {
  std::size_t particle = 0;
  double time = 0.0;
};

/// A frame of a run file: its stream and its index in it.
struct FrameIndex {
  Stream stream = Stream::regular;
  std::size_t index = 0;
};

/// Reads a run file, including one whose writer was killed. A missing file, a file that is not a
/// debrislab run file or a damaged one throws InputError naming the path and what was expected.
class Reader {
 public:
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  const Header& header() const;
  /// Parameters of the file that this version does not know (run_parameters.hpp): written by a newer
  /// version or by hand. Readers use only the parameters they know; a stage that reads the file warns of
  /// these.
  const std::vector<std::string>& unknown_parameters() const;
  const Particles& particles() const;
  const Facets& facets() const;
  /// Frame times of a stream, ascending (empty if the stream has no frames).
  std::vector<double> frame_times(Stream stream) const;
  /// Frame number `index` (0-based) of a stream.
  Frame frame(Stream stream, std::size_t index) const;
  /// The frame of time `time`: of the regular stream, else of the high-speed one, within half a time step
  /// (frames are written at the step nearest their due time). A time with no frame is an InputError naming
  /// the frames nearest to it: a figure or an export of a time never gets a neighbouring frame instead.
  FrameIndex frame_index_at(double time) const;
  /// The run's last frame (the later of the two streams' last frames; the regular one at the same instant).
  FrameIndex last_frame_index() const;
  /// Named event times.
  std::map<std::string, double> events() const;
  /// Names of the stored time series.
  std::vector<std::string> series_names() const;
  /// Column names of series `name`.
  std::vector<std::string> series_columns(const std::string& name) const;
  /// Units of the columns of series `name` ("" each in a format-1 file, which has none).
  std::vector<std::string> series_units(const std::string& name) const;
  /// Rows of series `name`, each with one value a column.
  std::vector<std::vector<double>> series(const std::string& name) const;
  /// The particles the run deleted as they left the domain (its series "lost"), in the order they left; none
  /// when it has no such series. A row that names no particle of the run is an InputError.
  std::vector<LostRecord> lost_particles() const;
  bool has_checkpoint() const;
  /// The stored checkpoint (InputError if there is none).
  Checkpoint checkpoint() const;
  const std::string& path() const;
  /// For a message about a run file that holds no frame: why (a lab run stopped or failed before its release)
  /// and what to do, or what was expected.
  std::string why_no_frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// One writer per run file: an exclusive lock (flock) on RUN.h5.lock beside it, held while the object lives.
/// The lock names the final file, not the temporary one a new run is written under, so that a second run of
/// the same name is refused before it starts (and before a lab scene's settling). The lock file holds the
/// holder's process id, for the message; it is removed when the lock is released.
class WriteLock {
 public:
  /// Takes the lock, or throws InputError naming the run file and the process that holds it.
  explicit WriteLock(const std::string& run_path);
  ~WriteLock();
  WriteLock(const WriteLock&) = delete;
  WriteLock& operator=(const WriteLock&) = delete;

 private:
  std::string lock_path_;
  int descriptor_ = -1;
};

/// Writes the XDMF sidecar describing the frames of `run_path` as they are now (RUN.h5 -> RUN.xdmf) and
/// returns its path.
std::string write_xdmf(const std::string& run_path);

}  // namespace debrislab::runfile
