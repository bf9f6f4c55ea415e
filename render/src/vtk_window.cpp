#include "vtk_window.hpp"

#include <cstring>

#include <fmt/format.h>
#include <vtkCallbackCommand.h>
#include <vtkCommand.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>
#include <vtkWindowToImageFilter.h>

#include "debrislab/sim/error.hpp"

namespace debrislab::render::detail {
namespace {

struct ObserverData {
  GlContext* context = nullptr;
  int* width = nullptr;
  int* height = nullptr;
};

void on_make_current(vtkObject*, unsigned long, void* client, void*) {
  auto* data = static_cast<ObserverData*>(client);
  data->context->make_current(std::max(*data->width, 1), std::max(*data->height, 1));
}

void on_is_current(vtkObject*, unsigned long, void* client, void* call) {
  auto* data = static_cast<ObserverData*>(client);
  *static_cast<bool*>(call) = data->context->is_current();
}

void on_supports_opengl(vtkObject*, unsigned long, void*, void* call) {
  *static_cast<int*>(call) = 1;
}
void on_is_direct(vtkObject*, unsigned long, void*, void* call) {
  *static_cast<int*>(call) = 1;
}

}  // namespace

OffscreenWindow::OffscreenWindow(GlBackend backend) : context_(create_gl_context(backend)) {
  window_ = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  auto* data = new ObserverData{context_.get(), &width_, &height_};
  auto add = [&](unsigned long event, void (*callback)(vtkObject*, unsigned long, void*, void*)) {
    vtkNew<vtkCallbackCommand> command;
    command->SetCallback(callback);
    command->SetClientData(data);
    window_->AddObserver(event, command);
  };
  add(vtkCommand::WindowMakeCurrentEvent, &on_make_current);
  add(vtkCommand::WindowIsCurrentEvent, &on_is_current);
  add(vtkCommand::WindowSupportsOpenGLEvent, &on_supports_opengl);
  add(vtkCommand::WindowIsDirectEvent, &on_is_direct);
  // The observer data lives as long as the window: freed by a delete-event observer.
  vtkNew<vtkCallbackCommand> free_data;
  free_data->SetClientData(data);
  free_data->SetCallback(
      [](vtkObject*, unsigned long, void* client, void*) { delete static_cast<ObserverData*>(client); });
  window_->AddObserver(vtkCommand::DeleteEvent, free_data);

  width_ = 16;
  height_ = 16;
  context_->make_current(width_, height_);
  window_->SetOwnContext(0);
  window_->SetReadyForRendering(true);
  window_->SetIsCurrent(true);
  window_->SetOffScreenRendering(1);
  window_->SetMultiSamples(0);  // FXAA instead: deterministic, and MSAA is capped at 4x on llvmpipe
  window_->SetSize(width_, height_);
  window_->SetFrameBlitModeToNoBlit();
  if (!window_->InitializeFromCurrentContext()) {
    throw RunError(fmt::format("VTK could not initialise on the {} context ({}): OpenGL 3.2 is required",
                               to_string(backend), context_->renderer_name()));
  }
}

OffscreenWindow::~OffscreenWindow() {
  context_->make_current(std::max(width_, 1), std::max(height_, 1));
  window_->ReleaseGraphicsResources(window_);  // the last renderer's buffers too, while it is attached
  window_->GetRenderers()->RemoveAllItems();
  window_ = nullptr;
}

void OffscreenWindow::render(std::initializer_list<vtkRenderer*> renderers, int width, int height) {
  if (width < 1 || height < 1) {
    throw RunError(fmt::format("cannot render an image of {} x {} pixels", width, height));
  }
  width_ = width;
  height_ = height;
  context_->make_current(width, height);
  window_->SetSize(width, height);
  window_->GetRenderers()->RemoveAllItems();
  for (vtkRenderer* renderer : renderers) window_->AddRenderer(renderer);
  window_->Render();
}

Image OffscreenWindow::read_pixels() {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window_);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();  // a re-render would change ~0.2% of the pixels (docs/rendering.md)
  grab->Update();
  vtkImageData* data = grab->GetOutput();
  const int* dims = data->GetDimensions();
  Image image;
  image.width = dims[0];
  image.height = dims[1];
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  const auto* source = static_cast<const std::uint8_t*>(data->GetScalarPointer());
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  for (int y = 0; y < image.height; ++y) {
    std::memcpy(image.rgb.data() + y * stride, source + (image.height - 1 - y) * stride, stride);
  }
  return image;
}

}  // namespace debrislab::render::detail
