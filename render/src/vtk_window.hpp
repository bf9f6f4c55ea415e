// The VTK render window bound to the project's own GL context, and the helpers every drawing shares.
#pragma once

#include <initializer_list>
#include <memory>

#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkSmartPointer.h>

#include "debrislab/render/image.hpp"
#include "gl_context.hpp"

class vtkRenderer;

namespace debrislab::render::detail {

/// One vtkGenericOpenGLRenderWindow on one GlContext (docs/rendering.md): the window never owns or creates a
/// context; observers make ours current when VTK asks.
class OffscreenWindow {
 public:
  explicit OffscreenWindow(GlBackend backend);
  ~OffscreenWindow();

  GlContext& context() { return *context_; }
  vtkGenericOpenGLRenderWindow* window() { return window_; }
  /// Resizes the window, makes the context current and renders `renderers` into it, in this order (each
  /// clears and draws its own viewport).
  void render(std::initializer_list<vtkRenderer*> renderers, int width, int height);
  /// Reads back the pixels of the last render (no re-render).
  Image read_pixels();

 private:
  std::unique_ptr<GlContext> context_;
  vtkSmartPointer<vtkGenericOpenGLRenderWindow> window_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace debrislab::render::detail
