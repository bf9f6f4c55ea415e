# debrislab_scene: scene files into the engine's scene: TOML (toml++, private here) for generic and lab
# scenes, STL walls, LAMMPS/LIGGGHTS data files. Uses debrislab_engine (the scene types) and debrislab_core.
add_library(debrislab_scene
  src/scene_file.cpp
  src/scene_toml.cpp
  src/scene_stl.cpp
  src/scene_lammps.cpp
  src/lab.cpp
)
target_include_directories(debrislab_scene PUBLIC include PRIVATE src)
target_link_libraries(debrislab_scene
  PUBLIC debrislab_engine debrislab_core
  PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
