# debrislab_report: deposit metrics, the paper-claims check, HTML and PDF report assembly.
# It reads plain data only (the command line converts run files with debrislab::runfile::Reader); of the
# simulator it uses the run file's types and the lab geometry it stores (debrislab_runfile) and the errors.
find_package(CGAL REQUIRED)
# Boost.Math (header-only): Student's t quantiles for the claims' test of means over seeds.
find_package(Boost REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PANGOCAIRO REQUIRED IMPORTED_TARGET GLOBAL pangocairo cairo)

add_library(debrislab_report
  src/lab_geometry.cpp
  src/metrics.cpp
  src/outline.cpp
  src/claims.cpp
  src/html.cpp
  src/pdf.cpp
  src/assemble.cpp
  src/data_out.cpp
  src/charts.cpp
)
target_include_directories(debrislab_report PUBLIC include PRIVATE src)
# three.js (Debian's libjs-three): the HTML report's 3-D viewer, copied into each report folder.
find_path(DEBRISLAB_THREE_JS_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH REQUIRED)
target_compile_definitions(debrislab_report PRIVATE DEBRISLAB_THREE_JS_DIR="${DEBRISLAB_THREE_JS_DIR}")
target_link_libraries(debrislab_report
  PUBLIC debrislab_options debrislab_runfile
  PRIVATE Eigen3::Eigen CGAL::CGAL Boost::headers PkgConfig::PANGOCAIRO nlohmann_json::nlohmann_json fmt::fmt)
