// Forwarders for the GL 1.x functions that Debian's VTK (and gl2ps) import directly from libOpenGL
// rather than through GLEW. glvnd's libOpenGL only reaches contexts made current through glvnd (EGL, GLX),
// so with an OSMesa context those calls were silently dropped (black images, "Hardware does not support
// the number of textures defined"). Defined in the executable (ENABLE_EXPORTS), these come first in the
// symbol lookup and forward to the current backend's entry point, whatever the link order.
// The list is `nm -D` of libvtkRendering{OpenGL2,ContextOpenGL2,GL2PSOpenGL2,VolumeOpenGL2} and
// libgl2ps (undefined gl* symbols); the prototypes are those of <GL/gl.h>.
#include <GL/gl.h>

#include <array>

#include "gl_context.hpp"

namespace debrislab::render::detail {
namespace {

enum class Entry : int {
  glBegin,
  glBindTexture,
  glClear,
  glClearColor,
  glClearDepth,
  glClearStencil,
  glColorMask,
  glCopyTexImage2D,
  glCullFace,
  glDeleteTextures,
  glDepthFunc,
  glDepthMask,
  glDisable,
  glDrawArrays,
  glDrawElements,
  glEnable,
  glEnd,
  glFeedbackBuffer,
  glFinish,
  glFlush,
  glGenTextures,
  glGetBooleanv,
  glGetDoublev,
  glGetError,
  glGetFloatv,
  glGetIntegerv,
  glGetString,
  glGetTexImage,
  glGetTexLevelParameteriv,
  glIsEnabled,
  glLineWidth,
  glPassThrough,
  glPixelStorei,
  glPointSize,
  glReadBuffer,
  glReadPixels,
  glRenderMode,
  glScissor,
  glTexEnvi,
  glTexImage1D,
  glTexImage2D,
  glTexParameterf,
  glTexParameterfv,
  glTexParameteri,
  glVertex3f,
  glViewport,
  count
};

std::array<void*, static_cast<std::size_t>(Entry::count)> g_entries{};
unsigned g_entries_generation = ~0u;

/// The current backend's entry point for `name`, looked up once per backend switch.
void* entry(Entry index, const char* name) {
  const unsigned generation = gl_loader_generation();
  if (generation != g_entries_generation) {
    g_entries.fill(nullptr);
    g_entries_generation = generation;
  }
  void*& slot = g_entries[static_cast<std::size_t>(index)];
  if (slot == nullptr) slot = resolve_gl_entry(name);
  return slot;
}

}  // namespace

void link_gl_forwarders() {}

}  // namespace debrislab::render::detail

using debrislab::render::detail::Entry;
using debrislab::render::detail::entry;

extern "C" {

GLAPI void GLAPIENTRY glBegin(GLenum mode) {
  reinterpret_cast<void (*)(GLenum mode)>(entry(Entry::glBegin, "glBegin"))(mode);
}
GLAPI void GLAPIENTRY glBindTexture(GLenum target, GLuint texture) {
  reinterpret_cast<void (*)(GLenum target, GLuint texture)>(entry(Entry::glBindTexture, "glBindTexture"))(
      target, texture);
}
GLAPI void GLAPIENTRY glClear(GLbitfield mask) {
  reinterpret_cast<void (*)(GLbitfield mask)>(entry(Entry::glClear, "glClear"))(mask);
}
GLAPI void GLAPIENTRY glClearColor(GLclampf red, GLclampf green, GLclampf blue, GLclampf alpha) {
  reinterpret_cast<void (*)(GLclampf red, GLclampf green, GLclampf blue, GLclampf alpha)>(
      entry(Entry::glClearColor, "glClearColor"))(red, green, blue, alpha);
}
GLAPI void GLAPIENTRY glClearDepth(GLclampd depth) {
  reinterpret_cast<void (*)(GLclampd depth)>(entry(Entry::glClearDepth, "glClearDepth"))(depth);
}
GLAPI void GLAPIENTRY glClearStencil(GLint s) {
  reinterpret_cast<void (*)(GLint s)>(entry(Entry::glClearStencil, "glClearStencil"))(s);
}
GLAPI void GLAPIENTRY glColorMask(GLboolean red, GLboolean green, GLboolean blue, GLboolean alpha) {
  reinterpret_cast<void (*)(GLboolean red, GLboolean green, GLboolean blue, GLboolean alpha)>(
      entry(Entry::glColorMask, "glColorMask"))(red, green, blue, alpha);
}
GLAPI void GLAPIENTRY glCopyTexImage2D(GLenum target, GLint level, GLenum internalformat, GLint x, GLint y,
                                       GLsizei width, GLsizei height, GLint border) {
  reinterpret_cast<void (*)(GLenum target, GLint level, GLenum internalformat, GLint x, GLint y,
                            GLsizei width, GLsizei height, GLint border)>(
      entry(Entry::glCopyTexImage2D, "glCopyTexImage2D"))(target, level, internalformat, x, y, width, height,
                                                          border);
}
GLAPI void GLAPIENTRY glCullFace(GLenum mode) {
  reinterpret_cast<void (*)(GLenum mode)>(entry(Entry::glCullFace, "glCullFace"))(mode);
}
GLAPI void GLAPIENTRY glDeleteTextures(GLsizei n, const GLuint* textures) {
  reinterpret_cast<void (*)(GLsizei n, const GLuint* textures)>(
      entry(Entry::glDeleteTextures, "glDeleteTextures"))(n, textures);
}
GLAPI void GLAPIENTRY glDepthFunc(GLenum func) {
  reinterpret_cast<void (*)(GLenum func)>(entry(Entry::glDepthFunc, "glDepthFunc"))(func);
}
GLAPI void GLAPIENTRY glDepthMask(GLboolean flag) {
  reinterpret_cast<void (*)(GLboolean flag)>(entry(Entry::glDepthMask, "glDepthMask"))(flag);
}
GLAPI void GLAPIENTRY glDisable(GLenum cap) {
  reinterpret_cast<void (*)(GLenum cap)>(entry(Entry::glDisable, "glDisable"))(cap);
}
GLAPI void GLAPIENTRY glDrawArrays(GLenum mode, GLint first, GLsizei count) {
  reinterpret_cast<void (*)(GLenum mode, GLint first, GLsizei count)>(
      entry(Entry::glDrawArrays, "glDrawArrays"))(mode, first, count);
}
GLAPI void GLAPIENTRY glDrawElements(GLenum mode, GLsizei count, GLenum type, const GLvoid* indices) {
  reinterpret_cast<void (*)(GLenum mode, GLsizei count, GLenum type, const GLvoid* indices)>(
      entry(Entry::glDrawElements, "glDrawElements"))(mode, count, type, indices);
}
GLAPI void GLAPIENTRY glEnable(GLenum cap) {
  reinterpret_cast<void (*)(GLenum cap)>(entry(Entry::glEnable, "glEnable"))(cap);
}
GLAPI void GLAPIENTRY glEnd(void) {
  reinterpret_cast<void (*)(void)>(entry(Entry::glEnd, "glEnd"))();
}
GLAPI void GLAPIENTRY glFeedbackBuffer(GLsizei size, GLenum type, GLfloat* buffer) {
  reinterpret_cast<void (*)(GLsizei size, GLenum type, GLfloat * buffer)>(
      entry(Entry::glFeedbackBuffer, "glFeedbackBuffer"))(size, type, buffer);
}
GLAPI void GLAPIENTRY glFinish(void) {
  reinterpret_cast<void (*)(void)>(entry(Entry::glFinish, "glFinish"))();
}
GLAPI void GLAPIENTRY glFlush(void) {
  reinterpret_cast<void (*)(void)>(entry(Entry::glFlush, "glFlush"))();
}
GLAPI void GLAPIENTRY glGenTextures(GLsizei n, GLuint* textures) {
  reinterpret_cast<void (*)(GLsizei n, GLuint * textures)>(entry(Entry::glGenTextures, "glGenTextures"))(
      n, textures);
}
GLAPI void GLAPIENTRY glGetBooleanv(GLenum pname, GLboolean* params) {
  reinterpret_cast<void (*)(GLenum pname, GLboolean * params)>(entry(Entry::glGetBooleanv, "glGetBooleanv"))(
      pname, params);
}
GLAPI void GLAPIENTRY glGetDoublev(GLenum pname, GLdouble* params) {
  reinterpret_cast<void (*)(GLenum pname, GLdouble * params)>(entry(Entry::glGetDoublev, "glGetDoublev"))(
      pname, params);
}
GLAPI GLenum GLAPIENTRY glGetError(void) {
  return reinterpret_cast<GLenum (*)(void)>(entry(Entry::glGetError, "glGetError"))();
}
GLAPI void GLAPIENTRY glGetFloatv(GLenum pname, GLfloat* params) {
  reinterpret_cast<void (*)(GLenum pname, GLfloat * params)>(entry(Entry::glGetFloatv, "glGetFloatv"))(
      pname, params);
}
GLAPI void GLAPIENTRY glGetIntegerv(GLenum pname, GLint* params) {
  reinterpret_cast<void (*)(GLenum pname, GLint * params)>(entry(Entry::glGetIntegerv, "glGetIntegerv"))(
      pname, params);
}
GLAPI const GLubyte* GLAPIENTRY glGetString(GLenum name) {
  return reinterpret_cast<const GLubyte* (*)(GLenum name)>(entry(Entry::glGetString, "glGetString"))(name);
}
GLAPI void GLAPIENTRY glGetTexImage(GLenum target, GLint level, GLenum format, GLenum type, GLvoid* pixels) {
  reinterpret_cast<void (*)(GLenum target, GLint level, GLenum format, GLenum type, GLvoid * pixels)>(
      entry(Entry::glGetTexImage, "glGetTexImage"))(target, level, format, type, pixels);
}
GLAPI void GLAPIENTRY glGetTexLevelParameteriv(GLenum target, GLint level, GLenum pname, GLint* params) {
  reinterpret_cast<void (*)(GLenum target, GLint level, GLenum pname, GLint * params)>(
      entry(Entry::glGetTexLevelParameteriv, "glGetTexLevelParameteriv"))(target, level, pname, params);
}
GLAPI GLboolean GLAPIENTRY glIsEnabled(GLenum cap) {
  return reinterpret_cast<GLboolean (*)(GLenum cap)>(entry(Entry::glIsEnabled, "glIsEnabled"))(cap);
}
GLAPI void GLAPIENTRY glLineWidth(GLfloat width) {
  reinterpret_cast<void (*)(GLfloat width)>(entry(Entry::glLineWidth, "glLineWidth"))(width);
}
GLAPI void GLAPIENTRY glPassThrough(GLfloat token) {
  reinterpret_cast<void (*)(GLfloat token)>(entry(Entry::glPassThrough, "glPassThrough"))(token);
}
GLAPI void GLAPIENTRY glPixelStorei(GLenum pname, GLint param) {
  reinterpret_cast<void (*)(GLenum pname, GLint param)>(entry(Entry::glPixelStorei, "glPixelStorei"))(pname,
                                                                                                      param);
}
GLAPI void GLAPIENTRY glPointSize(GLfloat size) {
  reinterpret_cast<void (*)(GLfloat size)>(entry(Entry::glPointSize, "glPointSize"))(size);
}
GLAPI void GLAPIENTRY glReadBuffer(GLenum mode) {
  reinterpret_cast<void (*)(GLenum mode)>(entry(Entry::glReadBuffer, "glReadBuffer"))(mode);
}
GLAPI void GLAPIENTRY glReadPixels(GLint x, GLint y, GLsizei width, GLsizei height, GLenum format,
                                   GLenum type, GLvoid* pixels) {
  reinterpret_cast<void (*)(GLint x, GLint y, GLsizei width, GLsizei height, GLenum format, GLenum type,
                            GLvoid * pixels)>(entry(Entry::glReadPixels, "glReadPixels"))(
      x, y, width, height, format, type, pixels);
}
GLAPI GLint GLAPIENTRY glRenderMode(GLenum mode) {
  return reinterpret_cast<GLint (*)(GLenum mode)>(entry(Entry::glRenderMode, "glRenderMode"))(mode);
}
GLAPI void GLAPIENTRY glScissor(GLint x, GLint y, GLsizei width, GLsizei height) {
  reinterpret_cast<void (*)(GLint x, GLint y, GLsizei width, GLsizei height)>(
      entry(Entry::glScissor, "glScissor"))(x, y, width, height);
}
GLAPI void GLAPIENTRY glTexEnvi(GLenum target, GLenum pname, GLint param) {
  reinterpret_cast<void (*)(GLenum target, GLenum pname, GLint param)>(entry(Entry::glTexEnvi, "glTexEnvi"))(
      target, pname, param);
}
GLAPI void GLAPIENTRY glTexImage1D(GLenum target, GLint level, GLint internalFormat, GLsizei width,
                                   GLint border, GLenum format, GLenum type, const GLvoid* pixels) {
  reinterpret_cast<void (*)(GLenum target, GLint level, GLint internalFormat, GLsizei width, GLint border,
                            GLenum format, GLenum type, const GLvoid* pixels)>(
      entry(Entry::glTexImage1D, "glTexImage1D"))(target, level, internalFormat, width, border, format, type,
                                                  pixels);
}
GLAPI void GLAPIENTRY glTexImage2D(GLenum target, GLint level, GLint internalFormat, GLsizei width,
                                   GLsizei height, GLint border, GLenum format, GLenum type,
                                   const GLvoid* pixels) {
  reinterpret_cast<void (*)(GLenum target, GLint level, GLint internalFormat, GLsizei width, GLsizei height,
                            GLint border, GLenum format, GLenum type, const GLvoid* pixels)>(
      entry(Entry::glTexImage2D, "glTexImage2D"))(target, level, internalFormat, width, height, border,
                                                  format, type, pixels);
}
GLAPI void GLAPIENTRY glTexParameterf(GLenum target, GLenum pname, GLfloat param) {
  reinterpret_cast<void (*)(GLenum target, GLenum pname, GLfloat param)>(
      entry(Entry::glTexParameterf, "glTexParameterf"))(target, pname, param);
}
GLAPI void GLAPIENTRY glTexParameterfv(GLenum target, GLenum pname, const GLfloat* params) {
  reinterpret_cast<void (*)(GLenum target, GLenum pname, const GLfloat* params)>(
      entry(Entry::glTexParameterfv, "glTexParameterfv"))(target, pname, params);
}
GLAPI void GLAPIENTRY glTexParameteri(GLenum target, GLenum pname, GLint param) {
  reinterpret_cast<void (*)(GLenum target, GLenum pname, GLint param)>(
      entry(Entry::glTexParameteri, "glTexParameteri"))(target, pname, param);
}
GLAPI void GLAPIENTRY glVertex3f(GLfloat x, GLfloat y, GLfloat z) {
  reinterpret_cast<void (*)(GLfloat x, GLfloat y, GLfloat z)>(entry(Entry::glVertex3f, "glVertex3f"))(x, y,
                                                                                                      z);
}
GLAPI void GLAPIENTRY glViewport(GLint x, GLint y, GLsizei width, GLsizei height) {
  reinterpret_cast<void (*)(GLint x, GLint y, GLsizei width, GLsizei height)>(
      entry(Entry::glViewport, "glViewport"))(x, y, width, height);
}
}
