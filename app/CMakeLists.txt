# The debrislab command line: one file per subcommand, and the stages that `lab` and `demo` chain.

# The progress display is a library of its own so that tests/app can test it without the executable.
add_library(debrislab_progress STATIC progress.cpp)
target_include_directories(debrislab_progress PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(debrislab_progress PUBLIC debrislab_options PRIVATE fmt::fmt)

add_executable(debrislab
  main.cpp
  cmd_check.cpp
  cmd_simulate.cpp
  cmd_render.cpp
  cmd_report.cpp
  cmd_lab.cpp
  cmd_demo.cpp
  cmd_sweep.cpp
  cmd_export.cpp
  scene_plan.cpp
  run_stage.cpp
  render_stage.cpp
  report_stage.cpp
  lab_pipeline.cpp
  openmp_environment.cpp
  stop_signals.cpp
  did_you_mean.cpp
  mpi_queue.cpp
)
target_link_libraries(debrislab PRIVATE
  debrislab_lab debrislab_render debrislab_report debrislab_progress debrislab_options CLI11::CLI11 fmt::fmt
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_compile_definitions(debrislab PRIVATE
  DEBRISLAB_VERSION="${PROJECT_VERSION}"
  DEBRISLAB_GIT_REVISION="${DEBRISLAB_GIT_REVISION}")
# docs/rendering.md: the executable must export a no-op glxewInit() so that GLEW's GLX lookup finds it.
set_target_properties(debrislab PROPERTIES ENABLE_EXPORTS ON)

# Open MPI (Debian's libopenmpi-dev) lets `sweep` spread its points over ranks (mpirun, srun); without it the
# sweep runs on one machine.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(debrislab PRIVATE MPI::MPI_CXX)
  target_compile_definitions(debrislab PRIVATE DEBRISLAB_WITH_MPI)
  message(STATUS "debrislab: sweep with MPI ${MPI_CXX_VERSION}")
else()
  message(STATUS "debrislab: sweep without MPI (Open MPI not found)")
endif()
