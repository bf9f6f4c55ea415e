# Tests for render/: unit tests (Catch2) and golden-image tests (README.md describes the protocol).
debrislab_add_test(NAME test_render LABEL render
  SOURCES test_render.cpp test_image.cpp test_figures.cpp test_run_input.cpp test_export.cpp golden_scenes.cpp
  LIBS debrislab_render debrislab_render_synthetic debrislab_report debrislab_lab fmt::fmt)
# test_export.cpp reads the exported VTK PolyData back with VTK's own reader.
find_package(VTK REQUIRED COMPONENTS IOXML)
target_link_libraries(test_render PRIVATE VTK::IOXML)
# The GL forwarders and glxewInit must be in the executable's dynamic symbol table (docs/rendering.md).
set_target_properties(test_render PROPERTIES ENABLE_EXPORTS ON)

add_executable(render_golden render_golden.cpp golden_scenes.cpp)
target_link_libraries(render_golden PRIVATE debrislab_render debrislab_render_synthetic debrislab_report debrislab_options fmt::fmt)
set_target_properties(render_golden PROPERTIES ENABLE_EXPORTS ON)

# debrislab_golden_test(NAME <name> SCENE <scene> VIEW <view> [THRESHOLD <share>]): golden/<name>.png.
# THRESHOLD overrides golden_default_threshold (0.005); every override carries a comment saying why.
function(debrislab_golden_test)
  cmake_parse_arguments(G "" "NAME;SCENE;VIEW;THRESHOLD" "" ${ARGN})
  set(arguments --scene ${G_SCENE} --view ${G_VIEW} --golden ${DEBRISLAB_SOURCE_DIR}/golden/${G_NAME}.png
    --output ${CMAKE_BINARY_DIR}/Testing/Temporary/golden)
  if(G_THRESHOLD)
    list(APPEND arguments --threshold ${G_THRESHOLD})
  endif()
  add_test(NAME golden_${G_NAME} COMMAND render_golden ${arguments})
  set_tests_properties(golden_${G_NAME} PROPERTIES LABELS "render;golden")
endfunction()

debrislab_golden_test(NAME highspeed_flow SCENE flow VIEW highspeed)
debrislab_golden_test(NAME bin_before_release SCENE bin VIEW bin)
debrislab_golden_test(NAME geometry SCENE flume VIEW geometry)
debrislab_golden_test(NAME deposit_side SCENE deposit VIEW side)
debrislab_golden_test(NAME deposit_top SCENE deposit VIEW top)
debrislab_golden_test(NAME thickness_contours SCENE thickness VIEW plan)
debrislab_golden_test(NAME plan_outlines SCENE outlines VIEW chart)
debrislab_golden_test(NAME side_profiles SCENE profiles VIEW chart)
debrislab_golden_test(NAME gradation_curves SCENE gradation VIEW chart)
debrislab_golden_test(NAME timing_bars SCENE timing VIEW chart)
