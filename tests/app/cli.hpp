// Running the built debrislab executable from a test, as a user runs it.
#pragma once

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace debrislab::test {

struct Result {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs a shell command and collects its output (stdout and stderr) and exit code.
inline Result run_shell(const std::string& command) {
  Result result;
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr)
    result.output += buffer.data();
  const int status = pclose(pipe);
  // A signal (a crash) is not an exit code: report it as -1 so that no expected code matches.
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Runs debrislab with `arguments` (a shell fragment).
inline Result run(const std::string& arguments) {
  return run_shell(std::string("'") + DEBRISLAB_EXECUTABLE + "' " + arguments);
}

/// An empty folder `name` of this test process under the system's temporary directory.
inline std::filesystem::path scratch_folder(const std::string& name) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / ("debrislab_test_cli_" + std::to_string(getpid())) / name;
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  return folder;
}

/// The whole text of the file at `path` ("" when it cannot be read).
inline std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Writes `text` to the file at `path`, replacing it.
inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

}  // namespace debrislab::test
