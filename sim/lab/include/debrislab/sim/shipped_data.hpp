// Where the scenes and gradation curves shipped with debrislab are: installed (cmake --install) under
// PREFIX/share/debrislab/scenes beside PREFIX/bin/debrislab, or in the source tree's scenes/ for a binary run
// from its build tree.
#pragma once

#include <filesystem>

namespace debrislab::sim {

/// PREFIX/share/debrislab/scenes when the running executable lies in PREFIX/bin and that folder holds the
/// gradation curves; otherwise the scenes/ folder of the source tree this binary was built from.
std::filesystem::path shipped_scenes_directory();

}  // namespace debrislab::sim
