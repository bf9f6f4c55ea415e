// The two kinds of failure the command line tells apart (exit code 2 and 1), and a run stopped on request.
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

/// A run stopped because it was asked to (SIGINT, SIGTERM: RunOptions::stop_signal) after a complete step,
/// with a checkpoint written when there is a run file. Not a failure: derives from neither error above, so
/// that no handler of failures takes it for one. The command line exits with 128 + the signal's number.
class Interrupted : public std::exception {
 public:
  Interrupted(int signal, std::string message) : signal_(signal), message_(std::move(message)) {}
  int signal() const { return signal_; }
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  int signal_;
  std::string message_;
};

}  // namespace debrislab
