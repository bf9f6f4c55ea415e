#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::runfile {

WriteLock::WriteLock(const std::string& run_path) : lock_path_(run_path + ".lock") {
  // The lock file is removed on release; a lock taken on a file that another process has just removed (or
  // replaced) guards nothing, so the file at the path must still be the one locked, else try again.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw InputError(
          fmt::format("{}: cannot create the lock file {} ({}): expected a folder one can write to", run_path,
                      lock_path_, std::strerror(errno)));
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      char holder[32] = {};
      const ssize_t got = ::pread(fd, holder, sizeof holder - 1, 0);
      ::close(fd);
      if (error == EWOULDBLOCK) {
        throw InputError(fmt::format(
            "{} is being written by another run (process {}): expected one run per run file; wait for it, or "
            "give another -o",
            run_path, got > 0 ? std::string(holder, static_cast<std::size_t>(got)) : std::string("unknown")));
      }
      throw InputError(fmt::format("{}: cannot lock {} ({})", run_path, lock_path_, std::strerror(error)));
    }
    struct stat locked {
    }, named{};
    if (::fstat(fd, &locked) == 0 && ::stat(lock_path_.c_str(), &named) == 0 &&
        locked.st_ino == named.st_ino && locked.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid());
      // Should this fail, only the message a refused second run gives lacks the id.
      const bool noted = ::ftruncate(fd, 0) == 0 &&
                         ::pwrite(fd, pid.data(), pid.size(), 0) == static_cast<ssize_t>(pid.size());
      static_cast<void>(noted);
      descriptor_ = fd;
      return;
    }
    ::close(fd);
  }
  throw InputError(fmt::format("{}: cannot take the lock {}: it keeps being replaced", run_path, lock_path_));
}

WriteLock::~WriteLock() {
  if (descriptor_ < 0) return;
  ::unlink(lock_path_.c_str());  // while still locked: whoever opens it next makes a new one
  ::close(descriptor_);
}

}  // namespace debrislab::runfile
