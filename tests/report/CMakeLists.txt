# tests for report/
debrislab_add_test(NAME debrislab_report_metrics_tests LABEL report
  SOURCES test_metrics.cpp
  LIBS debrislab_report debrislab_lab)
debrislab_add_test(NAME debrislab_report_claims_tests LABEL report
  SOURCES test_claims.cpp
  LIBS debrislab_report debrislab_lab)
debrislab_add_test(NAME debrislab_report_writer_tests LABEL report
  SOURCES test_writers.cpp test_charts.cpp
  LIBS debrislab_report debrislab_lab debrislab_render debrislab_render_synthetic PkgConfig::PANGOCAIRO)
debrislab_add_test(NAME debrislab_report_assembly_tests LABEL report
  SOURCES test_report.cpp
  LIBS debrislab_report debrislab_lab nlohmann_json::nlohmann_json)

# Golden images of the report's charts (tests/render/README.md gives the protocol).
add_executable(chart_golden chart_golden.cpp)
target_link_libraries(chart_golden PRIVATE debrislab_report debrislab_render_synthetic debrislab_options fmt::fmt)
target_include_directories(chart_golden PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
debrislab_golden_test(NAME thickness_contours LABEL report COMMAND chart_golden --chart thickness)
debrislab_golden_test(NAME plan_outlines LABEL report COMMAND chart_golden --chart outlines)
debrislab_golden_test(NAME side_profiles LABEL report COMMAND chart_golden --chart profiles)
debrislab_golden_test(NAME gradation_curves LABEL report COMMAND chart_golden --chart gradation)
debrislab_golden_test(NAME timing_bars LABEL report COMMAND chart_golden --chart timing)
debrislab_golden_test(NAME claim_spread LABEL report COMMAND chart_golden --chart spread)
