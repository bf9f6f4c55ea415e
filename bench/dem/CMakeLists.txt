# DEM throughput on the peers' start states; see bench/README.md.
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE debrislab_lab debrislab_options CLI11::CLI11 fmt::fmt)
target_compile_definitions(bench_dem PRIVATE DEBRISLAB_SHARED_DIR="${DEBRISLAB_SHARED_DIR}")
