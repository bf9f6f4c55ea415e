// The run file over the HDF5 C API: layout and crash-safety rules are in debrislab/sim/run_file.hpp.
#include "debrislab/sim/run_file.hpp"

#include <fmt/format.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <string_view>
#include <system_error>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_parameters.hpp"
#include "run_file_hdf5.hpp"
#include "xdmf.hpp"

namespace debrislab::runfile {

namespace detail {

void silence_hdf5_errors() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

std::string hdf5_error_text() {
  // Walking upward starts at the innermost failure, the one that says what actually went wrong; but when a
  // system call failed (a full disk, a file that is not writable), the file driver's entry carries errno's
  // text ("..., errno = 28, error message = 'No space left on device'"), which says it best.
  struct Found {
    std::string innermost, system;
  } found;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned depth, const H5E_error2_t* error, void* out) -> herr_t {
        auto& f = *static_cast<Found*>(out);
        if (error->desc == nullptr) return 0;
        const std::string_view desc = error->desc;
        if (depth == 0) f.innermost = desc;
        constexpr std::string_view marker = "error message = '";
        if (const std::size_t at = desc.find(marker); at != std::string_view::npos && f.system.empty()) {
          const std::size_t begin = at + marker.size();
          f.system = desc.substr(begin, desc.find('\'', begin) - begin);
        }
        return 0;
      },
      &found);
  H5Eclear2(H5E_DEFAULT);
  return found.system.empty() ? found.innermost : found.system;
}

}  // namespace detail

namespace {

using detail::Handle;

constexpr std::string_view format_name = "debrislab run file";
constexpr std::array<const char*, 3> frame_array_names = {"position", "velocity", "angular_velocity"};
constexpr std::array<std::pair<std::string_view, std::string_view>, 3> frame_array_meanings = {{
    {"m", "centre of each sphere in each frame"},
    {"m/s", "velocity of each sphere in each frame"},
    {"rad/s", "angular velocity of each sphere in each frame"},
}};

// Frame arrays are stored uncompressed. Measured for 44,000 particles (tests/sim/test_run_file.cpp,
// "[.bench]", a jittered settled bed): 1.1 to 2.2 ms a frame uncompressed; shuffle + deflate level 1 took 130
// to 140 ms a frame and saved 20% of the file: float32 coordinates with noisy low bits compress poorly.
constexpr bool frame_deflate = false;
// Frame arrays are chunked 16 frames a chunk and allocated a chunk at a time: one extent change (a metadata
// flush) every 16 appends, one chunk-index entry each. A split of the chunk index rewrites several blocks at
// once and is the one append a kill could still spoil. A frame is contiguous inside its chunk, so it is read
// and written without touching the other frames of the chunk. Cost: up to 15 allocated, unused frames per
// stream (24 MB at 44,000 particles), also in a closed file, since HDF5 does not shrink a chunk.
constexpr hsize_t frames_per_chunk = 16;
// Chunk-index B-tree nodes of 2 * 40 entries: 64 + 96 * 40 = 3904 bytes for the rank-3 keys of frame arrays,
// still within one page; the first split comes after 80 chunks = 1280 frames (default: 64 entries).
constexpr unsigned chunk_index_half_rank = 40;
constexpr hsize_t time_rows_per_chunk = 512;
constexpr hsize_t series_rows_per_chunk = 1024;
// Every object in the file starts on a 4 KiB page (H5Pset_alignment) and HDF5's metadata blocks (object
// headers, chunk-index nodes) are smaller than a page: Linux copies a write page by page and a kill stops it
// only between pages, so each block is on disk either old or new.
constexpr hsize_t page_size = 4096;
// Texts up to this size are fixed-length strings in the object header; longer ones (a long scene text) are
// variable-length, whose bytes live in a global heap block.
constexpr std::size_t max_fixed_text_bytes = 16384;

static_assert(sizeof(std::array<float, 3>) == 3 * sizeof(float), "frame rows must be packed float triples");
static_assert(sizeof(std::array<std::array<double, 3>, 3>) == 9 * sizeof(double), "facets must be packed");

// Where a failure is reported: the writer throws RunError (an I/O failure ends the run), the reader
// InputError (the file given to it is unusable). Both name the file and append HDF5's own reason.
struct Context {
  std::string path;
  bool reading = false;

  [[noreturn]] void fail(std::string_view what) const {
    const std::string reason = detail::hdf5_error_text();
    std::string message = fmt::format("{}: {}", path, what);
    if (!reason.empty()) message += fmt::format(" (HDF5: {})", reason);
    if (reading) throw InputError(message);
    throw RunError(message);
  }
  hid_t check_id(hid_t id, std::string_view what) const {
    if (id < 0) fail(what);
    return id;
  }
  void check_status(herr_t status, std::string_view what) const {
    if (status < 0) fail(what);
  }
};

Handle make_property_list(const Context& ctx, hid_t list_class) {
  return {ctx.check_id(H5Pcreate(list_class), "cannot create an HDF5 property list"), H5Pclose};
}

// The HDF5 1.8 format: readable by every HDF5 since 1.8, checksummed metadata, and no "open for writing"
// superblock flag that would make h5dump refuse the file of a killed run.
Handle file_access_list(const Context& ctx) {
  Handle fapl = make_property_list(ctx, H5P_FILE_ACCESS);
  ctx.check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18),
                   "cannot select the HDF5 1.8 file format");
  ctx.check_status(H5Pset_alignment(fapl.get(), 1, page_size), "cannot set the allocation alignment");
  ctx.check_status(H5Pset_meta_block_size(fapl.get(), page_size), "cannot set the metadata block size");
  return fapl;
}

bool link_exists(hid_t location, const std::string& name) {
  return H5Lexists(location, name.c_str(), H5P_DEFAULT) > 0;
}

Handle open_group(const Context& ctx, hid_t location, const std::string& name) {
  return {
      ctx.check_id(H5Gopen2(location, name.c_str(), H5P_DEFAULT), fmt::format("cannot open group {}", name)),
      H5Gclose};
}

// Links and attributes stay in the group's object header ("compact" storage) up to this many. An object
// header chunk is checksummed and written with one write, so swapping /checkpoint or replacing an event
// changes one block; "dense" storage (a fractal heap plus a B-tree, the default beyond 8 entries) spreads one
// change over several blocks, and a kill between their writes left the group unreadable in the kill test.
constexpr unsigned max_compact_entries = 64;
constexpr unsigned min_dense_entries = 48;

// Group creation properties (the file creation list takes the same for the root group): compact storage, and
// a first header chunk sized for `expected_links` so that adding and renaming links stays inside it.
Handle group_creation_list(const Context& ctx, hid_t list_class, unsigned expected_links) {
  Handle list = make_property_list(ctx, list_class);
  ctx.check_status(H5Pset_link_phase_change(list.get(), max_compact_entries, min_dense_entries),
                   "cannot set the link storage of a group");
  ctx.check_status(H5Pset_attr_phase_change(list.get(), max_compact_entries, min_dense_entries),
                   "cannot set the attribute storage of a group");
  ctx.check_status(H5Pset_est_link_info(list.get(), expected_links, 24), "cannot size a group header");
  return list;
}

Handle create_group(const Context& ctx, hid_t location, const std::string& name,
                    unsigned expected_links = 4) {
  const Handle creation = group_creation_list(ctx, H5P_GROUP_CREATE, expected_links);
  return {ctx.check_id(H5Gcreate2(location, name.c_str(), H5P_DEFAULT, creation.get(), H5P_DEFAULT),
                       fmt::format("cannot create group {}", name)),
          H5Gclose};
}

void check_object_name(const Context& ctx, std::string_view kind, const std::string& name) {
  if (name.empty() || name == "." || name.find('/') != std::string::npos) {
    throw RunError(fmt::format("{}: {} name \"{}\" is not usable (expected a non-empty name without '/')",
                               ctx.path, kind, name));
  }
}

std::vector<std::string> link_names(const Context& ctx, hid_t group) {
  std::vector<std::string> names;
  ctx.check_status(H5Literate(
                       group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                       [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
                         static_cast<std::vector<std::string>*>(out)->emplace_back(name);
                         return 0;
                       },
                       &names),
                   "cannot list a group");
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> attribute_names(const Context& ctx, hid_t object) {
  std::vector<std::string> names;
  ctx.check_status(H5Aiterate2(
                       object, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                       [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
                         static_cast<std::vector<std::string>*>(out)->emplace_back(name);
                         return 0;
                       },
                       &names),
                   "cannot list attributes");
  std::sort(names.begin(), names.end());
  return names;
}

// ---------------------------------------------------------------------------------------------------------
// Attributes

template <class T>
struct NumberType;
template <>
struct NumberType<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct NumberType<float> {
  static hid_t memory() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};
template <>
struct NumberType<std::int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
};
template <>
struct NumberType<std::int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct NumberType<std::uint64_t> {
  static hid_t memory() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
};

// Text is stored as variable-length UTF-8 strings: their bytes live in the global heap, so a long scene
// text does not run into the 64 KiB limit of an object header message.
Handle text_type(const Context& ctx) {
  Handle type{ctx.check_id(H5Tcopy(H5T_C_S1), "cannot create a string type"), H5Tclose};
  ctx.check_status(H5Tset_size(type.get(), H5T_VARIABLE), "cannot create a string type");
  ctx.check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot create a string type");
  return type;
}

void delete_attribute_if_present(const Context& ctx, hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) > 0) {
    ctx.check_status(H5Adelete(object, name.c_str()), fmt::format("cannot replace attribute {}", name));
  }
}

template <class T>
void write_number_attribute(const Context& ctx, hid_t object, const std::string& name, T value) {
  delete_attribute_if_present(ctx, object, name);
  const Handle space{ctx.check_id(H5Screate(H5S_SCALAR), "cannot create a dataspace"), H5Sclose};
  const Handle attribute{ctx.check_id(H5Acreate2(object, name.c_str(), NumberType<T>::file(), space.get(),
                                                 H5P_DEFAULT, H5P_DEFAULT),
                                      fmt::format("cannot create attribute {}", name)),
                         H5Aclose};
  ctx.check_status(H5Awrite(attribute.get(), NumberType<T>::memory(), &value),
                   fmt::format("cannot write attribute {}", name));
}

void write_texts_attribute(const Context& ctx, hid_t object, const std::string& name,
                           const std::vector<std::string>& values, bool scalar) {
  delete_attribute_if_present(ctx, object, name);
  const hsize_t count = values.size();
  const Handle space{ctx.check_id(scalar       ? H5Screate(H5S_SCALAR)
                                  : count == 0 ? H5Screate(H5S_NULL)
                                               : H5Screate_simple(1, &count, nullptr),
                                  "cannot create a dataspace"),
                     H5Sclose};
  std::size_t width = 1;
  for (const std::string& value : values) width = std::max(width, value.size() + 1);
  const bool fixed_length = width * std::max<std::size_t>(count, 1) <= max_fixed_text_bytes;
  Handle type = fixed_length
                    ? Handle{ctx.check_id(H5Tcopy(H5T_C_S1), "cannot create a string type"), H5Tclose}
                    : text_type(ctx);
  if (fixed_length) {
    ctx.check_status(H5Tset_size(type.get(), width), "cannot create a string type");
    ctx.check_status(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "cannot create a string type");
    ctx.check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot create a string type");
  }
  const Handle attribute{
      ctx.check_id(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   fmt::format("cannot create attribute {}", name)),
      H5Aclose};
  if (count == 0) return;
  herr_t status = 0;
  if (fixed_length) {
    std::vector<char> buffer(width * values.size(), '\0');
    for (std::size_t i = 0; i < values.size(); ++i)
      std::copy(values[i].begin(), values[i].end(), &buffer[i * width]);
    status = H5Awrite(attribute.get(), type.get(), buffer.data());
  } else {
    std::vector<const char*> pointers;
    for (const std::string& value : values) pointers.push_back(value.c_str());
    status = H5Awrite(attribute.get(), type.get(), pointers.data());
  }
  ctx.check_status(status, fmt::format("cannot write attribute {}", name));
}

void write_text_attribute(const Context& ctx, hid_t object, const std::string& name,
                          const std::string& value) {
  write_texts_attribute(ctx, object, name, {value}, true);
}

Handle open_attribute(const Context& ctx, hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) ctx.fail(fmt::format("attribute {} is missing", name));
  return {
      ctx.check_id(H5Aopen(object, name.c_str(), H5P_DEFAULT), fmt::format("cannot open attribute {}", name)),
      H5Aclose};
}

template <class T>
T read_number_attribute(const Context& ctx, hid_t object, const std::string& name) {
  const Handle attribute = open_attribute(ctx, object, name);
  const Handle space{ctx.check_id(H5Aget_space(attribute.get()), "cannot read a dataspace"), H5Sclose};
  if (H5Sget_simple_extent_npoints(space.get()) != 1) {
    ctx.fail(fmt::format("attribute {} holds more than one value (expected one number)", name));
  }
  T value{};
  ctx.check_status(H5Aread(attribute.get(), NumberType<T>::memory(), &value),
                   fmt::format("cannot read attribute {} as a number", name));
  return value;
}

// Reads fixed-length and variable-length strings alike (files written by other tools may use either).
std::vector<std::string> read_texts_attribute(const Context& ctx, hid_t object, const std::string& name) {
  const Handle attribute = open_attribute(ctx, object, name);
  const Handle file_type{ctx.check_id(H5Aget_type(attribute.get()), "cannot read a type"), H5Tclose};
  if (H5Tget_class(file_type.get()) != H5T_STRING) ctx.fail(fmt::format("attribute {} is not text", name));
  const Handle space{ctx.check_id(H5Aget_space(attribute.get()), "cannot read a dataspace"), H5Sclose};
  if (H5Sget_simple_extent_type(space.get()) == H5S_NULL) return {};
  const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<std::string> values;
  if (H5Tis_variable_str(file_type.get()) > 0) {
    const Handle type = text_type(ctx);
    std::vector<char*> pointers(count, nullptr);
    ctx.check_status(H5Aread(attribute.get(), type.get(), pointers.data()),
                     fmt::format("cannot read attribute {}", name));
    for (const char* pointer : pointers) values.emplace_back(pointer != nullptr ? pointer : "");
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, pointers.data());
  } else {
    const std::size_t width = H5Tget_size(file_type.get());
    // The file's own type as memory type: HDF5 converts neither between character sets nor paddings here.
    const Handle type{ctx.check_id(H5Tcopy(file_type.get()), "cannot create a string type"), H5Tclose};
    std::vector<char> buffer(width * count);
    ctx.check_status(H5Aread(attribute.get(), type.get(), buffer.data()),
                     fmt::format("cannot read attribute {}", name));
    for (std::size_t i = 0; i < count; ++i) {
      const std::string_view field(buffer.data() + i * width, width);
      values.emplace_back(field.substr(0, field.find('\0')));
    }
  }
  return values;
}

std::string read_text_attribute(const Context& ctx, hid_t object, const std::string& name) {
  const std::vector<std::string> values = read_texts_attribute(ctx, object, name);
  if (values.size() != 1) ctx.fail(fmt::format("attribute {} is not a single text", name));
  return values.front();
}

// ---------------------------------------------------------------------------------------------------------
// Datasets

// What a dataset holds, as its attributes "unit" (SI; "1" for a pure number or an index) and "description".
struct Meaning {
  std::string_view unit;
  std::string_view description;
};

void describe(const Context& ctx, hid_t object, const Meaning& meaning) {
  write_text_attribute(ctx, object, "unit", std::string(meaning.unit));
  write_text_attribute(ctx, object, "description", std::string(meaning.description));
}

// A fixed-size dataset, written in one go (per-particle constants, facets, checkpoint arrays), with its
// meaning when it has one (checkpoint arrays are the engine's own).
template <class T>
void write_array(const Context& ctx, hid_t location, const std::string& name,
                 const std::vector<hsize_t>& dims, const T* data,
                 const std::optional<Meaning>& meaning = {}) {
  const Handle space{ctx.check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                  "cannot create a dataspace"),
                     H5Sclose};
  const Handle dataset{ctx.check_id(H5Dcreate2(location, name.c_str(), NumberType<T>::file(), space.get(),
                                               H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                    fmt::format("cannot create dataset {}", name)),
                       H5Dclose};
  if (meaning) describe(ctx, dataset.get(), *meaning);
  if (H5Sget_simple_extent_npoints(space.get()) == 0) return;
  ctx.check_status(H5Dwrite(dataset.get(), NumberType<T>::memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                   fmt::format("cannot write dataset {}", name));
}

// A scalar float64 dataset with its meaning (a run parameter).
void write_scalar(const Context& ctx, hid_t location, const std::string& name, double value,
                  const Meaning& meaning) {
  const Handle space{ctx.check_id(H5Screate(H5S_SCALAR), "cannot create a dataspace"), H5Sclose};
  const Handle dataset{ctx.check_id(H5Dcreate2(location, name.c_str(), H5T_IEEE_F64LE, space.get(),
                                               H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                                    fmt::format("cannot create dataset {}", name)),
                       H5Dclose};
  describe(ctx, dataset.get(), meaning);
  ctx.check_status(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
                   fmt::format("cannot write dataset {}", name));
}

/// The meaning of a parameter a writer stores; RunError naming the file when it has none.
ParameterMeaning known_parameter(const std::string& path, const std::string& name, double value) {
  const std::optional<ParameterMeaning> meaning = parameter_meaning(name);
  if (!meaning) {
    throw RunError(
        fmt::format("{}: parameter '{}' = {} has no unit and description (expected one of the names "
                    "of debrislab/sim/run_parameters.hpp)",
                    path, name, value));
  }
  return *meaning;
}

std::vector<hsize_t> dataset_dims(const Context& ctx, hid_t dataset) {
  const Handle space{ctx.check_id(H5Dget_space(dataset), "cannot read a dataspace"), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) ctx.fail("cannot read a dataspace");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

Handle open_dataset(const Context& ctx, hid_t location, const std::string& name) {
  if (!link_exists(location, name)) ctx.fail(fmt::format("dataset {} is missing", name));
  return {ctx.check_id(H5Dopen2(location, name.c_str(), H5P_DEFAULT),
                       fmt::format("cannot open dataset {}", name)),
          H5Dclose};
}

// Reads a scalar float64 dataset (a run parameter).
double read_scalar(const Context& ctx, hid_t location, const std::string& name) {
  const Handle dataset = open_dataset(ctx, location, name);
  if (!dataset_dims(ctx, dataset.get()).empty())
    ctx.fail(fmt::format("parameter {} is not a single number", name));
  double value = 0.0;
  ctx.check_status(H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
                   fmt::format("cannot read dataset {}", name));
  return value;
}

// Reads a whole dataset whose shape must be [n, trailing...]; returns the values and n.
template <class T>
std::vector<T> read_array(const Context& ctx, hid_t location, const std::string& name,
                          const std::vector<hsize_t>& trailing_dims, hsize_t* out_rows = nullptr) {
  const Handle dataset = open_dataset(ctx, location, name);
  const std::vector<hsize_t> dims = dataset_dims(ctx, dataset.get());
  std::vector<hsize_t> expected_trailing(dims.begin() + (dims.empty() ? 0 : 1), dims.end());
  if (dims.empty() || expected_trailing != trailing_dims) {
    ctx.fail(fmt::format("dataset {} has rank {} and an unexpected shape (expected [n{}])", name, dims.size(),
                         [&] {
                           std::string text;
                           for (const hsize_t dim : trailing_dims) text += fmt::format(",{}", dim);
                           return text;
                         }()));
  }
  hsize_t values_per_row = 1;
  for (const hsize_t dim : trailing_dims) values_per_row *= dim;
  std::vector<T> values(dims[0] * values_per_row);
  if (out_rows != nullptr) *out_rows = dims[0];
  if (values.empty()) return values;
  ctx.check_status(
      H5Dread(dataset.get(), NumberType<T>::memory(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
      fmt::format("cannot read dataset {}", name));
  return values;
}

// A dataset extendible along its first axis. Its extent (the capacity) grows by blocks of rows whose chunks
// are allocated at once (H5D_ALLOC_TIME_EARLY); appending a row then only writes raw data into space that is
// already indexed, so an append changes no HDF5 metadata that a kill could leave half-written (measured: with
// one extent change and chunk-index insertion per frame, about one kill in fifty left a torn chunk-index node
// or object header). Rows past the committed ones hold the fill value: NaN in time columns, which is how a
// reader tells them apart. Chunk caching is off, so every H5Dwrite reaches the file in program order.
struct Appendable {
  std::string name;
  Handle dataset;
  std::vector<hsize_t> row_dims;  // every axis but the first
  hsize_t capacity = 0;           // extent along the first axis
};

Appendable create_appendable(const Context& ctx, hid_t location, const std::string& name, hid_t file_type,
                             const std::vector<hsize_t>& row_dims, hsize_t rows_per_chunk, bool nan_fill) {
  std::vector<hsize_t> dims{0};
  std::vector<hsize_t> max_dims{H5S_UNLIMITED};
  std::vector<hsize_t> chunk{rows_per_chunk};
  for (const hsize_t dim : row_dims) {
    dims.push_back(dim);
    max_dims.push_back(dim);
    chunk.push_back(dim);
  }
  const Handle space{
      ctx.check_id(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                   "cannot create a dataspace"),
      H5Sclose};
  const Handle creation = make_property_list(ctx, H5P_DATASET_CREATE);
  ctx.check_status(H5Pset_chunk(creation.get(), static_cast<int>(chunk.size()), chunk.data()),
                   fmt::format("cannot set the chunk shape of {}", name));
  ctx.check_status(H5Pset_alloc_time(creation.get(), H5D_ALLOC_TIME_EARLY),
                   fmt::format("cannot set the allocation time of {}", name));
  if (nan_fill) {
    const double not_a_number = std::numeric_limits<double>::quiet_NaN();
    ctx.check_status(H5Pset_fill_value(creation.get(), H5T_NATIVE_DOUBLE, &not_a_number),
                     fmt::format("cannot set the fill value of {}", name));
    ctx.check_status(H5Pset_fill_time(creation.get(), H5D_FILL_TIME_ALLOC),
                     fmt::format("cannot set the fill time of {}", name));
  } else {
    // Frame arrays: uncommitted rows are never read, so they need not be filled.
    ctx.check_status(H5Pset_fill_time(creation.get(), H5D_FILL_TIME_NEVER),
                     fmt::format("cannot set the fill time of {}", name));
  }
  if (frame_deflate && !nan_fill) {
    ctx.check_status(H5Pset_shuffle(creation.get()), "cannot enable the shuffle filter");
    ctx.check_status(H5Pset_deflate(creation.get(), 1), "cannot enable deflate");
  }
  const Handle access = make_property_list(ctx, H5P_DATASET_ACCESS);
  ctx.check_status(H5Pset_chunk_cache(access.get(), 0, 0, 1.0), "cannot set the chunk cache");
  Appendable appendable;
  appendable.name = name;
  appendable.row_dims = row_dims;
  // An empty name creates an anonymous dataset, to be linked by the caller.
  appendable.dataset =
      Handle{ctx.check_id(name.empty()
                              ? H5Dcreate_anon(location, file_type, space.get(), creation.get(), access.get())
                              : H5Dcreate2(location, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                           creation.get(), access.get()),
                          fmt::format("cannot create dataset {}", name)),
             H5Dclose};
  return appendable;
}

Appendable open_appendable(const Context& ctx, hid_t location, const std::string& name) {
  if (!link_exists(location, name)) ctx.fail(fmt::format("dataset {} is missing", name));
  const Handle access = make_property_list(ctx, H5P_DATASET_ACCESS);
  ctx.check_status(H5Pset_chunk_cache(access.get(), 0, 0, 1.0), "cannot set the chunk cache");
  Appendable appendable;
  appendable.name = name;
  appendable.dataset = Handle{ctx.check_id(H5Dopen2(location, name.c_str(), access.get()),
                                           fmt::format("cannot open dataset {}", name)),
                              H5Dclose};
  const std::vector<hsize_t> dims = dataset_dims(ctx, appendable.dataset.get());
  if (dims.empty()) ctx.fail(fmt::format("dataset {} is a scalar (expected rows)", name));
  appendable.capacity = dims[0];
  appendable.row_dims.assign(dims.begin() + 1, dims.end());
  return appendable;
}

// Sets the extent; growing allocates (and fills) the new chunks, shrinking releases them.
void set_capacity(const Context& ctx, Appendable& io_appendable, hsize_t rows) {
  if (rows == io_appendable.capacity) return;
  std::vector<hsize_t> dims{rows};
  dims.insert(dims.end(), io_appendable.row_dims.begin(), io_appendable.row_dims.end());
  ctx.check_status(H5Dset_extent(io_appendable.dataset.get(), dims.data()),
                   fmt::format("cannot resize dataset {} to {} rows", io_appendable.name, rows));
  io_appendable.capacity = rows;
}

// The file space of a dataset with the block [start, start + count) selected.
Handle select_block(const Context& ctx, const Appendable& appendable, const std::vector<hsize_t>& start,
                    const std::vector<hsize_t>& count) {
  Handle file_space{ctx.check_id(H5Dget_space(appendable.dataset.get()), "cannot read a dataspace"),
                    H5Sclose};
  ctx.check_status(
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
      fmt::format("cannot select rows {}..{} of dataset {}", start[0], start[0] + count[0], appendable.name));
  return file_space;
}

// The memory side of a block transfer, shaped like the block: with equal shapes HDF5 copies whole runs, while
// a flat memory space sends a frame through element-wise gather and scatter (measured: 38 ms instead of 2 ms
// for a frame of 44,000 particles).
Handle block_memory_space(const Context& ctx, const std::vector<hsize_t>& count) {
  return {ctx.check_id(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                       "cannot create a dataspace"),
          H5Sclose};
}

std::size_t block_size(const std::vector<hsize_t>& count) {
  hsize_t values = 1;
  for (const hsize_t dim : count) values *= dim;
  return static_cast<std::size_t>(values);
}

template <class T>
void write_block(const Context& ctx, const Appendable& appendable, const std::vector<hsize_t>& start,
                 const std::vector<hsize_t>& count, const T* values) {
  if (block_size(count) == 0) return;
  const Handle file_space = select_block(ctx, appendable, start, count);
  const Handle memory_space = block_memory_space(ctx, count);
  ctx.check_status(H5Dwrite(appendable.dataset.get(), NumberType<T>::memory(), memory_space.get(),
                            file_space.get(), H5P_DEFAULT, values),
                   fmt::format("cannot write row {} of dataset {}", start[0], appendable.name));
}

template <class T>
void read_block(const Context& ctx, const Appendable& appendable, const std::vector<hsize_t>& start,
                const std::vector<hsize_t>& count, T* out_values) {
  if (block_size(count) == 0) return;
  const Handle file_space = select_block(ctx, appendable, start, count);
  const Handle memory_space = block_memory_space(ctx, count);
  ctx.check_status(
      H5Dread(appendable.dataset.get(), NumberType<T>::memory(), memory_space.get(), file_space.get(),
              H5P_DEFAULT, out_values),
      fmt::format("cannot read rows {}..{} of dataset {}", start[0], start[0] + count[0], appendable.name));
}

// Start and count of the whole rows [first, first + rows).
std::pair<std::vector<hsize_t>, std::vector<hsize_t>> row_block(const Appendable& appendable, hsize_t first,
                                                                hsize_t rows) {
  std::vector<hsize_t> start(appendable.row_dims.size() + 1, 0);
  std::vector<hsize_t> count{rows};
  start[0] = first;
  count.insert(count.end(), appendable.row_dims.begin(), appendable.row_dims.end());
  return {start, count};
}

template <class T>
void write_row(const Context& ctx, const Appendable& appendable, hsize_t row, const T* values) {
  const auto [start, count] = row_block(appendable, row, 1);
  write_block(ctx, appendable, start, count, values);
}

template <class T>
std::vector<T> read_rows(const Context& ctx, const Appendable& appendable, hsize_t first, hsize_t rows) {
  const auto [start, count] = row_block(appendable, first, rows);
  std::vector<T> values(block_size(count));
  read_block(ctx, appendable, start, count, values.data());
  return values;
}

// Writes NaN into the time column (column 0 of a series, the only column of a frame time dataset) of rows
// [first, capacity): those rows no longer count as written.
void forget_rows(const Context& ctx, const Appendable& appendable, hsize_t first) {
  if (first >= appendable.capacity) return;
  std::vector<hsize_t> start(appendable.row_dims.size() + 1, 0);
  std::vector<hsize_t> count(appendable.row_dims.size() + 1, 1);
  start[0] = first;
  count[0] = appendable.capacity - first;
  std::vector<double> not_a_number(count[0], std::numeric_limits<double>::quiet_NaN());
  write_block(ctx, appendable, start, count, not_a_number.data());
}

// The number of leading rows whose time (the first value of a row, read as `times`) is finite and, when
// `increasing`, larger than the one before: the committed rows.
std::size_t committed_rows(const std::vector<double>& times, std::size_t stride, bool increasing) {
  std::size_t rows = 0;
  const std::size_t available = stride == 0 ? 0 : times.size() / stride;
  while (rows < available) {
    const double time = times[rows * stride];
    if (!std::isfinite(time) || (increasing && rows > 0 && !(time > times[(rows - 1) * stride]))) break;
    ++rows;
  }
  return rows;
}

// ---------------------------------------------------------------------------------------------------------
// Frames of one stream

struct StreamDatasets {
  Appendable time;
  std::array<Appendable, 3> arrays;  // position, velocity, angular_velocity
  hsize_t frames = 0;                // committed frames
  double last_time = -std::numeric_limits<double>::infinity();
  std::vector<double> times;  // of the committed frames, for the XDMF sidecar

  hsize_t capacity() const {
    hsize_t rows = time.capacity;
    for (const Appendable& array : arrays) rows = std::min(rows, array.capacity);
    return rows;
  }
  void set_capacities(const Context& ctx, hsize_t rows) {
    set_capacity(ctx, time, rows);
    for (Appendable& array : arrays) set_capacity(ctx, array, rows);
  }
};

StreamDatasets open_stream(const Context& ctx, hid_t file, Stream stream, hsize_t particle_count) {
  const Handle group = open_group(ctx, file, fmt::format("frames/{}", to_string(stream)));
  StreamDatasets datasets;
  datasets.time = open_appendable(ctx, group.get(), "time");
  for (std::size_t i = 0; i < frame_array_names.size(); ++i) {
    datasets.arrays[i] = open_appendable(ctx, group.get(), frame_array_names[i]);
    if (datasets.arrays[i].row_dims != std::vector<hsize_t>{particle_count, 3}) {
      ctx.fail(fmt::format("dataset /frames/{}/{} does not have shape [K,{},3] for {} particles",
                           to_string(stream), frame_array_names[i], particle_count, particle_count));
    }
  }
  return datasets;
}

// Times of the committed frames: a frame's time is written after its arrays, into a row that holds NaN until
// then, so the leading increasing finite times are exactly the complete frames.
std::vector<double> read_frame_times(const Context& ctx, const StreamDatasets& datasets) {
  std::vector<double> times = read_rows<double>(ctx, datasets.time, 0, datasets.capacity());
  times.resize(committed_rows(times, 1, true));
  return times;
}

// ---------------------------------------------------------------------------------------------------------
// Opening an existing file

Handle open_run_file(const Context& ctx, unsigned flags) {
  detail::silence_hdf5_errors();
  std::error_code error;
  if (!std::filesystem::exists(ctx.path, error)) {
    throw InputError(fmt::format("{}: no such file (expected a debrislab run file)", ctx.path));
  }
  if (std::filesystem::is_directory(ctx.path, error)) {
    throw InputError(fmt::format("{}: is a directory (expected a debrislab run file)", ctx.path));
  }
  if (H5Fis_hdf5(ctx.path.c_str()) <= 0) {
    detail::hdf5_error_text();
    throw InputError(fmt::format("{}: not a debrislab run file (not an HDF5 file)", ctx.path));
  }
  const Handle fapl = file_access_list(ctx);
  const hid_t id = H5Fopen(ctx.path.c_str(), flags, fapl.get());
  if (id < 0) {
    const std::string reason = detail::hdf5_error_text();
    throw InputError(fmt::format("{}: cannot open the HDF5 file{} (HDF5: {})", ctx.path,
                                 flags == H5F_ACC_RDWR ? " for writing" : "", reason));
  }
  Handle file{id, H5Fclose};
  if (H5Aexists(file.get(), "format_version") <= 0) {
    throw InputError(fmt::format("{}: not a debrislab run file (no attribute format_version)", ctx.path));
  }
  Context reading = ctx;
  reading.reading = true;
  const auto version = read_number_attribute<std::int64_t>(reading, file.get(), "format_version");
  if (version < 1 || version > format_version) {
    throw InputError(fmt::format("{}: run file format_version {} is not supported (this build reads 1 to {})",
                                 ctx.path, version, format_version));
  }
  return file;
}

hsize_t stored_particle_count(const Context& ctx, hid_t file) {
  const Handle radius = open_dataset(ctx, file, "particles/radius");
  const std::vector<hsize_t> dims = dataset_dims(ctx, radius.get());
  if (dims.size() != 1) ctx.fail("dataset /particles/radius is not one-dimensional");
  return dims[0];
}

}  // namespace

// =========================================================================================================
// Writer

struct Writer::Impl {
  struct Series {
    Appendable data;
    std::vector<std::string> columns;
    hsize_t rows = 0;  // committed rows
  };

  Context ctx;
  Handle file;
  hsize_t particle_count = 0;
  std::array<StreamDatasets, 2> streams;
  std::map<std::string, Series> series;
  Facets facets;                    // as stored, for the XDMF sidecar
  bool has_particle_index = false;  // /particles/index (files written before it have none)
  std::string partial_path;         // a new run's file until it is published under ctx.path
  bool published = true;

  /// Renames a new run's file over the final name (an earlier run of that name goes only now) and writes
  /// its sidecar.
  void publish() {
    if (published) return;
    std::error_code error;
    std::filesystem::rename(partial_path, ctx.path, error);
    if (error) {
      throw RunError(fmt::format("{}: cannot rename the new run file to {} ({})", partial_path, ctx.path,
                                 error.message()));
    }
    published = true;
    write_sidecar();
  }

  /// Writes the XDMF sidecar for the frames committed so far.
  void write_sidecar() const {
    detail::XdmfLayout layout;
    layout.h5_name = std::filesystem::path(ctx.path).filename().string();
    layout.particles = particle_count;
    layout.has_particle_index = has_particle_index;
    layout.facets = &facets;
    for (std::size_t s = 0; s < streams.size(); ++s) {
      layout.streams[s].times = streams[s].times;
      for (std::size_t a = 0; a < 3; ++a) layout.streams[s].stored_rows[a] = streams[s].arrays[a].capacity;
    }
    detail::write_xdmf_text(ctx.path, detail::xdmf_text(layout));
  }

  // H5Fflush writes the superblock, with the new end of allocated space, before it extends the file to
  // that size; space allocated but not yet written (chunks allocated ahead) would then lie past the end of
  // a killed run's file, which HDF5 refuses to open ("truncated file"). Extending the file first closes that
  // gap.
  void flush() const {
    haddr_t allocated_end = 0;
    int* descriptor = nullptr;
    ctx.check_status(H5Fget_eoa(file.get(), &allocated_end), "cannot read the allocated size of the file");
    ctx.check_status(H5Fget_vfd_handle(file.get(), H5P_DEFAULT, reinterpret_cast<void**>(&descriptor)),
                     "cannot reach the file descriptor");
    struct stat status {};
    if (fstat(*descriptor, &status) != 0 ||
        (static_cast<haddr_t>(status.st_size) < allocated_end &&
         ftruncate(*descriptor, static_cast<off_t>(allocated_end)) != 0)) {
      throw RunError(fmt::format("{}: cannot extend the file to {} bytes ({})", ctx.path, allocated_end,
                                 std::strerror(errno)));
    }
    ctx.check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "cannot flush the file");
  }

  StreamDatasets& stream(Stream which) { return streams[static_cast<std::size_t>(which)]; }
};

Writer::Writer() : impl_(std::make_unique<Impl>()) {}
Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor must not throw; callers who care about the sidecar call close() themselves.
  }
}
Writer::Writer(Writer&&) noexcept = default;
Writer& Writer::operator=(Writer&& other) noexcept {
  if (this != &other) {
    try {
      close();
    } catch (const std::exception&) {
      // As in the destructor: the file being replaced is closed as well as it can be.
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

const std::string& Writer::path() const {
  return impl_->ctx.path;
}

Writer::Writer(const std::string& path, const Header& header, const Particles& particles,
               const Facets& facets)
    : impl_(std::make_unique<Impl>()) {
  detail::silence_hdf5_errors();
  Context& ctx = impl_->ctx;
  ctx.path = path;
  const std::size_t n = particles.radius.size();
  if (n == 0) throw RunError(fmt::format("{}: a run file needs at least one particle", path));
  if (particles.density.size() != n || particles.group.size() != n || particles.size_class.size() != n) {
    throw RunError(
        fmt::format("{}: particle arrays differ in length (radius {}, density {}, group {}, size_class {}; "
                    "expected equal)",
                    path, n, particles.density.size(), particles.group.size(), particles.size_class.size()));
  }
  const std::size_t f = facets.vertices.size();
  if (facets.group.size() != f || facets.wall.size() != f || facets.removal_time.size() != f) {
    throw RunError(fmt::format(
        "{}: facet arrays differ in length (vertices {}, group {}, wall {}, removal_time {}; expected equal)",
        path, f, facets.group.size(), facets.wall.size(), facets.removal_time.size()));
  }
  for (const auto& [name, value] : header.parameters) known_parameter(path, name, value);
  const std::size_t classes = particles.size_class_lower_diameter.size();
  if (particles.size_class_upper_diameter.size() != classes) {
    throw RunError(fmt::format("{}: {} lower and {} upper size-class diameters (expected as many)", path,
                               classes, particles.size_class_upper_diameter.size()));
  }
  const std::size_t moving = facets.wall_velocity.size();
  if (facets.wall_motion_start.size() != moving || facets.wall_motion_end.size() != moving ||
      (moving != 0 && moving != facets.wall_names.size())) {
    throw RunError(
        fmt::format("{}: wall motion arrays differ in length (wall_velocity {}, wall_motion_start {}, "
                    "wall_motion_end {}; expected one entry for each of the {} walls)",
                    path, moving, facets.wall_motion_start.size(), facets.wall_motion_end.size(),
                    facets.wall_names.size()));
  }
  impl_->particle_count = n;

  // Written under a temporary name and renamed once complete: a kill while the file is being created
  // leaves RUN.h5.partial (the HDF5 library writes a file's superblock last), never a broken RUN.h5.
  const std::string partial_path = path + ".partial";
  const Handle fapl = file_access_list(ctx);
  // The root holds nine links and briefly three checkpoints.
  const Handle fcpl = group_creation_list(ctx, H5P_FILE_CREATE, 16);
  ctx.check_status(H5Pset_istore_k(fcpl.get(), chunk_index_half_rank),
                   "cannot set the chunk index node size");
  const hid_t id = H5Fcreate(partial_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get());
  if (id < 0) {
    const std::string reason = detail::hdf5_error_text();
    throw RunError(fmt::format("{}: cannot create the run file (HDF5: {})", partial_path, reason));
  }
  impl_->file = Handle{id, H5Fclose};
  const hid_t file = impl_->file.get();

  write_text_attribute(ctx, file, "format", std::string(format_name));
  write_number_attribute<std::int64_t>(ctx, file, "format_version", format_version);
  write_text_attribute(ctx, file, "code_version",
                       header.code_version.empty() ? build_code_version() : header.code_version);
  write_text_attribute(ctx, file, "scene_path", header.scene_path);
  write_text_attribute(ctx, file, "scene_text", header.scene_text);
  write_text_attribute(ctx, file, "scene_hash",
                       header.scene_hash.empty() ? sha256_hex(header.scene_text) : header.scene_hash);
  write_text_attribute(ctx, file, "input_files", header.input_files.value_or(""));
  write_number_attribute<std::uint64_t>(ctx, file, "seed", header.seed);
  write_number_attribute<double>(ctx, file, "time_step", header.time_step);
  write_number_attribute<std::int64_t>(ctx, file, "thread_count", header.thread_count);
  {
    // One scalar dataset a parameter, with its unit and meaning (run_parameters.hpp); room for those a lab
    // run's settling adds (set_parameter).
    const Handle parameters =
        create_group(ctx, file, "parameters", static_cast<unsigned>(header.parameters.size()) + 12);
    for (const auto& [name, value] : header.parameters) {
      const ParameterMeaning meaning = known_parameter(path, name, value);
      write_scalar(ctx, parameters.get(), name, value, Meaning{meaning.unit, meaning.description});
    }
    const Handle labels = create_group(ctx, file, "labels");
    for (const auto& [name, value] : header.labels) write_text_attribute(ctx, labels.get(), name, value);
  }
  {
    const Handle group = create_group(ctx, file, "particles");
    write_array(ctx, group.get(), "radius", {n}, particles.radius.data(),
                Meaning{"m", "radius of each sphere"});
    write_array(ctx, group.get(), "density", {n}, particles.density.data(),
                Meaning{"kg/m^3", "density of each sphere"});
    write_array(ctx, group.get(), "group", {n}, particles.group.data(),
                Meaning{"1", "particle group of each sphere: an index into the attribute group_names"});
    write_array(
        ctx, group.get(), "size_class", {n}, particles.size_class.data(),
        Meaning{"1",
                "gradation size class of each sphere (-1: none): its diameter lies in [lower_diameter, "
                "upper_diameter) of the attributes with that index"});
    const std::size_t classes = particles.size_class_lower_diameter.size();
    if (classes != 0) {
      write_array(
          ctx, group.get(), "size_class_lower_diameter", {classes},
          particles.size_class_lower_diameter.data(),
          Meaning{"m", "smallest diameter of each size class (index = size_class), at the run's scale"});
      write_array(
          ctx, group.get(), "size_class_upper_diameter", {classes},
          particles.size_class_upper_diameter.data(),
          Meaning{"m", "largest diameter of each size class (index = size_class), at the run's scale"});
    }
    std::vector<std::int32_t> index(n);
    for (std::size_t i = 0; i < n; ++i) index[i] = static_cast<std::int32_t>(i);
    write_array(ctx, group.get(), "index", {n}, index.data(),
                Meaning{"1", "0 .. N-1: the point cells of the XDMF sidecar"});
    write_texts_attribute(ctx, group.get(), "group_names", particles.group_names, false);
  }
  {
    const Handle group = create_group(ctx, file, "facets");
    write_array(ctx, group.get(), "vertices", {f, 3, 3},
                facets.vertices.empty() ? nullptr : facets.vertices[0][0].data(),
                Meaning{"m", "the three corners of each wall triangle (a moving wall: before it moves)"});
    write_array(ctx, group.get(), "group", {f}, facets.group.data(),
                Meaning{"1", "facet group of each triangle: an index into the attribute group_names"});
    write_array(ctx, group.get(), "wall", {f}, facets.wall.data(),
                Meaning{"1", "wall of each triangle: an index into the attribute wall_names"});
    write_array(ctx, group.get(), "removal_time", {f}, facets.removal_time.data(),
                Meaning{"s", "time from which each triangle's wall is gone (inf: never)"});
    write_texts_attribute(ctx, group.get(), "group_names", facets.group_names, false);
    write_texts_attribute(ctx, group.get(), "wall_names", facets.wall_names, false);
    if (moving != 0) {
      write_array(ctx, group.get(), "wall_velocity", {moving, 3}, facets.wall_velocity[0].data(),
                  Meaning{"m/s", "prescribed velocity of each wall while it moves (0: still)"});
      write_array(ctx, group.get(), "wall_motion_start", {moving}, facets.wall_motion_start.data(),
                  Meaning{"s", "when each wall starts to move"});
      write_array(ctx, group.get(), "wall_motion_end", {moving}, facets.wall_motion_end.data(),
                  Meaning{"s", "when each wall stops (inf: never)"});
    }
  }
  {
    const Handle frames = create_group(ctx, file, "frames");
    for (const Stream stream : {Stream::regular, Stream::highspeed}) {
      const Handle group = create_group(ctx, frames.get(), to_string(stream));
      StreamDatasets& datasets = impl_->stream(stream);
      datasets.time =
          create_appendable(ctx, group.get(), "time", H5T_IEEE_F64LE, {}, time_rows_per_chunk, true);
      describe(ctx, datasets.time.dataset.get(),
               {"s", "time of each frame since release; NaN: a frame not (yet) written"});
      for (std::size_t i = 0; i < frame_array_names.size(); ++i) {
        datasets.arrays[i] = create_appendable(ctx, group.get(), frame_array_names[i], H5T_IEEE_F32LE, {n, 3},
                                               frames_per_chunk, false);
        describe(ctx, datasets.arrays[i].dataset.get(),
                 Meaning{frame_array_meanings[i].first, frame_array_meanings[i].second});
      }
    }
  }
  create_group(ctx, file, "series");
  create_group(ctx, file, "events", 16);  // room in its header for a dozen event attributes
  impl_->flush();

  // Published (renamed to `path`, with its sidecar) at its first checkpoint: see the header.
  impl_->facets = facets;
  impl_->has_particle_index = true;
  impl_->partial_path = partial_path;
  impl_->published = false;
}

std::string build_code_version() {
  return DEBRISLAB_GIT_REVISION;
}

std::string last_writer_version(const Header& header) {
  const auto found = header.labels.find(resumed_by_label);
  if (found == header.labels.end() || found->second.empty()) return header.code_version;
  const std::string& entries = found->second;
  const std::size_t separator = entries.rfind("; ");
  const std::string last = separator == std::string::npos ? entries : entries.substr(separator + 2);
  return last.substr(0, last.find(' '));  // "<version> at t = ..." or "<version> before the release"
}

bool ended_in_motion(const std::map<std::string, double>& events) {
  return events.contains("release") && events.contains("end") && !events.contains("accumulation_complete");
}

Writer Writer::reopen(const std::string& path, double time) {
  Writer writer;
  Impl& impl = *writer.impl_;
  impl.ctx.path = path;
  const Header header = [&] {
    const Reader reader(path);
    impl.facets = reader.facets();
    return reader.header();
  }();
  impl.file = open_run_file(impl.ctx, H5F_ACC_RDWR);
  const Context& ctx = impl.ctx;
  const hid_t file = impl.file.get();
  impl.particle_count = stored_particle_count(ctx, file);
  if (last_writer_version(header) != build_code_version()) {
    const auto found = header.labels.find(resumed_by_label);
    const std::string before =
        found == header.labels.end() || found->second.empty() ? std::string() : found->second + "; ";
    const Handle labels = open_group(ctx, file, "labels");
    const std::string where = std::isinf(time) && time < 0.0 ? std::string("before the release")
                                                             : fmt::format("at t = {:.6g} s", time);
    write_text_attribute(ctx, labels.get(), resumed_by_label,
                         fmt::format("{}{} {}", before, build_code_version(), where));
  }

  for (const Stream stream : {Stream::regular, Stream::highspeed}) {
    StreamDatasets& datasets = impl.stream(stream);
    datasets = open_stream(ctx, file, stream, impl.particle_count);
    const std::vector<double> times = read_frame_times(ctx, datasets);
    const auto kept =
        static_cast<hsize_t>(std::upper_bound(times.begin(), times.end(), time) - times.begin());
    // Rows past `kept` become unwritten rows (NaN time) that the next appends overwrite.
    forget_rows(ctx, datasets.time, kept);
    datasets.frames = kept;
    datasets.last_time = kept > 0 ? times[kept - 1] : -std::numeric_limits<double>::infinity();
    datasets.times.assign(times.begin(), times.begin() + static_cast<std::ptrdiff_t>(kept));
  }
  impl.has_particle_index = H5Lexists(file, "/particles/index", H5P_DEFAULT) > 0;

  const Handle series_group = open_group(ctx, file, "series");
  for (const std::string& name : link_names(ctx, series_group.get())) {
    Impl::Series series;
    series.data = open_appendable(ctx, series_group.get(), name);
    const Handle attribute_owner{ctx.check_id(H5Oopen(series_group.get(), name.c_str(), H5P_DEFAULT),
                                              fmt::format("cannot open series {}", name)),
                                 H5Oclose};
    series.columns = read_texts_attribute(ctx, attribute_owner.get(), "columns");
    const std::size_t width = series.columns.size();
    if (series.data.row_dims != std::vector<hsize_t>{width}) {
      ctx.fail(fmt::format("series {} does not have one column a name in its attribute columns", name));
    }
    const std::vector<double> rows = read_rows<double>(ctx, series.data, 0, series.data.capacity);
    const std::size_t written = committed_rows(rows, width, false);
    hsize_t kept = 0;
    while (kept < written && rows[kept * width] <= time) ++kept;
    forget_rows(ctx, series.data, kept);
    series.rows = kept;
    impl.series.emplace(name, std::move(series));
  }

  const Handle events = open_group(ctx, file, "events");
  for (const std::string& name : attribute_names(ctx, events.get())) {
    if (read_number_attribute<double>(ctx, events.get(), name) > time) {
      ctx.check_status(H5Adelete(events.get(), name.c_str()), fmt::format("cannot drop event {}", name));
    }
  }
  impl.flush();
  impl.write_sidecar();
  return writer;
}

void Writer::append_frame(Stream stream, const Frame& frame) {
  Impl& impl = *impl_;
  const Context& ctx = impl.ctx;
  if (!impl.file.valid()) throw RunError(fmt::format("{}: append_frame after close", ctx.path));
  const std::array<const std::vector<std::array<float, 3>>*, 3> arrays = {&frame.position, &frame.velocity,
                                                                          &frame.angular_velocity};
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    if (arrays[i]->size() != impl.particle_count) {
      throw RunError(fmt::format("{}: frame at t = {} s has {} {} entries (expected {}, one a particle)",
                                 ctx.path, frame.time, arrays[i]->size(), frame_array_names[i],
                                 impl.particle_count));
    }
  }
  StreamDatasets& datasets = impl.stream(stream);
  if (!std::isfinite(frame.time) || !(frame.time > datasets.last_time)) {
    throw RunError(
        fmt::format("{}: frame time {} s of stream {} does not exceed the previous frame time {} s", ctx.path,
                    frame.time, to_string(stream), datasets.last_time));
  }
  const hsize_t row = datasets.frames;
  if (row >= datasets.capacity()) {
    datasets.set_capacities(ctx, row + frames_per_chunk);
    impl.flush();
  }
  // The arrays first, then the time that commits the frame: raw writes in program order.
  for (std::size_t i = 0; i < arrays.size(); ++i)
    write_row(ctx, datasets.arrays[i], row, arrays[i]->front().data());
  write_row(ctx, datasets.time, row, &frame.time);
  impl.flush();
  datasets.frames = row + 1;
  datasets.last_time = frame.time;
  datasets.times.push_back(frame.time);
}

void Writer::append_series(const std::string& name, const std::vector<std::string>& columns,
                           const std::vector<std::string>& units, const std::vector<double>& row) {
  Impl& impl = *impl_;
  const Context& ctx = impl.ctx;
  if (!impl.file.valid()) throw RunError(fmt::format("{}: append_series after close", ctx.path));
  auto found = impl.series.find(name);
  if (found == impl.series.end()) {
    check_object_name(ctx, "series", name);
    if (columns.empty() || columns.front() != "time") {
      throw RunError(fmt::format("{}: series {} must have \"time\" as its first column", ctx.path, name));
    }
    if (units.size() != columns.size()) {
      throw RunError(fmt::format("{}: series {} has {} columns and {} units (expected one unit a column)",
                                 ctx.path, name, columns.size(), units.size()));
    }
    const Handle group = open_group(ctx, impl.file.get(), "series");
    Impl::Series series;
    series.columns = columns;
    // Anonymous until complete and flushed, then linked (see write_checkpoint).
    series.data = create_appendable(ctx, impl.file.get(), "", H5T_IEEE_F64LE, {columns.size()},
                                    series_rows_per_chunk, true);
    series.data.name = name;
    write_texts_attribute(ctx, series.data.dataset.get(), "columns", columns, false);
    write_texts_attribute(ctx, series.data.dataset.get(), "units", units, false);
    set_capacity(ctx, series.data, series_rows_per_chunk);
    impl.flush();
    ctx.check_status(H5Olink(series.data.dataset.get(), group.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                     fmt::format("cannot link series {}", name));
    impl.flush();
    found = impl.series.emplace(name, std::move(series)).first;
  } else if (columns != found->second.columns) {
    throw RunError(fmt::format(
        "{}: series {} was started with other column names (expected the same columns)", ctx.path, name));
  }
  if (row.size() != found->second.columns.size()) {
    throw RunError(fmt::format("{}: row of {} values for series {} with {} columns", ctx.path, row.size(),
                               name, found->second.columns.size()));
  }
  if (!std::isfinite(row.front())) {
    throw RunError(
        fmt::format("{}: series {} row has time {} (expected a finite time)", ctx.path, name, row.front()));
  }
  Impl::Series& series = found->second;
  if (series.rows >= series.data.capacity) {
    set_capacity(ctx, series.data, series.rows + series_rows_per_chunk);
    impl.flush();
  }
  // The other columns first, then the time that commits the row.
  const hsize_t width = series.columns.size();
  write_block(ctx, series.data, {series.rows, 1}, {1, width - 1}, row.data() + 1);
  write_block(ctx, series.data, {series.rows, 0}, {1, 1}, row.data());
  impl.flush();
  ++series.rows;
}

void Writer::set_event(const std::string& name, double time) {
  Impl& impl = *impl_;
  if (!impl.file.valid()) throw RunError(fmt::format("{}: set_event after close", impl.ctx.path));
  check_object_name(impl.ctx, "event", name);
  const Handle events = open_group(impl.ctx, impl.file.get(), "events");
  write_number_attribute(impl.ctx, events.get(), name, time);
  impl.flush();
}

void Writer::set_parameter(const std::string& name, double value) {
  Impl& impl = *impl_;
  const Context& ctx = impl.ctx;
  if (!impl.file.valid()) throw RunError(fmt::format("{}: set_parameter after close", ctx.path));
  const ParameterMeaning meaning = known_parameter(ctx.path, name, value);
  const Handle parameters = open_group(ctx, impl.file.get(), "parameters");
  // Written as an anonymous dataset and linked once it is on disk (see write_checkpoint): the file holds the
  // old value or the new one, never a link to a dataset not yet written.
  const Handle space{ctx.check_id(H5Screate(H5S_SCALAR), "cannot create a dataspace"), H5Sclose};
  const Handle dataset{
      ctx.check_id(H5Dcreate_anon(parameters.get(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   fmt::format("cannot create dataset {}", name)),
      H5Dclose};
  describe(ctx, dataset.get(), Meaning{meaning.unit, meaning.description});
  ctx.check_status(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value),
                   fmt::format("cannot write dataset {}", name));
  impl.flush();
  if (link_exists(parameters.get(), name)) {
    ctx.check_status(H5Ldelete(parameters.get(), name.c_str(), H5P_DEFAULT),
                     fmt::format("cannot replace parameter {}", name));
  }
  ctx.check_status(H5Olink(dataset.get(), parameters.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                   fmt::format("cannot link parameter {}", name));
  impl.flush();
}

void Writer::write_checkpoint(const Checkpoint& checkpoint) {
  Impl& impl = *impl_;
  const Context& ctx = impl.ctx;
  if (!impl.file.valid()) throw RunError(fmt::format("{}: write_checkpoint after close", ctx.path));
  const hid_t file = impl.file.get();
  // The previous checkpoint was renamed to checkpoint_old last time. Deleting it frees its space, which the
  // new checkpoint may reuse only once the deletion is on disk: hence the flush.
  if (link_exists(file, "checkpoint_old")) {
    ctx.check_status(H5Ldelete(file, "checkpoint_old", H5P_DEFAULT), "cannot delete checkpoint_old");
    impl.flush();
  }
  // The new checkpoint is built as an anonymous group and flushed before any link points to it: HDF5 writes
  // the blocks of one flush in no particular order, and a link written before its target would leave a
  // dangling link that h5dump cannot follow (seen in the kill test).
  const Handle group{
      ctx.check_id(H5Gcreate_anon(file, group_creation_list(ctx, H5P_GROUP_CREATE, 4).get(), H5P_DEFAULT),
                   "cannot create the checkpoint group"),
      H5Gclose};
  {
    write_number_attribute(ctx, group.get(), "time", checkpoint.time);
    write_number_attribute(ctx, group.get(), "step", checkpoint.step);
    const Handle reals = create_group(ctx, group.get(), "reals");
    for (const auto& [name, values] : checkpoint.reals) {
      check_object_name(ctx, "checkpoint array", name);
      write_array(ctx, reals.get(), name, {values.size()}, values.data());
    }
    const Handle integers = create_group(ctx, group.get(), "integers");
    for (const auto& [name, values] : checkpoint.integers) {
      check_object_name(ctx, "checkpoint array", name);
      write_array(ctx, integers.get(), name, {values.size()}, values.data());
    }
  }
  impl.flush();
  // Both link changes are in the root group's header, one page written at once: old or new, never half.
  if (link_exists(file, "checkpoint")) {
    ctx.check_status(H5Lmove(file, "checkpoint", file, "checkpoint_old", H5P_DEFAULT, H5P_DEFAULT),
                     "cannot retire the previous checkpoint");
  }
  ctx.check_status(H5Olink(group.get(), file, "checkpoint", H5P_DEFAULT, H5P_DEFAULT),
                   "cannot install the new checkpoint");
  impl.flush();
  if (impl.published) {
    impl.write_sidecar();  // a run killed after this opens in ParaView up to here
  } else {
    impl.publish();
  }
}

void Writer::close() {
  if (!impl_ || !impl_->file.valid()) return;
  // A closed file holds exactly its rows, without the allocated spare ones.
  for (StreamDatasets& datasets : impl_->streams) datasets.set_capacities(impl_->ctx, datasets.frames);
  for (auto& [name, series] : impl_->series) set_capacity(impl_->ctx, series.data, series.rows);
  impl_->flush();
  if (!impl_->file.reset()) impl_->ctx.fail("cannot close the file");
  if (impl_->published) {
    impl_->write_sidecar();
  } else {
    impl_->publish();
  }
}

// =========================================================================================================
// Reader

struct Reader::Impl {
  Context ctx;
  Handle file;
  Header header;
  Particles particles;
  Facets facets;
  std::array<StreamDatasets, 2> streams;
  std::array<std::vector<double>, 2> times;
  std::vector<std::string> unknown_parameters;

  const StreamDatasets& stream(Stream which) const { return streams[static_cast<std::size_t>(which)]; }
  const std::vector<double>& stream_times(Stream which) const {
    return times[static_cast<std::size_t>(which)];
  }
};

Reader::Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Impl& impl = *impl_;
  impl.ctx.path = path;
  impl.ctx.reading = true;
  impl.file = open_run_file(impl.ctx, H5F_ACC_RDONLY);
  const Context& ctx = impl.ctx;
  const hid_t file = impl.file.get();

  Header& header = impl.header;
  header.code_version = read_text_attribute(ctx, file, "code_version");
  header.scene_path = read_text_attribute(ctx, file, "scene_path");
  header.scene_text = read_text_attribute(ctx, file, "scene_text");
  header.scene_hash = read_text_attribute(ctx, file, "scene_hash");
  if (H5Aexists(file, "input_files") > 0) header.input_files = read_text_attribute(ctx, file, "input_files");
  header.seed = read_number_attribute<std::uint64_t>(ctx, file, "seed");
  header.time_step = read_number_attribute<double>(ctx, file, "time_step");
  header.thread_count = static_cast<int>(read_number_attribute<std::int64_t>(ctx, file, "thread_count"));
  {
    // Format 2: one scalar dataset a parameter; format 1: one attribute each.
    const Handle parameters = open_group(ctx, file, "parameters");
    for (const std::string& name : link_names(ctx, parameters.get())) {
      header.parameters[name] = read_scalar(ctx, parameters.get(), name);
    }
    for (const std::string& name : attribute_names(ctx, parameters.get())) {
      header.parameters[name] = read_number_attribute<double>(ctx, parameters.get(), name);
    }
    for (const auto& [name, value] : header.parameters) {
      if (!parameter_meaning(name)) impl.unknown_parameters.push_back(name);
    }
    const Handle labels = open_group(ctx, file, "labels");
    for (const std::string& name : attribute_names(ctx, labels.get())) {
      header.labels[name] = read_text_attribute(ctx, labels.get(), name);
    }
  }
  {
    const Handle group = open_group(ctx, file, "particles");
    Particles& particles = impl.particles;
    particles.radius = read_array<double>(ctx, group.get(), "radius", {});
    const std::size_t n = particles.radius.size();
    particles.density = read_array<double>(ctx, group.get(), "density", {});
    particles.group = read_array<std::int32_t>(ctx, group.get(), "group", {});
    particles.size_class = read_array<std::int32_t>(ctx, group.get(), "size_class", {});
    if (link_exists(group.get(), "size_class_lower_diameter")) {
      particles.size_class_lower_diameter =
          read_array<double>(ctx, group.get(), "size_class_lower_diameter", {});
      particles.size_class_upper_diameter =
          read_array<double>(ctx, group.get(), "size_class_upper_diameter", {});
    }
    if (particles.density.size() != n || particles.group.size() != n || particles.size_class.size() != n) {
      ctx.fail(fmt::format(
          "particle datasets differ in length (expected {} entries each, as /particles/radius)", n));
    }
    particles.group_names = read_texts_attribute(ctx, group.get(), "group_names");
  }
  {
    const Handle group = open_group(ctx, file, "facets");
    Facets& facets = impl.facets;
    hsize_t count = 0;
    const std::vector<double> corners = read_array<double>(ctx, group.get(), "vertices", {3, 3}, &count);
    facets.vertices.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      for (std::size_t corner = 0; corner < 3; ++corner) {
        for (std::size_t axis = 0; axis < 3; ++axis)
          facets.vertices[i][corner][axis] = corners[9 * i + 3 * corner + axis];
      }
    }
    facets.group = read_array<std::int32_t>(ctx, group.get(), "group", {});
    facets.wall = read_array<std::int32_t>(ctx, group.get(), "wall", {});
    facets.removal_time = read_array<double>(ctx, group.get(), "removal_time", {});
    if (facets.group.size() != count || facets.wall.size() != count || facets.removal_time.size() != count) {
      ctx.fail(fmt::format("facet datasets differ in length (expected {} entries each, as /facets/vertices)",
                           count));
    }
    facets.group_names = read_texts_attribute(ctx, group.get(), "group_names");
    if (H5Aexists(group.get(), "wall_names") > 0)
      facets.wall_names = read_texts_attribute(ctx, group.get(), "wall_names");
    if (link_exists(group.get(), "wall_velocity")) {
      hsize_t walls = 0;
      const std::vector<double> velocity = read_array<double>(ctx, group.get(), "wall_velocity", {3}, &walls);
      facets.wall_velocity.resize(walls);
      for (std::size_t w = 0; w < walls; ++w)
        facets.wall_velocity[w] = {velocity[3 * w], velocity[3 * w + 1], velocity[3 * w + 2]};
      facets.wall_motion_start = read_array<double>(ctx, group.get(), "wall_motion_start", {});
      facets.wall_motion_end = read_array<double>(ctx, group.get(), "wall_motion_end", {});
      if (walls != facets.wall_names.size() || facets.wall_motion_start.size() != walls ||
          facets.wall_motion_end.size() != walls) {
        ctx.fail(
            fmt::format("wall motion datasets differ in length (expected {} entries each, one a wall "
                        "of the attribute wall_names)",
                        facets.wall_names.size()));
      }
    }
  }
  for (const Stream stream : {Stream::regular, Stream::highspeed}) {
    const auto index = static_cast<std::size_t>(stream);
    impl.streams[index] = open_stream(ctx, file, stream, impl.particles.radius.size());
    impl.times[index] = read_frame_times(ctx, impl.streams[index]);
  }
}

Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

const std::string& Reader::path() const {
  return impl_->ctx.path;
}
const Header& Reader::header() const {
  return impl_->header;
}
const std::vector<std::string>& Reader::unknown_parameters() const {
  return impl_->unknown_parameters;
}
const Particles& Reader::particles() const {
  return impl_->particles;
}
const Facets& Reader::facets() const {
  return impl_->facets;
}

std::vector<double> Reader::frame_times(Stream stream) const {
  return impl_->stream_times(stream);
}

Frame Reader::frame(Stream stream, std::size_t index) const {
  const Impl& impl = *impl_;
  const std::vector<double>& times = impl.stream_times(stream);
  if (index >= times.size()) {
    throw InputError(fmt::format("{}: frame {} of stream {} does not exist (the stream has {} frames)",
                                 impl.ctx.path, index, to_string(stream), times.size()));
  }
  const StreamDatasets& datasets = impl.stream(stream);
  Frame frame;
  frame.time = times[index];
  std::array<std::vector<std::array<float, 3>>*, 3> outputs = {&frame.position, &frame.velocity,
                                                               &frame.angular_velocity};
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::vector<float> values = read_rows<float>(impl.ctx, datasets.arrays[i], index, 1);
    outputs[i]->resize(values.size() / 3);
    std::copy(values.begin(), values.end(), outputs[i]->front().data());
  }
  return frame;
}

FrameIndex Reader::frame_index_at(double time) const {
  const double tolerance = 0.5 * impl_->header.time_step;
  std::string nearest;
  for (const Stream stream : {Stream::regular, Stream::highspeed}) {
    const std::vector<double>& t = impl_->stream_times(stream);
    if (t.empty()) continue;
    // The frames on either side of `time` (one frame before the first or after the last).
    const auto after = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), time) - t.begin());
    const std::size_t high = std::min(after, t.size() - 1);
    const std::size_t low = after == 0 ? 0 : after - 1;
    const std::size_t best = std::abs(t[low] - time) <= std::abs(t[high] - time) ? low : high;
    if (std::abs(t[best] - time) <= tolerance) return {stream, best};
    nearest += nearest.empty() ? "" : "; ";
    nearest += low == high ? fmt::format("{} frame at {:g} s", to_string(stream), t[low])
                           : fmt::format("{} frames at {:g} and {:g} s", to_string(stream), t[low], t[high]);
  }
  const std::vector<double>& regular = impl_->stream_times(Stream::regular);
  const std::vector<double>& highspeed = impl_->stream_times(Stream::highspeed);
  if (regular.empty() && highspeed.empty())
    throw InputError(fmt::format("{}: the run file has no frames (asked for t = {:g} s): {}", impl_->ctx.path,
                                 time, why_no_frames()));
  throw InputError(fmt::format(
      "{}: no frame at t = {:g} s (nearest: {}; {} regular and {} high-speed frames, the last at {:g} s)",
      impl_->ctx.path, time, nearest, regular.size(), highspeed.size(),
      std::max(regular.empty() ? -HUGE_VAL : regular.back(),
               highspeed.empty() ? -HUGE_VAL : highspeed.back())));
}

FrameIndex Reader::last_frame_index() const {
  const std::vector<double>& regular = impl_->stream_times(Stream::regular);
  const std::vector<double>& highspeed = impl_->stream_times(Stream::highspeed);
  if (regular.empty() && highspeed.empty())
    throw InputError(fmt::format("{}: the run file has no frames", impl_->ctx.path));
  const double tolerance = 0.5 * impl_->header.time_step;
  if (highspeed.empty() || (!regular.empty() && regular.back() >= highspeed.back() - tolerance))
    return {Stream::regular, regular.size() - 1};
  return {Stream::highspeed, highspeed.size() - 1};
}

std::map<std::string, double> Reader::events() const {
  const Context& ctx = impl_->ctx;
  const Handle events = open_group(ctx, impl_->file.get(), "events");
  std::map<std::string, double> result;
  for (const std::string& name : attribute_names(ctx, events.get())) {
    result[name] = read_number_attribute<double>(ctx, events.get(), name);
  }
  return result;
}

std::vector<std::string> Reader::series_names() const {
  const Handle group = open_group(impl_->ctx, impl_->file.get(), "series");
  return link_names(impl_->ctx, group.get());
}

std::vector<std::string> Reader::series_columns(const std::string& name) const {
  const Context& ctx = impl_->ctx;
  const Handle group = open_group(ctx, impl_->file.get(), "series");
  if (name.empty() || !link_exists(group.get(), name)) {
    const std::vector<std::string> names = link_names(ctx, group.get());
    throw InputError(
        fmt::format("{}: no series \"{}\" (the file has: {})", ctx.path, name, fmt::join(names, ", ")));
  }
  const Handle dataset = open_dataset(ctx, group.get(), name);
  return read_texts_attribute(ctx, dataset.get(), "columns");
}

std::vector<std::string> Reader::series_units(const std::string& name) const {
  const Context& ctx = impl_->ctx;
  const std::size_t columns = series_columns(name).size();
  const Handle group = open_group(ctx, impl_->file.get(), "series");
  const Handle dataset = open_dataset(ctx, group.get(), name);
  if (H5Aexists(dataset.get(), "units") <= 0) return std::vector<std::string>(columns);  // format 1
  return read_texts_attribute(ctx, dataset.get(), "units");
}

std::vector<LostRecord> Reader::lost_particles() const {
  std::vector<LostRecord> lost;
  const std::vector<std::string> names = series_names();
  if (std::find(names.begin(), names.end(), "lost") == names.end()) return lost;
  const std::vector<std::string> columns = series_columns("lost");
  const auto column = std::find(columns.begin(), columns.end(), "particle");
  if (column == columns.end()) {
    throw InputError(fmt::format("{}: series 'lost' has no column 'particle'", impl_->ctx.path));
  }
  const auto c = static_cast<std::size_t>(column - columns.begin());
  const std::size_t n = particles().radius.size();
  for (const std::vector<double>& row : series("lost")) {
    const double id = row[c];
    if (!(id >= 0.0 && id < static_cast<double>(n)) || id != std::floor(id)) {
      throw InputError(fmt::format("{}: series 'lost' names particle {}; expected an index below {}",
                                   impl_->ctx.path, id, n));
    }
    lost.push_back({static_cast<std::size_t>(id), row[0]});
  }
  return lost;
}

std::vector<std::vector<double>> Reader::series(const std::string& name) const {
  const Context& ctx = impl_->ctx;
  const std::vector<std::string> columns = series_columns(name);
  const Handle group = open_group(ctx, impl_->file.get(), "series");
  hsize_t capacity = 0;
  const std::vector<double> values = read_array<double>(ctx, group.get(), name, {columns.size()}, &capacity);
  // Rows with a NaN time were allocated but not written (the file of a killed run).
  const std::size_t rows = committed_rows(values, columns.size(), false);
  std::vector<std::vector<double>> result(rows);
  for (std::size_t row = 0; row < rows; ++row) {
    result[row].assign(values.begin() + static_cast<std::ptrdiff_t>(row * columns.size()),
                       values.begin() + static_cast<std::ptrdiff_t>((row + 1) * columns.size()));
  }
  return result;
}

bool Reader::has_checkpoint() const {
  return link_exists(impl_->file.get(), "checkpoint");
}

std::string Reader::why_no_frames() const {
  const auto ran = events();
  if (ran.contains("failed")) return "the run failed before its first frame (a lab run: before its release)";
  if (!ran.contains("end") && has_checkpoint()) {
    return fmt::format(
        "the run stopped before its first frame (a lab run: while its fill settled); `debrislab simulate "
        "--resume {}` continues it",
        impl_->ctx.path);
  }
  return "expected a run that wrote frames";
}

Checkpoint Reader::checkpoint() const {
  const Context& ctx = impl_->ctx;
  if (!has_checkpoint()) throw InputError(fmt::format("{}: the run file holds no checkpoint", ctx.path));
  const Handle group = open_group(ctx, impl_->file.get(), "checkpoint");
  Checkpoint checkpoint;
  checkpoint.time = read_number_attribute<double>(ctx, group.get(), "time");
  checkpoint.step = read_number_attribute<std::int64_t>(ctx, group.get(), "step");
  const Handle reals = open_group(ctx, group.get(), "reals");
  for (const std::string& name : link_names(ctx, reals.get())) {
    checkpoint.reals[name] = read_array<double>(ctx, reals.get(), name, {});
  }
  const Handle integers = open_group(ctx, group.get(), "integers");
  for (const std::string& name : link_names(ctx, integers.get())) {
    checkpoint.integers[name] = read_array<std::int64_t>(ctx, integers.get(), name, {});
  }
  return checkpoint;
}

const char* to_string(Stream stream) {
  return stream == Stream::regular ? "regular" : "highspeed";
}

}  // namespace debrislab::runfile
