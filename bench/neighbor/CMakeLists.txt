# Neighbour-build timing on the peers' start states (the grid is private to debrislab_engine, hence its src/).
add_executable(bench_neighbor_grid bench_neighbor_grid.cpp)
target_include_directories(bench_neighbor_grid PRIVATE ${PROJECT_SOURCE_DIR}/sim/engine/src)
target_link_libraries(bench_neighbor_grid PRIVATE debrislab_lab debrislab_options fmt::fmt)
target_compile_definitions(bench_neighbor_grid PRIVATE DEBRISLAB_SHARED_DIR="${DEBRISLAB_SHARED_DIR}")
