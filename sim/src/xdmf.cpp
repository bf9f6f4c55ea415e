// The XDMF 3 sidecar: a small XML file beside RUN.h5 that tells ParaView (Xdmf3 reader) how to read the
// frames as a time series of points and the walls as a triangle mesh. The data stay in the .h5; every frame
// is a hyperslab [k, 0:N, 0:3] of /frames/regular/{position,velocity,angular_velocity}.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "run_file_hdf5.hpp"

namespace debrislab::runfile {
namespace {

using detail::Handle;

// The extent of a frame dataset along its first axis, which after a killed run may exceed the count of
// complete frames; the hyperslab references must describe the dataset as it is stored.
hsize_t stored_rows(const std::string& run_path, const std::string& dataset_path) {
  const Handle file{H5Fopen(run_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  const Handle dataset{
      file.valid() ? H5Dopen2(file.get(), dataset_path.c_str(), H5P_DEFAULT) : H5I_INVALID_HID, H5Dclose};
  const Handle space{dataset.valid() ? H5Dget_space(dataset.get()) : H5I_INVALID_HID, H5Sclose};
  hsize_t dims[3] = {0, 0, 0};
  if (!space.valid() || H5Sget_simple_extent_ndims(space.get()) != 3 ||
      H5Sget_simple_extent_dims(space.get(), dims, nullptr) < 0) {
    const std::string reason = detail::hdf5_error_text();
    throw InputError(
        fmt::format("{}: cannot read the shape of {} (HDF5: {})", run_path, dataset_path, reason));
  }
  return dims[0];
}

std::string frame_slab(const std::string& h5_name, const std::string& dataset, std::size_t frame,
                       hsize_t rows, std::size_t particles) {
  return fmt::format(
      "          <DataItem ItemType=\"HyperSlab\" Dimensions=\"1 {n} 3\" Type=\"HyperSlab\">\n"
      "            <DataItem Dimensions=\"3 3\" NumberType=\"UInt\" Format=\"XML\">{k} 0 0 1 1 1 1 {n} "
      "3</DataItem>\n"
      "            <DataItem Dimensions=\"{rows} {n} 3\" NumberType=\"Float\" Precision=\"4\" "
      "Format=\"HDF\">{file}:/frames/regular/{set}</DataItem>\n"
      "          </DataItem>\n",
      fmt::arg("n", particles), fmt::arg("k", frame), fmt::arg("rows", rows), fmt::arg("file", h5_name),
      fmt::arg("set", dataset));
}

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

}  // namespace

std::string write_xdmf(const std::string& run_path) {
  const Reader run(run_path);
  const std::filesystem::path h5_path(run_path);
  std::filesystem::path xdmf_path = h5_path;
  xdmf_path.replace_extension(".xdmf");
  // Relative reference: RUN.h5 and RUN.xdmf can be moved together.
  const std::string h5_name = escape_xml(h5_path.filename().string());

  const std::size_t particles = run.particles().radius.size();
  const std::size_t facets = run.facets().vertices.size();
  const std::vector<double> times = run.frame_times(Stream::regular);
  std::vector<hsize_t> rows;
  for (const char* name : {"position", "velocity", "angular_velocity"}) {
    rows.push_back(stored_rows(run_path, fmt::format("/frames/regular/{}", name)));
  }

  std::string xml;
  xml += "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n";
  xml += fmt::format("<!-- debrislab run {}: {} particles, {} regular frames, {} wall facets -->\n", h5_name,
                     particles, times.size(), facets);
  xml += "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n  <Domain>\n";
  if (facets > 0) {
    xml += "    <Grid Name=\"walls\" GridType=\"Uniform\">\n";
    xml += fmt::format(
        "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"{}\" NodesPerElement=\"3\">\n", facets);
    // Corners are stored per facet ([F,3,3]), so facet f uses points 3f, 3f+1, 3f+2.
    xml += fmt::format("        <DataItem Dimensions=\"{} 3\" NumberType=\"Int\" Format=\"XML\">\n", facets);
    for (std::size_t f = 0; f < facets; ++f)
      xml += fmt::format("          {} {} {}\n", 3 * f, 3 * f + 1, 3 * f + 2);
    xml += "        </DataItem>\n      </Topology>\n";
    xml += "      <Geometry GeometryType=\"XYZ\">\n";
    xml += fmt::format(
        "        <DataItem Dimensions=\"{} 3 3\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{}:/facets/vertices</DataItem>\n",
        facets, h5_name);
    xml += "      </Geometry>\n";
    for (const char* name : {"group", "wall"}) {
      xml += fmt::format("      <Attribute Name=\"{}\" AttributeType=\"Scalar\" Center=\"Cell\">\n", name);
      xml += fmt::format(
          "        <DataItem Dimensions=\"{}\" NumberType=\"Int\" Precision=\"4\" "
          "Format=\"HDF\">{}:/facets/{}"
          "</DataItem>\n",
          facets, h5_name, name);
      xml += "      </Attribute>\n";
    }
    xml += "    </Grid>\n";
  }
  xml += "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    xml += fmt::format("      <Grid Name=\"frame_{:06d}\" GridType=\"Uniform\">\n", k);
    xml += fmt::format("        <Time Value=\"{:.17g}\"/>\n", times[k]);
    xml += fmt::format(
        "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n",
        particles);
    xml += "        <Geometry GeometryType=\"XYZ\">\n";
    xml += frame_slab(h5_name, "position", k, rows[0], particles);
    xml += "        </Geometry>\n";
    xml += "        <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    xml += fmt::format(
        "          <DataItem Dimensions=\"{}\" NumberType=\"Float\" Precision=\"8\" "
        "Format=\"HDF\">{}:/particles/radius</DataItem>\n",
        particles, h5_name);
    xml += "        </Attribute>\n";
    xml += "        <Attribute Name=\"size_class\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    xml += fmt::format(
        "          <DataItem Dimensions=\"{}\" NumberType=\"Int\" Precision=\"4\" "
        "Format=\"HDF\">{}:/particles/size_class</DataItem>\n",
        particles, h5_name);
    xml += "        </Attribute>\n";
    xml += "        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    xml += frame_slab(h5_name, "velocity", k, rows[1], particles);
    xml += "        </Attribute>\n";
    xml += "        <Attribute Name=\"angular_velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    xml += frame_slab(h5_name, "angular_velocity", k, rows[2], particles);
    xml += "        </Attribute>\n";
    xml += "      </Grid>\n";
  }
  xml += "    </Grid>\n  </Domain>\n</Xdmf>\n";

  // Written beside and renamed, so that a reader never sees half a sidecar.
  const std::string partial = xdmf_path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << xml;
    out.close();
    if (!out) throw RunError(fmt::format("{}: cannot write the XDMF sidecar", partial));
  }
  std::error_code error;
  std::filesystem::rename(partial, xdmf_path, error);
  if (error) {
    throw RunError(fmt::format("{}: cannot rename the XDMF sidecar to {} ({})", partial, xdmf_path.string(),
                               error.message()));
  }
  return xdmf_path.string();
}

}  // namespace debrislab::runfile
