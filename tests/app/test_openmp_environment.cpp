// How the program's OpenMP threads wait (app/openmp_environment.hpp), read back from libgomp itself: with
// OMP_DISPLAY_ENV=verbose libgomp prints the settings it started with, so the test sees what the runtime
// took, not what the program meant to set. The last display is the program's own (the first one, before it
// executes itself again, shows libgomp's defaults).
#include <string>

#include "cli.hpp"

namespace {

/// The value libgomp's last display gives for `name` (e.g. "GOMP_SPINCOUNT"), "" when absent.
std::string displayed(const std::string& output, const std::string& name) {
  const std::size_t at = output.rfind("  " + name + " = '");
  if (at == std::string::npos) return "";
  const std::size_t begin = at + name.size() + 6;
  return output.substr(begin, output.find('\'', begin) - begin);
}

}  // namespace

TEST_CASE("with no setting of the user's, OpenMP threads spin 300 times and then sleep", "[app][openmp]") {
  const auto r = debrislab::test::run_shell(
      std::string("env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT OMP_DISPLAY_ENV=verbose '") +
      DEBRISLAB_EXECUTABLE + "' --version");
  REQUIRE(r.exit_code == 0);
  CHECK(displayed(r.output, "GOMP_SPINCOUNT") == "300");
  CHECK(r.output.find("debrislab ") != std::string::npos);
}

TEST_CASE("a wait policy or spin count the user set is kept", "[app][openmp]") {
  const std::string exe = std::string(" OMP_DISPLAY_ENV=verbose '") + DEBRISLAB_EXECUTABLE + "' --version";
  const auto active = debrislab::test::run_shell("env -u GOMP_SPINCOUNT OMP_WAIT_POLICY=active" + exe);
  REQUIRE(active.exit_code == 0);
  CHECK(displayed(active.output, "OMP_WAIT_POLICY") == "ACTIVE");
  CHECK(displayed(active.output, "GOMP_SPINCOUNT") == "30000000000");
  const auto spin = debrislab::test::run_shell("env -u OMP_WAIT_POLICY GOMP_SPINCOUNT=5000" + exe);
  REQUIRE(spin.exit_code == 0);
  CHECK(displayed(spin.output, "GOMP_SPINCOUNT") == "5000");
}

TEST_CASE("the run summary says how many threads ran and how they wait", "[app][openmp]") {
  const auto folder = debrislab::test::scratch_folder("openmp_summary");
  const auto r = debrislab::test::run_shell(std::string("cd '") + folder.string() +
                                            "' && env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT '" +
                                            DEBRISLAB_EXECUTABLE + "' --threads 1 simulate '" +
                                            DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml' -o run.h5");
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.output,
             Catch::Contains("threads         1 (OpenMP waits: spin 300, then sleep (debrislab's default))"));
  CHECK_THAT(r.output, Catch::Contains("% of 1 core"));
}
