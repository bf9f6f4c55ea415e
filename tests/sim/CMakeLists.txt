debrislab_add_test(NAME test_sim LABEL sim
  SOURCES
    test_run_file.cpp
    test_neighbor_grid.cpp
  LIBS debrislab_sim hdf5::hdf5 fmt::fmt)
