// The lab views: particles as ray-cast sphere impostors coloured by diameter, the facets light and
// translucent, a time stamp, a legend in mm and a scale bar; cameras framed from the lab layout.
#include "debrislab/render/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCleanPolyData.h>
#include <vtkFeatureEdges.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkOpenGLSphereMapper.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkUnsignedCharArray.h>

#include "debrislab/sim/error.hpp"
#include "renderer_impl.hpp"
#include "style.hpp"

namespace debrislab::render {

using detail::Rgb;

namespace {

constexpr double pi = 3.14159265358979323846;

Point3 add(const Point3& a, const Point3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Point3 scale(const Point3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}

/// A camera looking along `direction` with `up`, framed so that the world box [low, high] fits.
struct Framing {
  Point3 direction;
  Point3 up;
  Point3 low;
  Point3 high;
  bool perspective = false;  ///< perspective: the box is fitted by VTK's ResetCamera along `direction`
  double zoom = 1.0;         ///< perspective: ResetCamera fits the bounding sphere, which leaves wide margins
};

/// Views of a scene that is not the lab, framed on the box round its particles and facets.
Framing framing_on_content(View view, const ParticleSet& particles, const FacetSet& facets) {
  Point3 low{HUGE_VAL, HUGE_VAL, HUGE_VAL}, high{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  const auto extend = [&](const Point3& p, double r) {
    for (int k = 0; k < 3; ++k) {
      low[k] = std::min(low[k], p[k] - r);
      high[k] = std::max(high[k], p[k] + r);
    }
  };
  for (std::size_t i = 0; i < particles.position.size() && i < particles.radius.size(); ++i)
    extend(particles.position[i], particles.radius[i]);
  for (const auto& triangle : facets.triangles)
    for (const Point3& v : triangle) extend(v, 0.0);
  if (!(low[0] <= high[0])) low = {-0.5, -0.5, -0.5}, high = {0.5, 0.5, 0.5};
  switch (view) {
    case View::side:
    case View::highspeed:
      return {{0, 1, 0}, {0, 0, 1}, low, high};
    case View::top:
      return {{0, 0, -1}, {1, 0, 0}, low, high};
    case View::bin:
    case View::geometry:
      return {{-0.45, 0.8, -0.5}, {0, 0, 1}, low, high, true, 1.2};
  }
  throw RunError("unknown view");
}

Framing framing_for(View view, const FlumeGeometry& lab, const std::optional<Box3>& frame) {
  const double d = lab.valley_depth;
  const double yc = lab.chute_centre_y;
  const Point3 top = lab.top;
  switch (view) {
    case View::side: {
      const Box3 box = frame.value_or(valley_box(view, lab));
      return {{0, 1, 0}, {0, 0, 1}, box.low, box.high};
    }
    case View::top: {
      const Box3 box = frame.value_or(valley_box(view, lab));
      return {{0, 0, -1}, {1, 0, 0}, box.low, box.high};
    }
    case View::highspeed:
      return {{0, 1, 0},
              {0, 0, 1},
              {top[0] - 0.1, 0, d - 0.08},
              {-d + 0.15, lab.valley_length, top[2] + lab.bin_height + 0.1}};
    case View::bin: {
      // Oblique, from the downslope side and above, fitted to the bin (corner 0: the gate's, on the bed).
      const Point3 bin_low = {lab.bin_corner[0][0], yc, lab.bin_corner[0][2]};
      Framing f{{-0.55, 0.75, -0.45}, {0, 0, 1}, {}, {}, true, 1.15};
      f.low = {std::min(top[0], bin_low[0]) - 0.05, yc - lab.bin_width / 2 - 0.05,
               std::min(top[2], bin_low[2]) - 0.05};
      f.high = {std::max(top[0], bin_low[0]) + 0.15, yc + lab.bin_width / 2 + 0.05,
                std::max(top[2], bin_low[2]) + lab.bin_height};
      return f;
    }
    case View::geometry: {
      // Oblique over the whole model: chute on the left, valley and ground on the right.
      Framing f{{-0.45, 0.8, -0.5}, {0, 0, 1}, {}, {}, true, 1.4};
      f.low = {top[0], 0.0, 0.0};
      f.high = {lab.ground_far_x * 0.6, lab.valley_length, top[2] + lab.bin_height};
      return f;
    }
  }
  throw RunError("unknown view");
}

}  // namespace

Box3 valley_box(View view, const FlumeGeometry& lab) {
  const double d = lab.valley_depth;
  // The deposit sits in x in [-d, d]; the side view shows the foot of the chute above the landslide bank.
  if (view == View::side) return {{-2.3 * d, 0, -0.15 * d}, {2.3 * d, lab.valley_length, 2.0 * d}};
  return {{-2.0 * d, -0.05, 0}, {2.0 * d, lab.valley_length + 0.05, d}};
}

namespace {

Point3 cross(const Point3& a, const Point3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Point3& a, const Point3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// Sets the camera; returns metres per pixel for orthographic views (0 for perspective ones).
double place_camera(vtkRenderer* renderer, const Framing& f, int width, int height) {
  vtkCamera* camera = renderer->GetActiveCamera();
  const Point3 centre = scale(add(f.low, f.high), 0.5);
  camera->SetViewUp(f.up.data());
  if (f.perspective) {
    camera->ParallelProjectionOff();
    camera->SetViewAngle(30.0);
    camera->SetFocalPoint(centre.data());
    camera->SetPosition(add(centre, scale(f.direction, -10.0)).data());
    camera->SetViewUp(f.up.data());
    double bounds[6] = {f.low[0], f.high[0], f.low[1], f.high[1], f.low[2], f.high[2]};
    renderer->ResetCamera(bounds);
    camera->Zoom(f.zoom);
    return 0.0;
  }
  const Point3 right = cross(f.direction, f.up);
  const Point3 extent = add(f.high, scale(f.low, -1.0));
  const double box_width = std::abs(dot(extent, right));
  const double box_height = std::abs(dot(extent, f.up));
  const double aspect = static_cast<double>(width) / height;
  const double half_height = std::max(box_height / 2.0, box_width / 2.0 / aspect);
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(centre.data());
  camera->SetPosition(add(centre, scale(f.direction, -10.0)).data());
  camera->SetViewUp(f.up.data());
  camera->SetParallelScale(half_height);
  return 2.0 * half_height / height;
}

vtkSmartPointer<vtkActor> make_particles(const ParticleSet& particles, vtkLookupTable* colours) {
  detail::check_particles(particles);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(particles.position.size()));
  vtkNew<vtkFloatArray> radius;
  radius->SetName("radius");
  radius->SetNumberOfValues(points->GetNumberOfPoints());
  vtkNew<vtkFloatArray> diameter;
  diameter->SetName("diameter_mm");
  diameter->SetNumberOfValues(points->GetNumberOfPoints());
  for (std::size_t i = 0; i < particles.position.size(); ++i) {
    const auto id = static_cast<vtkIdType>(i);
    points->SetPoint(id, particles.position[i].data());
    radius->SetValue(id, static_cast<float>(particles.radius[i]));
    diameter->SetValue(id, static_cast<float>(2000.0 * particles.radius[i]));
  }
  vtkNew<vtkCellArray> vertices;
  vertices->AllocateExact(points->GetNumberOfPoints(), points->GetNumberOfPoints());
  for (vtkIdType id = 0; id < points->GetNumberOfPoints(); ++id) vertices->InsertNextCell(1, &id);
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(points);
  cloud->SetVerts(vertices);
  cloud->GetPointData()->AddArray(radius);
  cloud->GetPointData()->AddArray(diameter);
  vtkNew<vtkOpenGLSphereMapper> mapper;
  mapper->SetInputData(cloud);
  mapper->SetScaleArray("radius");
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray("diameter_mm");
  mapper->SetLookupTable(colours);
  mapper->UseLookupTableScalarRangeOn();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetAmbient(0.25);
  actor->GetProperty()->SetDiffuse(0.75);
  actor->GetProperty()->SetSpecular(0.15);
  actor->GetProperty()->SetSpecularPower(20.0);
  return actor;
}

}  // namespace

namespace detail {

void check_particles(const ParticleSet& particles) {
  if (particles.radius.size() != particles.position.size()) {
    throw InputError(
        fmt::format("particle set at t = {} s has {} positions and {} radii; expected one radius "
                    "per position",
                    particles.time, particles.position.size(), particles.radius.size()));
  }
}

void add_facets(vtkRenderer* renderer, const FacetSet& facets, bool outlines, double valley_opacity) {
  if (facets.triangles.empty()) return;
  if (facets.group.size() != facets.triangles.size()) {
    throw InputError(
        fmt::format("facet set has {} triangles and {} group indices; expected one group per "
                    "triangle",
                    facets.triangles.size(), facets.group.size()));
  }
  // One actor per group: each gets its colour, and the translucent pass sorts fewer layers.
  const int group_count = static_cast<int>(std::max<std::size_t>(facets.group_names.size(), 1));
  for (int g = 0; g < group_count; ++g) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> cells;
    for (std::size_t t = 0; t < facets.triangles.size(); ++t) {
      if (std::max(facets.group[t], 0) % group_count != g) continue;
      vtkIdType ids[3];
      for (int k = 0; k < 3; ++k) ids[k] = points->InsertNextPoint(facets.triangles[t][k].data());
      cells->InsertNextCell(3, ids);
    }
    if (cells->GetNumberOfCells() == 0) continue;
    vtkNew<vtkPolyData> surface;
    surface->SetPoints(points);
    surface->SetPolys(cells);
    const std::string name = g < static_cast<int>(facets.group_names.size()) ? facets.group_names[g] : "";
    const Rgb colour = name == "valley" ? detail::valley_colour : detail::landslide_colour;

    vtkNew<vtkPolyDataMapper> surface_mapper;
    surface_mapper->SetInputData(surface);
    surface_mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> surface_actor;
    surface_actor->SetMapper(surface_mapper);
    surface_actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
    surface_actor->GetProperty()->SetOpacity(name == "valley" ? valley_opacity : detail::facet_opacity);
    surface_actor->GetProperty()->SetAmbient(0.4);
    surface_actor->GetProperty()->SetDiffuse(0.6);
    surface_actor->GetProperty()->SetSpecular(0.0);
    renderer->AddActor(surface_actor);
    if (!outlines) continue;

    // The outlines of the walls (boundary and sharp edges), so the geometry reads at low opacity. Facet
    // triangles do not share vertices (every edge would be a boundary): merge coincident points first.
    vtkNew<vtkCleanPolyData> merged;
    merged->SetInputData(surface);
    merged->PointMergingOn();
    merged->SetTolerance(0.0);
    vtkNew<vtkFeatureEdges> edges;
    edges->SetInputConnection(merged->GetOutputPort());
    edges->BoundaryEdgesOn();
    edges->FeatureEdgesOn();
    edges->SetFeatureAngle(20.0);
    edges->ManifoldEdgesOff();
    edges->NonManifoldEdgesOn();
    edges->ColoringOff();
    vtkNew<vtkPolyDataMapper> edge_mapper;
    edge_mapper->SetInputConnection(edges->GetOutputPort());
    edge_mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> edge_actor;
    edge_actor->SetMapper(edge_mapper);
    const Rgb darker = {colour[0] * 0.7, colour[1] * 0.7, colour[2] * 0.7};
    edge_actor->GetProperty()->SetColor(darker[0], darker[1], darker[2]);
    edge_actor->GetProperty()->SetOpacity(0.6);
    edge_actor->GetProperty()->LightingOff();
    renderer->AddActor(edge_actor);
  }
}

}  // namespace detail

std::string to_string(GlBackend backend) {
  return backend == GlBackend::egl ? "egl" : "osmesa";
}

GlBackend parse_gl_backend(const std::string& text) {
  if (text == "egl") return GlBackend::egl;
  if (text == "osmesa") return GlBackend::osmesa;
  throw InputError(fmt::format("--gl-backend {}: expected egl or osmesa", text));
}

std::string to_string(View view) {
  switch (view) {
    case View::side:
      return "side";
    case View::top:
      return "top";
    case View::highspeed:
      return "highspeed";
    case View::bin:
      return "bin";
    case View::geometry:
      return "geometry";
  }
  return "unknown";
}

View parse_view(const std::string& text) {
  for (View view : {View::side, View::top, View::highspeed, View::bin, View::geometry}) {
    if (to_string(view) == text) return view;
  }
  throw InputError(fmt::format("--view {}: expected side, top, highspeed, bin or geometry", text));
}

Renderer::Renderer(GlBackend backend) : impl_(std::make_unique<Impl>(backend)) {}
Renderer::~Renderer() = default;

GlBackend Renderer::backend() const {
  return impl_->window.context().backend();
}
std::string Renderer::gl_renderer() const {
  return impl_->window.context().renderer_name();
}

vtkSmartPointer<vtkRenderer> Renderer::Impl::new_margins() {
  if (!margins) margins = vtkSmartPointer<vtkRenderer>::New();
  margins->RemoveAllViewProps();
  margins->SetBackground(detail::background_colour[0], detail::background_colour[1],
                         detail::background_colour[2]);
  return margins;
}

vtkSmartPointer<vtkRenderer> Renderer::Impl::new_renderer() {
  if (!renderer) renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->RemoveAllViewProps();
  renderer->RemoveAllLights();  // the default headlight is made again for the new camera
  renderer->SetActiveCamera(vtkSmartPointer<vtkCamera>::New());
  renderer->SetBackground(detail::background_colour[0], detail::background_colour[1],
                          detail::background_colour[2]);
  renderer->UseFXAAOn();
  return renderer;
}

Image Renderer::Impl::draw(vtkRenderer* margins, vtkRenderer* scene, ImageSize size) {
  window.render({margins, scene}, size.width, size.height);
  return window.read_pixels();
}

Image Renderer::render_view(const ParticleSet& particles, const FacetSet& facets, const FlumeGeometry* lab,
                            View view, const SceneStyle& style, ImageSize size) {
  if (!(style.min_diameter_mm > 0.0 && style.max_diameter_mm > style.min_diameter_mm)) {
    throw InputError(fmt::format("diameter colour range {} to {} mm: expected 0 < min < max",
                                 style.min_diameter_mm, style.max_diameter_mm));
  }
  auto renderer = impl_->new_renderer();
  auto colours = detail::viridis_log(style.min_diameter_mm, style.max_diameter_mm);
  if (!particles.position.empty()) renderer->AddActor(make_particles(particles, colours));
  detail::add_facets(renderer, facets, true, detail::facet_opacity);

  const Framing framing =
      lab != nullptr ? framing_for(view, *lab, style.frame) : framing_on_content(view, particles, facets);
  // The margins: a band above the scene for the time and the title, a strip to its right for the legend
  // and the scale bar; the scene's camera fits its box into what is left.
  const int font = detail::font_size_for(size.height);
  const bool scale_bar = style.show_scale_bar && !framing.perspective;
  const int band = style.show_time || !style.caption.empty() ? static_cast<int>(std::lround(1.8 * font)) : 0;
  const int strip = style.show_legend || scale_bar ? static_cast<int>(std::lround(0.12 * size.width)) : 0;
  const int scene_width = size.width - strip;
  const int scene_height = size.height - band;
  renderer->SetViewport(0.0, 0.0, static_cast<double>(scene_width) / size.width,
                        static_cast<double>(scene_height) / size.height);
  const double metres_per_pixel = place_camera(renderer, framing, scene_width, scene_height);
  renderer->ResetCameraClippingRange();

  auto margins = impl_->new_margins();
  const double top = 1.0 - 0.2 * band / size.height;
  if (style.show_time) {
    margins->AddActor2D(
        detail::make_text(fmt::format("t = {:.2f} s", particles.time), 0.02, top, font, 0, true));
  }
  if (!style.caption.empty()) {
    margins->AddActor2D(detail::make_text(style.caption, 0.5 * scene_width / size.width, top, font, 1, true));
  }
  const double strip_x = static_cast<double>(scene_width) / size.width;
  const double strip_w = static_cast<double>(strip) / size.width;
  if (style.show_legend) {
    margins->AddActor2D(detail::make_legend(colours, "d (mm)", size.height, true, strip_x + 0.1 * strip_w,
                                            0.3, 0.85 * strip_w, 0.62 * scene_height / size.height));
  }
  if (scale_bar) {
    detail::add_scale_bar(margins, metres_per_pixel, scene_width + 0.1 * strip, 0.06 * size.height,
                          0.8 * strip, size.width, size.height);
  }
  return impl_->draw(margins, renderer, size);
}

}  // namespace debrislab::render
