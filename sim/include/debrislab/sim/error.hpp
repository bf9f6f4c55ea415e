// The two kinds of failure the command line tells apart (exit code 2 and 1).
#pragma once

#include <stdexcept>
#include <string>

namespace debrislab {

/// Bad input: a scene, run file or option the user must change. The message names the file, the line
/// where there is one, the key, the bad value and what was expected. The command line exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that started and could not finish (blow-up, I/O failure). The command line exits with code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace debrislab
