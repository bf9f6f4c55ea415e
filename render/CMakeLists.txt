# debrislab_render: the off-screen renderer (render/README.md says why it makes its own GL
# context). Public headers carry no VTK or GL types; all of that stays in src/.
find_package(VTK REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor FiltersCore FiltersSources FiltersModeling FiltersGeometry
  IOImage IOXML IOGeometry ImagingCore RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
  IOExport InteractionStyle)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

add_library(debrislab_render
  src/gl_context.cpp
  src/gl_forward.cpp
  src/vtk_window.cpp
  src/style.cpp
  src/renderer.cpp
  src/image.cpp
  src/sequences.cpp
  src/run_input.cpp
  src/export.cpp
  src/model.cpp
)
target_include_directories(debrislab_render PUBLIC include PRIVATE src)
target_link_libraries(debrislab_render
  PUBLIC debrislab_options
  PRIVATE ${VTK_LIBRARIES} ZLIB::ZLIB fmt::fmt Threads::Threads ${CMAKE_DL_LIBS})
# The run file (src/run_input.cpp, src/export.cpp), the lab geometry it stores and the error types.
target_link_libraries(debrislab_render PUBLIC debrislab_runfile)
vtk_module_autoinit(TARGETS debrislab_render MODULES ${VTK_LIBRARIES})
# Every executable that links the renderer must export glxewInit, glXGetProcAddressARB and the GL
# forwarders of src/gl_forward.cpp (README.md "Contexts"); this does what ENABLE_EXPORTS ON does, for all.
target_link_options(debrislab_render INTERFACE "LINKER:--export-dynamic")

# Synthetic scenes (the paper's flume, a bin fill, a flow, a deposit) for the golden tests and the render
# benchmark: a library of its own, since it builds the flume with debrislab_lab, which the renderer does not use.
add_library(debrislab_render_synthetic src/synthetic.cpp)
target_link_libraries(debrislab_render_synthetic PUBLIC debrislab_render PRIVATE debrislab_lab)
