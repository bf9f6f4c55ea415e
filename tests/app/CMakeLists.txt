# tests for app/: the progress display as a library, the command line by running the built executable.
debrislab_add_test(NAME test_app LABEL app
  SOURCES
    test_progress.cpp
    test_cli.cpp
    test_lab_cli.cpp
    test_openmp_environment.cpp
  LIBS debrislab_progress debrislab_lab fmt::fmt nlohmann_json::nlohmann_json hdf5::hdf5)
target_compile_definitions(test_app PRIVATE DEBRISLAB_EXECUTABLE="$<TARGET_FILE:debrislab>"
  DEBRISLAB_CMAKE_COMMAND="${CMAKE_COMMAND}")
add_dependencies(test_app debrislab)
