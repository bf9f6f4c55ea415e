# debrislab_lab: the paper's flume built from a lab scene, the bin's fill from a gradation curve, the lab run
# (settle, release, flow to rest) and the run driver that writes run files and resumes them. Uses
# debrislab_scene, debrislab_engine, debrislab_runfile and debrislab_core.
add_library(debrislab_lab
  src/gradation.cpp
  src/shipped_data.cpp
  src/flume.cpp
  src/lab_run.cpp
  src/run.cpp
)
target_include_directories(debrislab_lab PUBLIC include PRIVATE src)
target_link_libraries(debrislab_lab
  PUBLIC debrislab_scene debrislab_engine debrislab_runfile debrislab_core
  PRIVATE fmt::fmt)
# The source tree's scenes/, where a binary run from its build tree finds the shipped scenes (an installed one
# finds them under its prefix: src/shipped_data.cpp).
target_compile_definitions(debrislab_lab PRIVATE DEBRISLAB_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
