// The private state behind debrislab::render::Renderer, shared by its sources.
#pragma once

#include <vtkSmartPointer.h>

#include "debrislab/render/renderer.hpp"
#include "vtk_window.hpp"

class vtkRenderer;

namespace debrislab::render {

struct Renderer::Impl {
  explicit Impl(GlBackend backend) : window(backend) {}

  /// The renderer emptied for a new picture (no props, no lights, a new camera), with the common background
  /// and FXAA. One renderer serves every picture: its translucency and FXAA buffers are kept between frames
  /// of one size instead of being allocated and cleared for each.
  vtkSmartPointer<vtkRenderer> new_renderer();
  /// The renderer of the margins round the scene (title, time, legend, scale bar), emptied, over the whole
  /// image.
  vtkSmartPointer<vtkRenderer> new_margins();
  /// Renders the margins and then the scene (in its viewport) at `size` and reads the pixels back.
  Image draw(vtkRenderer* margins, vtkRenderer* scene, ImageSize size);

  detail::OffscreenWindow window;
  vtkSmartPointer<vtkRenderer> renderer;  ///< after `window`: released while the context still exists
  vtkSmartPointer<vtkRenderer> margins;
};

namespace detail {
/// InputError unless the set has one radius per position.
void check_particles(const ParticleSet& particles);
/// The walls, one actor per facet group (landslide blue-grey and translucent, valley warm grey with
/// `valley_opacity`), with their outlines (boundary and sharp edges) when `outlines`.
void add_facets(vtkRenderer* renderer, const FacetSet& facets, bool outlines, double valley_opacity);
}  // namespace detail

}  // namespace debrislab::render
