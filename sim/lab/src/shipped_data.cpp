#include "debrislab/sim/shipped_data.hpp"

#include <system_error>

#ifndef DEBRISLAB_SCENES_DIR
#error "DEBRISLAB_SCENES_DIR must name the scenes/ directory of the source tree"
#endif

namespace debrislab::sim {

std::filesystem::path shipped_scenes_directory() {
  static const std::filesystem::path directory = [] {
    std::error_code error;
    const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
    if (!error) {
      const std::filesystem::path installed =
          executable.parent_path().parent_path() / "share" / "debrislab" / "scenes";
      if (std::filesystem::is_directory(installed / "gradations", error)) return installed;
    }
    return std::filesystem::path(DEBRISLAB_SCENES_DIR);
  }();
  return directory;
}

}  // namespace debrislab::sim
