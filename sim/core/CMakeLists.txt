# debrislab_core: header-only; what every library shares. Uses fmt only.
add_library(debrislab_core INTERFACE)
target_include_directories(debrislab_core INTERFACE include)
target_link_libraries(debrislab_core INTERFACE debrislab_options fmt::fmt)
