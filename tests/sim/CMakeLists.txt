debrislab_add_test(NAME test_sim LABEL sim
  SOURCES
    test_run_file.cpp
    test_scene_file.cpp
    test_neighbor_grid.cpp
    test_contact_law.cpp
    test_ball_contacts.cpp
    test_engine_physics.cpp
    test_wall_contacts.cpp
    test_engine_determinism.cpp
    test_run.cpp
    test_gradation.cpp
    test_flume.cpp
    test_lab_run.cpp
    test_moving_walls.cpp
    test_lost_particles.cpp
  LIBS debrislab_sim hdf5::hdf5 fmt::fmt)
# Verification tests exercise the parts of the contact law, which are private to the library.
target_include_directories(test_sim PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
