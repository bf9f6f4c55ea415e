# debrislab_sim: the DEM core. Depends on Eigen, OpenMP and HDF5; toml++ (header-only) is private to the
# scene reader. No rendering or report code here.
add_library(debrislab_sim
  src/run_file.cpp
  src/xdmf.cpp
  src/write_lock.cpp
  src/sha256.cpp
  src/neighbor_grid.cpp
  src/scene.cpp
  src/scene_file.cpp
  src/scene_toml.cpp
  src/scene_stl.cpp
  src/scene_lammps.cpp
  src/lab.cpp
  src/gradation.cpp
  src/shipped_data.cpp
  src/flume.cpp
  src/engine.cpp
  src/ball_contacts.cpp
  src/facet_geometry.cpp
  src/wall_contacts.cpp
  src/lab_run.cpp
  src/run.cpp
)
target_include_directories(debrislab_sim PUBLIC include PRIVATE src)
target_link_libraries(debrislab_sim
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX debrislab_options
  PRIVATE hdf5::hdf5 fmt::fmt tomlplusplus::tomlplusplus)
target_compile_definitions(debrislab_sim PRIVATE DEBRISLAB_GIT_REVISION="${DEBRISLAB_GIT_REVISION}")
# The source tree's scenes/, where a binary run from its build tree finds the shipped scenes (an installed one
# finds them under its prefix: src/shipped_data.cpp).
target_compile_definitions(debrislab_sim PRIVATE DEBRISLAB_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
# The batched contact law is optimised for vectorisation in every build type, so that the tests run the
# code a release build runs.
set_source_files_properties(src/ball_contacts.cpp PROPERTIES COMPILE_OPTIONS -O3)
# A checked engine: every neighbour build and part plan verified against its definition (Engine::set_validation
# on by default). Slow; for debugging a run that looks wrong.
option(DEBRISLAB_VALIDATE "check the engine's neighbour lists, part plans and boundary lists at every build" OFF)
if(DEBRISLAB_VALIDATE)
  target_compile_definitions(debrislab_sim PRIVATE DEBRISLAB_VALIDATE=1)
endif()
