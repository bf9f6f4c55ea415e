#include "debrislab/render/export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSTLWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::render {
namespace {

// Lost particles: deleted by the run at the time they left the domain.
std::vector<bool> present_at(const runfile::Reader& reader, double time) {
  std::vector<bool> present(reader.particles().radius.size(), true);
  for (const runfile::LostRecord& lost : reader.lost_particles()) {
    if (lost.time <= time) present[lost.particle] = false;
  }
  return present;
}

// Every export is written under a temporary name and renamed when complete (OutputFile): a failed export
// leaves no file that looks whole, and an earlier file of that name stays.
std::ofstream open_export(const OutputFile& file) {
  std::ofstream out(file.temporary());
  if (!out) file.fail_with_errno();
  return out;
}

void finish_export(std::ofstream& out, OutputFile& file) {
  out.close();
  if (!out) file.fail_with_errno();
  file.commit();
}

// Values print in the shortest form that reads back as the same double (a float32 frame value widened to
// double included), so that a file read back holds exactly the frame's numbers.
double wide(float value) {
  return static_cast<double>(value);
}

void write_lammps(const runfile::Reader& reader, const runfile::Frame& frame,
                  const std::vector<bool>& present, const std::string& output) {
  const runfile::Particles& particles = reader.particles();
  std::size_t count = 0;
  std::array<double, 3> low{HUGE_VAL, HUGE_VAL, HUGE_VAL}, high{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  double largest = 0.0;
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    ++count;
    largest = std::max(largest, particles.radius[i]);
    for (std::size_t a = 0; a < 3; ++a) {
      low[a] = std::min(low[a], static_cast<double>(frame.position[i][a]) - particles.radius[i]);
      high[a] = std::max(high[a], static_cast<double>(frame.position[i][a]) + particles.radius[i]);
    }
  }
  // The box holds the spheres and the walls, with a diameter to spare.
  for (const auto& triangle : reader.facets().vertices) {
    for (const auto& corner : triangle) {
      for (std::size_t a = 0; a < 3; ++a) {
        low[a] = std::min(low[a], corner[a]);
        high[a] = std::max(high[a], corner[a]);
      }
    }
  }
  OutputFile file(output, "export");
  std::ofstream out = open_export(file);
  out << fmt::format(
      "LAMMPS data file: {} at t = {:.9g} s, written by debrislab export (units si, atom_style sphere)\n\n",
      reader.path(), frame.time);
  out << fmt::format("{} atoms\n{} atom types\n\n", count,
                     std::max<std::size_t>(1, particles.group_names.size()));
  constexpr std::array<const char*, 3> axes = {"x", "y", "z"};
  for (std::size_t a = 0; a < 3; ++a) {
    out << fmt::format("{} {} {}lo {}hi\n", low[a] - 2.0 * largest, high[a] + 2.0 * largest, axes[a],
                       axes[a]);
  }
  out << "\nAtoms # sphere: id type diameter density x y z\n\n";
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    const auto& p = frame.position[i];
    out << fmt::format("{} {} {} {} {} {} {}\n", i + 1, particles.group[i] + 1, 2.0 * particles.radius[i],
                       particles.density[i], wide(p[0]), wide(p[1]), wide(p[2]));
  }
  out << "\nVelocities # id vx vy vz wx wy wz\n\n";
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    const auto& v = frame.velocity[i];
    const auto& w = frame.angular_velocity[i];
    out << fmt::format("{} {} {} {} {} {} {}\n", i + 1, wide(v[0]), wide(v[1]), wide(v[2]), wide(w[0]),
                       wide(w[1]), wide(w[2]));
  }
  finish_export(out, file);
}

void write_csv(const runfile::Reader& reader, const runfile::Frame& frame, const std::vector<bool>& present,
               const std::string& output) {
  const runfile::Particles& particles = reader.particles();
  OutputFile file(output, "export");
  std::ofstream out = open_export(file);
  out << "id,group,size_class,radius_m,density_kg_m3,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,wx_rad_s,wy_rad_s,"
         "wz_rad_s\n";
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    const auto& p = frame.position[i];
    const auto& v = frame.velocity[i];
    const auto& w = frame.angular_velocity[i];
    out << fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", i + 1,
        particles.group_names.empty() ? std::string() : particles.group_names[particles.group[i]],
        particles.size_class[i], particles.radius[i], particles.density[i], wide(p[0]), wide(p[1]),
        wide(p[2]), wide(v[0]), wide(v[1]), wide(v[2]), wide(w[0]), wide(w[1]), wide(w[2]));
  }
  finish_export(out, file);
}

void write_vtp(const runfile::Reader& reader, const runfile::Frame& frame, const std::vector<bool>& present,
               const std::string& output) {
  const runfile::Particles& particles = reader.particles();
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  vtkNew<vtkCellArray> vertices;
  const auto array = [](const char* name, int components) {
    vtkNew<vtkDoubleArray> values;
    values->SetName(name);
    values->SetNumberOfComponents(components);
    return values;
  };
  auto radius = array("radius", 1), density = array("density", 1), velocity = array("velocity", 3),
       spin = array("angular_velocity", 3);
  vtkNew<vtkIntArray> id, group, size_class;
  id->SetName("id");
  group->SetName("group");
  size_class->SetName("size_class");
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (!present[i]) continue;
    const auto& p = frame.position[i];
    vertices->InsertNextCell(1);
    vertices->InsertCellPoint(points->InsertNextPoint(p[0], p[1], p[2]));
    id->InsertNextValue(static_cast<int>(i + 1));
    group->InsertNextValue(particles.group[i]);
    size_class->InsertNextValue(particles.size_class[i]);
    radius->InsertNextValue(particles.radius[i]);
    density->InsertNextValue(particles.density[i]);
    const auto& v = frame.velocity[i];
    const auto& w = frame.angular_velocity[i];
    velocity->InsertNextTuple3(v[0], v[1], v[2]);
    spin->InsertNextTuple3(w[0], w[1], w[2]);
  }
  vtkNew<vtkPolyData> polydata;
  polydata->SetPoints(points);
  polydata->SetVerts(vertices);
  for (vtkDataArray* values :
       std::initializer_list<vtkDataArray*>{id, group, size_class, radius, density, velocity, spin})
    polydata->GetPointData()->AddArray(values);
  polydata->GetPointData()->SetActiveScalars("radius");
  vtkNew<vtkDoubleArray> time;
  time->SetName("TimeValue");
  time->InsertNextValue(frame.time);
  polydata->GetFieldData()->AddArray(time);
  OutputFile file(output, "export");
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(file.temporary().c_str());
  writer->SetInputData(polydata);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  if (writer->Write() != 1) file.fail("VTK's XML writer failed");
  file.commit();
}

}  // namespace

std::optional<ExportFormat> parse_export_format(std::string_view name) {
  if (name == "lammps") return ExportFormat::lammps;
  if (name == "vtp") return ExportFormat::vtp;
  if (name == "csv") return ExportFormat::csv;
  return std::nullopt;
}

ExportedState export_state(const std::string& run_path, std::optional<double> time, ExportFormat format,
                           const std::string& output) {
  const runfile::Reader reader(run_path);
  const runfile::FrameIndex choice = time ? reader.frame_index_at(*time) : reader.last_frame_index();
  const runfile::Frame frame = reader.frame(choice.stream, choice.index);
  const std::vector<bool> present = present_at(reader, frame.time);
  switch (format) {
    case ExportFormat::lammps:
      write_lammps(reader, frame, present, output);
      break;
    case ExportFormat::vtp:
      write_vtp(reader, frame, present, output);
      break;
    case ExportFormat::csv:
      write_csv(reader, frame, present, output);
      break;
  }
  ExportedState state;
  state.time = frame.time;
  state.stream = runfile::to_string(choice.stream);
  state.particles = static_cast<std::size_t>(std::count(present.begin(), present.end(), true));
  state.left_out = present.size() - state.particles;
  return state;
}

std::vector<std::string> export_walls(const std::string& run_path, double time, const std::string& prefix) {
  const runfile::Reader reader(run_path);
  const runfile::Facets& facets = reader.facets();
  std::vector<std::string> paths;
  for (std::size_t g = 0; g < facets.group_names.size(); ++g) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> triangles;
    for (std::size_t f = 0; f < facets.vertices.size(); ++f) {
      if (static_cast<std::size_t>(facets.group[f]) != g || facets.removal_time[f] <= time ||
          facets.is_boundary(f))
        continue;
      const auto shift = facets.displacement(static_cast<std::size_t>(facets.wall[f]), time);
      triangles->InsertNextCell(3);
      for (const auto& corner : facets.vertices[f]) {
        triangles->InsertCellPoint(
            points->InsertNextPoint(corner[0] + shift[0], corner[1] + shift[1], corner[2] + shift[2]));
      }
    }
    if (triangles->GetNumberOfCells() == 0) continue;
    vtkNew<vtkPolyData> polydata;
    polydata->SetPoints(points);
    polydata->SetPolys(triangles);
    const std::string path = fmt::format("{}-{}.stl", prefix, facets.group_names[g]);
    OutputFile file(path, "walls");
    vtkNew<vtkSTLWriter> writer;
    writer->SetFileName(file.temporary().c_str());
    writer->SetInputData(polydata);
    writer->SetFileTypeToBinary();
    if (writer->Write() != 1) file.fail("VTK's STL writer failed");
    file.commit();
    paths.push_back(path);
  }
  return paths;
}

}  // namespace debrislab::render
