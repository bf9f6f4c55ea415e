// Progress of a long run: on a terminal one line rewritten in place (simulated time, steps per second, ETA);
// otherwise (a log file, CI) a plain line at a fixed wall-clock interval, so logs stay readable.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

namespace debrislab::app {

/// One progress reading and what it implies.
struct ProgressReading {
  double start_time = 0.0;       ///< [s] simulated time when the run (or its resumption) started
  double simulated_time = 0.0;   ///< [s] simulated time reached
  double end_time = 0.0;         ///< [s] simulated time at which the run ends
  std::int64_t steps = 0;        ///< steps done
  double elapsed_seconds = 0.0;  ///< wall-clock time since the run started
};

/// "t = 0.412 / 3.000 s (13.7%)  12.3k steps/s  ETA 0:03:05"; the ETA extrapolates the wall time per
/// simulated second so far, and reads "ETA --" until there is something to extrapolate.
std::string format_progress(const ProgressReading& reading);

/// "1:02:03" for 3723 s, "0:00:07" for 7.2 s.
std::string format_duration(double seconds);

class ProgressDisplay {
 public:
  enum class Mode { terminal, lines, off };

  /// Mode terminal when `out` is a terminal, lines otherwise.
  static Mode detect_mode(std::FILE* out);

  /// `line_interval_seconds`: wall time between plain lines (Mode::lines); terminal updates are limited
  /// to about five a second. `start_time`: the simulated time the run starts from (non-zero on resume).
  ProgressDisplay(std::FILE* out, double end_time, Mode mode, double line_interval_seconds = 10.0,
                  double start_time = 0.0);
  ~ProgressDisplay();
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

  /// Reports progress, measuring wall time with the steady clock.
  void update(double simulated_time, std::int64_t steps);
  /// Reports progress at an explicit wall time since the start (for tests and for callers with a clock).
  void update_at(double simulated_time, std::int64_t steps, double elapsed_seconds);
  /// Prints the final reading (and ends the terminal line). Called by the destructor if not called before.
  void finish(double simulated_time, std::int64_t steps);
  void finish_at(double simulated_time, std::int64_t steps, double elapsed_seconds);

  /// Number of readings printed so far.
  int printed() const { return printed_; }

 private:
  void print(const ProgressReading& reading, bool final);
  double elapsed() const;

  std::FILE* out_;
  double start_time_;
  double end_time_;
  Mode mode_;
  double interval_;
  std::chrono::steady_clock::time_point start_;
  std::optional<double> last_print_;
  ProgressReading last_reading_;
  bool finished_ = false;
  int printed_ = 0;
  std::size_t last_width_ = 0;
};

}  // namespace debrislab::app
