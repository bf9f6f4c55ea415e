// Output files that are whole or absent: written under a temporary name beside the final one and renamed over
// it once complete, so that a write that fails or is cut short (a full disk, a kill) leaves no file that
// looks complete, and an earlier file of that name stays until the new one is whole. Used for every figure,
// table and report file (the run file has its own scheme: run_file.hpp). Header-only, like error.hpp, so that
// the report library uses it without linking the simulator.
#pragma once

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>

#include "debrislab/sim/error.hpp"

namespace debrislab {

class OutputFile {
 public:
  /// `what` names the file in messages ("PNG image", "metrics file").
  OutputFile(std::string path, std::string what);
  ~OutputFile();  ///< removes the temporary file unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::string& path() const { return path_; }
  /// Where to write: PATH.partial.
  const std::string& temporary() const { return temporary_; }
  /// Renames the temporary file over the path. RunError naming the file and the cause.
  void commit();
  /// Throws RunError "cannot write <what> <path>: <cause>", the cause errno's text at the call.
  [[noreturn]] void fail(std::string_view cause) const;
  /// Throws fail() with the text of errno (as a failed write, flush or close left it).
  [[noreturn]] void fail_with_errno() const;

 private:
  std::string path_, temporary_, what_;
  bool committed_ = false;
};

/// Opens `file.temporary()` for binary writing (RunError with the cause when it cannot).
std::FILE* open_output(const OutputFile& file);
/// Flushes and closes `stream`; a failure (a full disk shows here) throws RunError with the cause.
void close_output(const OutputFile& file, std::FILE* stream);
/// Writes `bytes` as the whole file at `path` (temporary, then renamed).
void write_output_file(const std::string& path, std::string_view bytes, const std::string& what);

// ---------------------------------------------------------------------------------------------------------
inline OutputFile::OutputFile(std::string path, std::string what)
    : path_(std::move(path)), temporary_(path_ + ".partial"), what_(std::move(what)) {}

inline OutputFile::~OutputFile() {
  if (!committed_) std::remove(temporary_.c_str());
}

inline void OutputFile::commit() {
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    fail(fmt::format("cannot rename {} to it ({})", temporary_, std::strerror(errno)));
  }
  committed_ = true;
}

inline void OutputFile::fail(std::string_view cause) const {
  throw RunError(fmt::format("cannot write {} {}: {}", what_, path_, cause));
}

inline void OutputFile::fail_with_errno() const {
  fail(errno != 0 ? std::strerror(errno) : "the write failed");
}

inline std::FILE* open_output(const OutputFile& file) {
  std::FILE* stream = std::fopen(file.temporary().c_str(), "wb");
  if (stream == nullptr)
    file.fail(fmt::format("cannot create {} ({})", file.temporary(), std::strerror(errno)));
  return stream;
}

inline void close_output(const OutputFile& file, std::FILE* stream) {
  errno = 0;
  const bool flushed = std::fflush(stream) == 0 && std::ferror(stream) == 0;
  const int flush_error = errno;
  const bool closed = std::fclose(stream) == 0;
  if (!flushed) {
    errno = flush_error;
    file.fail_with_errno();
  }
  if (!closed) file.fail_with_errno();
}

inline void write_output_file(const std::string& path, std::string_view bytes, const std::string& what) {
  OutputFile file(path, what);
  std::FILE* stream = open_output(file);
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), stream) != bytes.size()) {
    const int error = errno;
    std::fclose(stream);
    errno = error;
    file.fail_with_errno();
  }
  close_output(file, stream);
  file.commit();
}

}  // namespace debrislab
