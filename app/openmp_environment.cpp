#include "openmp_environment.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace debrislab::app {

namespace {

/// Set together with GOMP_SPINCOUNT when debrislab made the choice, so that the program executed again (and
/// the child processes of `lab --jobs`) can tell the user's setting from its own.
constexpr const char* kMarker = "DEBRISLAB_SPINCOUNT";

}  // namespace

void adopt_wait_policy(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
  setenv("GOMP_SPINCOUNT", default_spin_count, 1);
  setenv(kMarker, default_spin_count, 1);
  execv("/proc/self/exe", argv);
  // Not reached unless the exec failed: go on with OpenMP's own default, and say so.
  std::perror("debrislab: warning: cannot execute /proc/self/exe again to set GOMP_SPINCOUNT");
  unsetenv("GOMP_SPINCOUNT");
  unsetenv(kMarker);
}

const char* wait_policy_description() {
  static const std::string description = [] {
    const char* policy = std::getenv("OMP_WAIT_POLICY");
    const char* spin = std::getenv("GOMP_SPINCOUNT");
    const char* marker = std::getenv(kMarker);
    if (policy == nullptr && spin != nullptr && marker != nullptr && std::strcmp(spin, marker) == 0) {
      return std::string("spin ") + spin + ", then sleep (debrislab's default)";
    }
    std::string text;
    if (policy != nullptr) text = std::string("OMP_WAIT_POLICY=") + policy;
    if (spin != nullptr) text += (text.empty() ? "" : ", ") + std::string("GOMP_SPINCOUNT=") + spin;
    return text.empty() ? std::string("OpenMP's default") : text;
  }();
  return description.c_str();
}

}  // namespace debrislab::app
