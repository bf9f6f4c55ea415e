// The OpenGL context VTK draws into. Debian's VTK is an X-only build, so the renderer creates the context
// itself on Mesa's software rasteriser and hands it to vtkGenericOpenGLRenderWindow (docs/rendering.md).
//
// Both libraries are opened with dlopen at run time rather than linked: a missing Mesa package then becomes
// a message naming the package instead of a loader error, and libOSMesa's own gl* symbols (it exports the
// whole GL API) never enter the global symbol scope where they could shadow glvnd's for the EGL backend.
#pragma once

#include <memory>
#include <string>

#include "debrislab/render/renderer.hpp"

namespace debrislab::render::detail {

/// One current-able GL context (core profile 3.2 or later). VTK renders into its own framebuffer objects,
/// so the context needs no window surface.
class GlContext {
 public:
  virtual ~GlContext() = default;
  /// Makes the context current on the calling thread for drawing `width` x `height` pixels.
  virtual void make_current(int width, int height) = 0;
  virtual bool is_current() const = 0;
  virtual GlBackend backend() const = 0;
  /// The GL_RENDERER string (for diagnostics), valid once the context was made current.
  std::string renderer_name() const;
};

/// The entry point `name` of the current backend (the real libOpenGL one when none of ours is current).
void* resolve_gl_entry(const char* name);
/// Changes whenever another backend's context becomes current, so cached entry points are refreshed.
unsigned gl_loader_generation();
/// Does nothing; calling it keeps gl_forward.cpp (the exported forwarders) in every executable.
void link_gl_forwarders();

/// Creates a context or throws RunError naming the Debian package that is missing.
std::unique_ptr<GlContext> create_gl_context(GlBackend backend);

}  // namespace debrislab::render::detail
