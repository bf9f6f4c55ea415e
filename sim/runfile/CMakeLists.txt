# debrislab_runfile: the run file (HDF5, private here), its XDMF sidecar, the write lock, and the lab's
# geometry as the run file stores it (flume_geometry.hpp). Uses debrislab_core.
add_library(debrislab_runfile
  src/run_file.cpp
  src/xdmf.cpp
  src/write_lock.cpp
  src/sha256.cpp
  src/input_files.cpp
)
target_include_directories(debrislab_runfile PUBLIC include PRIVATE src)
target_link_libraries(debrislab_runfile PUBLIC debrislab_core PRIVATE hdf5::hdf5 fmt::fmt)
target_compile_definitions(debrislab_runfile PRIVATE DEBRISLAB_GIT_REVISION="${DEBRISLAB_GIT_REVISION}")
