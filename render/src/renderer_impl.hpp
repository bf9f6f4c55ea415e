// The private state behind debrislab::render::Renderer, shared by the view, map and chart sources.
#pragma once

#include <vtkSmartPointer.h>

#include "debrislab/render/renderer.hpp"
#include "vtk_window.hpp"

class vtkRenderer;

namespace debrislab::render {

struct Renderer::Impl {
  explicit Impl(GlBackend backend) : window(backend) {}

  /// A fresh renderer with the common background and FXAA.
  vtkSmartPointer<vtkRenderer> new_renderer();
  /// Renders `renderer` alone at `size` and reads the pixels back.
  Image draw(vtkRenderer* renderer, ImageSize size);

  detail::OffscreenWindow window;
};

}  // namespace debrislab::render
