# Tests for render/: unit tests (Catch2) and golden-image tests (README.md describes the protocol).
debrislab_add_test(NAME test_render LABEL render
  SOURCES test_render.cpp test_image.cpp test_run_input.cpp test_export.cpp golden_scenes.cpp
  LIBS debrislab_render debrislab_render_synthetic debrislab_report debrislab_lab fmt::fmt)
# test_export.cpp reads the exported VTK PolyData back with VTK's own reader.
find_package(VTK REQUIRED COMPONENTS IOXML)
target_link_libraries(test_render PRIVATE VTK::IOXML)
# The GL forwarders and glxewInit must be in the executable's dynamic symbol table (docs/rendering.md).
set_target_properties(test_render PROPERTIES ENABLE_EXPORTS ON)

add_executable(render_golden render_golden.cpp golden_scenes.cpp)
target_link_libraries(render_golden PRIVATE debrislab_render debrislab_render_synthetic debrislab_options fmt::fmt)
target_include_directories(render_golden PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
set_target_properties(render_golden PROPERTIES ENABLE_EXPORTS ON)

debrislab_golden_test(NAME highspeed_flow LABEL render COMMAND render_golden --scene flow --view highspeed)
debrislab_golden_test(NAME bin_before_release LABEL render COMMAND render_golden --scene bin --view bin)
debrislab_golden_test(NAME geometry LABEL render COMMAND render_golden --scene flume --view geometry)
debrislab_golden_test(NAME deposit_side LABEL render COMMAND render_golden --scene deposit --view side)
debrislab_golden_test(NAME deposit_top LABEL render COMMAND render_golden --scene deposit --view top)
