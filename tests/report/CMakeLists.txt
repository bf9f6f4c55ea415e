# tests for report/
debrislab_add_test(NAME debrislab_report_metrics_tests LABEL report
  SOURCES test_metrics.cpp
  LIBS debrislab_report debrislab_lab)
debrislab_add_test(NAME debrislab_report_claims_tests LABEL report
  SOURCES test_claims.cpp
  LIBS debrislab_report debrislab_lab)
debrislab_add_test(NAME debrislab_report_writer_tests LABEL report
  SOURCES test_writers.cpp
  LIBS debrislab_report debrislab_lab PkgConfig::PANGOCAIRO)
debrislab_add_test(NAME debrislab_report_assembly_tests LABEL report
  SOURCES test_report.cpp
  LIBS debrislab_report debrislab_lab nlohmann_json::nlohmann_json)
