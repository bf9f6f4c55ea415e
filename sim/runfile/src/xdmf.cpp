// The XDMF 3 sidecar: a small XML file beside RUN.h5 that tells ParaView (its Xdmf3 readers, on libxdmf3) how
// to read the frames as time series of points and the walls as a triangle mesh. The data stay in the .h5.
//
// Frame k of a stream is addressed in libxdmf3's own hyperslab syntax, "RUN.h5:/frames/S/position|k 0 0:1 1
// 1:1 N 3:K N 3" (start, stride, count and the stored dataspace), because libxdmf3 reads XDMF 2's HyperSlab
// DataItem wrong (values interleaved across frames). Each particle is a Polyvertex cell of its own, with
// the connectivity /particles/index (0 .. N-1): without connectivity libxdmf3 builds no cells. Walls named
// boundary_* (the fence, the laboratory floor) are left out, and a wall removed during the run (the bin's
// gate) is in the walls' grids only before its removal time.
#include "xdmf.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "run_file_hdf5.hpp"

namespace debrislab::runfile::detail {

constexpr std::array<Stream, 2> kStreams = {Stream::regular, Stream::highspeed};
constexpr std::array<const char*, 3> kFrameArrays = {"position", "velocity", "angular_velocity"};

namespace {

std::string escape_xml(const std::string& text) {
  std::string escaped;
  for (const char c : text) {
    switch (c) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      default:
        escaped += c;
    }
  }
  return escaped;
}

std::string frame_item(const std::string& file, const char* stream, std::size_t array, std::size_t frame,
                       std::uint64_t rows, std::size_t particles, const std::string& indent) {
  return fmt::format(
      "{}<DataItem Dimensions=\"{n} 3\" NumberType=\"Float\" Precision=\"4\" Format=\"HDF\">"
      "{file}:/frames/{stream}/{set}|{k} 0 0:1 1 1:1 {n} 3:{rows} {n} 3</DataItem>\n",
      indent, fmt::arg("n", particles), fmt::arg("file", file), fmt::arg("stream", stream),
      fmt::arg("set", kFrameArrays[array]), fmt::arg("k", frame), fmt::arg("rows", rows));
}

/// The walls' grid at time `time`: the facets that are no boundary and not yet removed, as triangles of the
/// stored corner points (facet f: points 3f, 3f + 1, 3f + 2), with their group and wall as cell data.
std::string walls_grid(const XdmfLayout& layout, const std::string& file, const std::string& name,
                       double time, bool timed, const std::string& indent) {
  const Facets& facets = *layout.facets;
  std::vector<std::size_t> present;
  for (std::size_t f = 0; f < facets.vertices.size(); ++f) {
    if (!facets.is_boundary(f) && facets.removal_time[f] > time) present.push_back(f);
  }
  std::string xml = fmt::format("{}<Grid Name=\"{}\" GridType=\"Uniform\">\n", indent, name);
  if (timed) xml += fmt::format("{}  <Time Value=\"{:.17g}\"/>\n", indent, time);
  xml +=
      fmt::format("{}  <Topology TopologyType=\"Triangle\" NumberOfElements=\"{}\" NodesPerElement=\"3\">\n",
                  indent, present.size());
  xml += fmt::format("{}    <DataItem Dimensions=\"{} 3\" NumberType=\"Int\" Format=\"XML\">\n", indent,
                     present.size());
  for (const std::size_t f : present)
    xml += fmt::format("{}      {} {} {}\n", indent, 3 * f, 3 * f + 1, 3 * f + 2);
  xml += fmt::format("{}    </DataItem>\n{}  </Topology>\n", indent, indent);
  xml += fmt::format("{}  <Geometry GeometryType=\"XYZ\">\n", indent);
  xml += fmt::format(
      "{}    <DataItem Dimensions=\"{} 3\" NumberType=\"Float\" Precision=\"8\" "
      "Format=\"HDF\">{}:/facets/vertices</DataItem>\n",
      indent, 3 * facets.vertices.size(), file);
  xml += fmt::format("{}  </Geometry>\n", indent);
  for (const auto& [attribute, values] :
       {std::pair{"group", &facets.group}, std::pair{"wall", &facets.wall}}) {
    xml += fmt::format("{}  <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n", indent,
                       attribute);
    xml += fmt::format("{}    <DataItem Dimensions=\"{}\" NumberType=\"Int\" Format=\"XML\">", indent,
                       present.size());
    for (std::size_t k = 0; k < present.size(); ++k) {
      xml += fmt::format("{}{}", k == 0 ? "" : " ", (*values)[present[k]]);
    }
    xml += fmt::format("</DataItem>\n{}  </Attribute>\n", indent);
  }
  xml += fmt::format("{}</Grid>\n", indent);
  return xml;
}

}  // namespace

std::string xdmf_text(const XdmfLayout& layout) {
  const std::string file = escape_xml(layout.h5_name);
  const Facets& facets = *layout.facets;
  const std::size_t n = layout.particles;
  std::string xml;
  xml += "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n";
  xml += fmt::format(
      "<!-- debrislab run {}: {} particles, {} regular and {} high-speed frames, {} wall facets; for "
      "ParaView's "
      "Xdmf3 readers (libxdmf3) -->\n",
      file, n, layout.streams[0].times.size(), layout.streams[1].times.size(), facets.vertices.size());
  xml += "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n  <Domain>\n";

  // Walls: one grid, or one a removal time within the run when walls are removed.
  std::set<double> removals;
  double first_time = 0.0, last_time = 0.0;
  for (const XdmfStream& stream : layout.streams) {
    if (stream.times.empty()) continue;
    first_time = std::min(first_time, stream.times.front());
    last_time = std::max(last_time, stream.times.back());
  }
  for (std::size_t f = 0; f < facets.vertices.size(); ++f) {
    const double t = facets.removal_time[f];
    if (!facets.is_boundary(f) && std::isfinite(t) && t > first_time && t <= last_time) removals.insert(t);
  }
  if (removals.empty()) {
    xml += walls_grid(layout, file, "walls", first_time, false, "    ");
  } else {
    xml += "    <Grid Name=\"walls\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    xml += walls_grid(layout, file, "walls_0", first_time, true, "      ");
    std::size_t k = 1;
    for (const double t : removals)
      xml += walls_grid(layout, file, fmt::format("walls_{}", k++), t, true, "      ");
    xml += "    </Grid>\n";
  }

  for (std::size_t s = 0; s < layout.streams.size(); ++s) {
    const XdmfStream& stream = layout.streams[s];
    if (stream.times.empty()) continue;
    const char* group = to_string(kStreams[s]);
    xml += fmt::format(
        "    <Grid Name=\"particles_{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n", group);
    for (std::size_t k = 0; k < stream.times.size(); ++k) {
      xml += fmt::format("      <Grid Name=\"{}_{:06d}\" GridType=\"Uniform\">\n", group, k);
      xml += fmt::format("        <Time Value=\"{:.17g}\"/>\n", stream.times[k]);
      if (layout.has_particle_index) {
        xml += fmt::format(
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\" NodesPerElement=\"1\">\n"
            "          <DataItem Dimensions=\"{n} 1\" NumberType=\"Int\" Precision=\"4\" "
            "Format=\"HDF\">{file}:/particles/index</DataItem>\n"
            "        </Topology>\n",
            fmt::arg("n", n), fmt::arg("file", file));
      } else {
        xml += fmt::format(
            "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n",
            n);
      }
      xml += "        <Geometry GeometryType=\"XYZ\">\n";
      xml += frame_item(file, group, 0, k, stream.stored_rows[0], n, "          ");
      xml += "        </Geometry>\n";
      for (const auto& [name, type] :
           {std::pair{"radius", "Float\" Precision=\"8"}, std::pair{"size_class", "Int\" Precision=\"4"}}) {
        xml +=
            fmt::format("        <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Node\">\n", name);
        xml += fmt::format(
            "          <DataItem Dimensions=\"{}\" NumberType=\"{}\" "
            "Format=\"HDF\">{}:/particles/{}</DataItem>\n",
            n, type, file, name);
        xml += "        </Attribute>\n";
      }
      for (std::size_t a = 1; a < kFrameArrays.size(); ++a) {
        xml += fmt::format("        <Attribute Name=\"{}\" AttributeType=\"Vector\" Center=\"Node\">\n",
                           kFrameArrays[a]);
        xml += frame_item(file, group, a, k, stream.stored_rows[a], n, "          ");
        xml += "        </Attribute>\n";
      }
      xml += "      </Grid>\n";
    }
    xml += "    </Grid>\n";
  }
  xml += "  </Domain>\n</Xdmf>\n";
  return xml;
}

std::string write_xdmf_text(const std::string& run_path, const std::string& text) {
  std::filesystem::path xdmf_path(run_path);
  xdmf_path.replace_extension(".xdmf");
  write_output_file(xdmf_path.string(), text, "XDMF sidecar");  // a reader never sees half a sidecar
  return xdmf_path.string();
}

}  // namespace debrislab::runfile::detail

namespace debrislab::runfile {
namespace {

using detail::Handle;

/// The extent along K of a frame dataset (after a killed run it may exceed the count of complete frames: the
/// hyperslabs must describe the dataset as stored), and whether /particles/index exists.
struct StoredShape {
  std::array<std::array<std::uint64_t, 3>, 2> rows{};
  bool has_particle_index = false;
};

StoredShape stored_shape(const std::string& run_path) {
  StoredShape shape;
  const Handle file{H5Fopen(run_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (!file.valid()) {
    const std::string reason = detail::hdf5_error_text();
    throw InputError(fmt::format("{}: cannot open the run file (HDF5: {})", run_path, reason));
  }
  shape.has_particle_index = H5Lexists(file.get(), "/particles/index", H5P_DEFAULT) > 0;
  for (std::size_t s = 0; s < 2; ++s) {
    for (std::size_t a = 0; a < 3; ++a) {
      const std::string path =
          fmt::format("/frames/{}/{}", to_string(detail::kStreams[s]), detail::kFrameArrays[a]);
      const Handle dataset{H5Dopen2(file.get(), path.c_str(), H5P_DEFAULT), H5Dclose};
      const Handle space{dataset.valid() ? H5Dget_space(dataset.get()) : H5I_INVALID_HID, H5Sclose};
      hsize_t dims[3] = {0, 0, 0};
      if (!space.valid() || H5Sget_simple_extent_ndims(space.get()) != 3 ||
          H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0) {
        const std::string reason = detail::hdf5_error_text();
        throw InputError(fmt::format("{}: cannot read the shape of {} (HDF5: {})", run_path, path, reason));
      }
      shape.rows[s][a] = dims[0];
    }
  }
  return shape;
}

}  // namespace

std::string write_xdmf(const std::string& run_path) {
  const Reader run(run_path);
  const StoredShape shape = stored_shape(run_path);
  detail::XdmfLayout layout;
  layout.h5_name = std::filesystem::path(run_path).filename().string();
  layout.particles = run.particles().radius.size();
  layout.has_particle_index = shape.has_particle_index;
  layout.facets = &run.facets();
  for (const Stream stream : {Stream::regular, Stream::highspeed}) {
    const auto s = static_cast<std::size_t>(stream);
    layout.streams[s].times = run.frame_times(stream);
    layout.streams[s].stored_rows = shape.rows[s];
  }
  return detail::write_xdmf_text(run_path, detail::xdmf_text(layout));
}

}  // namespace debrislab::runfile
