# debrislab_engine: the DEM engine (Eigen, OpenMP) and the scene it runs, as plain data. Uses debrislab_core;
# knows no files.
add_library(debrislab_engine
  src/scene.cpp
  src/neighbor_grid.cpp
  src/engine.cpp
  src/contact_batch.cpp
  src/facet_geometry.cpp
  src/wall_contacts.cpp
)
target_include_directories(debrislab_engine PUBLIC include PRIVATE src)
target_link_libraries(debrislab_engine
  PUBLIC debrislab_core Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE fmt::fmt)
# The batched contact law is optimised for vectorisation in every build type, so that the tests run the
# code a release build runs.
set_source_files_properties(src/contact_batch.cpp PROPERTIES COMPILE_OPTIONS -O3)
# A checked engine: every neighbour build and part plan verified against its definition (Engine::set_validation
# on by default). Slow; for debugging a run that looks wrong.
option(DEBRISLAB_VALIDATE "check the engine's neighbour lists, part plans and boundary lists at every build" OFF)
if(DEBRISLAB_VALIDATE)
  target_compile_definitions(debrislab_engine PRIVATE DEBRISLAB_VALIDATE=1)
endif()
