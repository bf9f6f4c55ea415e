// The deposit as a glTF 2.0 model (VTK's glTF exporter): each sphere a 12-vertex icosahedron with smooth
// normals, coloured by diameter as in the views, and the walls: the valley opaque, the flume translucent.
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numeric>

#include <fmt/format.h>
#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkGLTFExporter.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkUnsignedCharArray.h>

#include "debrislab/render/renderer.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "renderer_impl.hpp"
#include "style.hpp"

namespace debrislab::render {
namespace {

// The icosahedron's 12 vertices on the unit sphere and its 20 faces (anticlockwise seen from outside).
const std::array<Point3, 12>& icosahedron_vertices() {
  static const std::array<Point3, 12> vertices = [] {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0, n = std::sqrt(1.0 + t * t);
    std::array<Point3, 12> v = {{{-1, t, 0},
                                 {1, t, 0},
                                 {-1, -t, 0},
                                 {1, -t, 0},
                                 {0, -1, t},
                                 {0, 1, t},
                                 {0, -1, -t},
                                 {0, 1, -t},
                                 {t, 0, -1},
                                 {t, 0, 1},
                                 {-t, 0, -1},
                                 {-t, 0, 1}}};
    for (Point3& p : v)
      for (double& c : p) c /= n;
    return v;
  }();
  return vertices;
}
constexpr std::array<std::array<int, 3>, 20> icosahedron_faces = {
    {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
     {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
     {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}}};

vtkSmartPointer<vtkActor> sphere_meshes(const ParticleSet& particles, const std::vector<std::size_t>& chosen,
                                        vtkLookupTable* colours) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  vtkNew<vtkFloatArray> normals;
  normals->SetNumberOfComponents(3);
  normals->SetName("Normals");
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("colour");
  vtkNew<vtkCellArray> triangles;
  for (const std::size_t i : chosen) {
    const Point3& c = particles.position[i];
    const double r = particles.radius[i];
    double colour[3];
    colours->GetColor(2000.0 * r, colour);
    const vtkIdType first = points->GetNumberOfPoints();
    for (const Point3& v : icosahedron_vertices()) {
      points->InsertNextPoint(c[0] + r * v[0], c[1] + r * v[1], c[2] + r * v[2]);
      normals->InsertNextTuple3(v[0], v[1], v[2]);
      rgb->InsertNextTuple3(std::lround(255 * colour[0]), std::lround(255 * colour[1]),
                            std::lround(255 * colour[2]));
    }
    for (const auto& face : icosahedron_faces) {
      const vtkIdType ids[3] = {first + face[0], first + face[1], first + face[2]};
      triangles->InsertNextCell(3, ids);
    }
  }
  vtkNew<vtkPolyData> mesh;
  mesh->SetPoints(points);
  mesh->SetPolys(triangles);
  mesh->GetPointData()->SetNormals(normals);
  mesh->GetPointData()->SetScalars(rgb);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(mesh);
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
}

}  // namespace

ModelContents Renderer::write_model(const ParticleSet& particles, const FacetSet& facets,
                                    const SceneStyle& style, std::size_t max_spheres,
                                    const std::string& path) {
  detail::check_particles(particles);
  // The largest spheres first (ties by index), so a capped model keeps what shapes the deposit.
  std::vector<std::size_t> order(particles.radius.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return particles.radius[a] > particles.radius[b]; });
  ModelContents contents;
  contents.spheres_available = order.size();
  if (order.size() > max_spheres) order.resize(max_spheres);
  std::sort(order.begin(), order.end());
  contents.spheres = order.size();
  contents.smallest_diameter = HUGE_VAL;
  for (const std::size_t i : order)
    contents.smallest_diameter = std::min(contents.smallest_diameter, 2.0 * particles.radius[i]);

  auto renderer = impl_->new_renderer();
  const auto colours = detail::viridis_log(style.min_diameter_mm, style.max_diameter_mm);
  if (!order.empty()) renderer->AddActor(sphere_meshes(particles, order, colours));
  detail::add_facets(renderer, facets, false, 1.0);  // an opaque valley: the deposit lies in it
  impl_->window.render({renderer}, 16, 16);          // the exporter reads the window's renderers
  vtkNew<vtkGLTFExporter> exporter;
  exporter->SetRenderWindow(impl_->window.window());
  exporter->InlineDataOn();
  exporter->SaveNormalOn();
  const std::string text = exporter->WriteToString();
  OutputFile file(path, "glTF model");
  {
    std::ofstream out(file.temporary(), std::ios::binary);
    out << text;
    out.close();
    if (!out) file.fail_with_errno();
  }
  file.commit();
  return contents;
}

}  // namespace debrislab::render
