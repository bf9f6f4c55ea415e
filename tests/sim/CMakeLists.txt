debrislab_add_test(NAME test_sim LABEL sim
  SOURCES
    test_run_file.cpp
    test_scene_file.cpp
    test_neighbor_grid.cpp
    test_contact_law.cpp
    test_contact_batch.cpp
    test_engine_physics.cpp
    test_wall_contacts.cpp
    test_engine_determinism.cpp
    test_run.cpp
    test_gradation.cpp
    test_flume.cpp
    test_lab_run.cpp
    test_moving_walls.cpp
    test_lost_particles.cpp
  LIBS debrislab_lab hdf5::hdf5 fmt::fmt)
# Verification tests exercise the parts of the contact law, which are private to the library.
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/sim/engine/src)

# The XDMF sidecar read by libxdmf3, the library under ParaView's Xdmf3 readers (Debian libxdmf-dev; its
# CMake file names no targets, so the serial build's libraries are found here).
find_path(XDMF3_INCLUDE_DIR XdmfReader.hpp)
find_library(XDMF3_LIBRARY Xdmf PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/xdmf/serial NO_DEFAULT_PATH)
find_library(XDMF3_CORE_LIBRARY XdmfCore PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/xdmf/serial NO_DEFAULT_PATH)
find_package(Boost REQUIRED)
find_package(LibXml2 REQUIRED)
if(NOT XDMF3_INCLUDE_DIR OR NOT XDMF3_LIBRARY OR NOT XDMF3_CORE_LIBRARY)
  message(FATAL_ERROR "libxdmf3 (Debian package libxdmf-dev) is not found: the XDMF test reads the sidecar with "
                      "it. Install it with tools/install-deps.sh.")
endif()
debrislab_add_test(NAME test_xdmf LABEL sim
  SOURCES test_xdmf.cpp
  LIBS debrislab_runfile fmt::fmt ${XDMF3_LIBRARY} ${XDMF3_CORE_LIBRARY} Boost::headers LibXml2::LibXml2)
target_include_directories(test_xdmf SYSTEM PRIVATE ${XDMF3_INCLUDE_DIR})
