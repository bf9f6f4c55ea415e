// The off-screen renderer: one GL context per process (EGL surfaceless or OSMesa on Mesa's llvmpipe),
// views of the lab returned as images. No X server, no GPU. The 2-D figures (contour maps, charts) are the
// report's (debrislab/report/charts.hpp), drawn once with cairo for both.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "debrislab/render/image.hpp"
#include "debrislab/render/scene.hpp"

namespace debrislab::render {

/// How the GL context is made (docs/rendering.md): EGL surfaceless is the default, OSMesa the second.
enum class GlBackend { egl, osmesa };

std::string to_string(GlBackend backend);
/// Parses "egl" or "osmesa"; throws InputError otherwise.
GlBackend parse_gl_backend(const std::string& text);

/// The paper's views (render/README.md).
enum class View {
  side,       ///< along the valley axis, landslide bank left, opposite bank right (Fig. 4a, 8, 12)
  top,        ///< looking down, landslide side at the bottom (Fig. 4b, 7, 12)
  highspeed,  ///< through the flume's side wall, framed on the start-up and sliding zones (Fig. 3, 11)
  bin,        ///< the filled bin before release, oblique (Fig. 10)
  geometry,   ///< the whole model, oblique (Fig. 9)
};

std::string to_string(View view);
/// Parses a view name; throws InputError listing the valid names otherwise.
View parse_view(const std::string& text);

/// An axis-aligned box in the lab frame [m].
struct Box3 {
  Point3 low{};
  Point3 high{};
};

/// What is drawn round a view. The title and time sit in a band above the scene, the legend and the scale
/// bar in a margin to its right: nothing is drawn over the particles.
struct SceneStyle {
  double min_diameter_mm = 4.0;  ///< colour range of the diameter map (logarithmic), the paper's 4-60 mm
  double max_diameter_mm = 60.0;
  bool show_time = true;
  bool show_legend = true;
  bool show_scale_bar = true;  ///< only in the orthographic views (side, top, highspeed)
  std::string caption;         ///< e.g. "group 2: even, 60 deg"; empty: none
  /// The side and top views of a lab: the box to frame instead of the valley (e.g. the flume's part the
  /// debris passes over during a frame panel); unset: the valley, as the paper's deposit views.
  std::optional<Box3> frame;
};

/// Image size; the golden tests use 480 x 270, figures 1920 x 1080.
struct ImageSize {
  int width = 1920;
  int height = 1080;
};

/// The box the side or top view of a lab frames when SceneStyle::frame is unset: the valley's cross-section
/// with the foot of the chute (side), the valley and its banks along its whole length (top).
Box3 valley_box(View view, const FlumeGeometry& lab);

/// What a glTF model of a particle set holds.
struct ModelContents {
  std::size_t spheres = 0;            ///< in the model
  std::size_t spheres_available = 0;  ///< in the particle set
  double smallest_diameter = 0.0;     ///< [m] of the spheres in the model
};

class Renderer {
 public:
  /// Creates the GL context; throws RunError naming the missing Debian package when it cannot.
  explicit Renderer(GlBackend backend = GlBackend::egl);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  GlBackend backend() const;
  /// The GL_RENDERER string of the context (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
  std::string gl_renderer() const;

  /// Draws particles (coloured by diameter) and facets (light, translucent) in one of the lab views, framed
  /// on the lab's flume (`lab`), or on what is drawn when `lab` is null (a run that is not a lab run).
  Image render_view(const ParticleSet& particles, const FacetSet& facets, const FlumeGeometry* lab, View view,
                    const SceneStyle& style, ImageSize size);

  /// Writes the particles and the walls as a glTF 2.0 model with its data inline (`path`, .gltf; VTK's glTF
  /// exporter): each sphere a 12-vertex icosahedron with smooth normals coloured by diameter as in the
  /// views, the valley opaque and the flume translucent. A set of more than `max_spheres` keeps the largest.
  ModelContents write_model(const ParticleSet& particles, const FacetSet& facets, const SceneStyle& style,
                            std::size_t max_spheres, const std::string& path);

  /// The private state (render/src/renderer_impl.hpp); named here only so the sources can share it.
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace debrislab::render
