#include "progress.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <unistd.h>

namespace debrislab::app {

namespace {

/// Terminal updates faster than this only cost time and flicker.
constexpr double terminal_refresh_seconds = 0.2;

std::string format_rate(double steps_per_second) {
  if (steps_per_second >= 1e6) return fmt::format("{:.2f}M", steps_per_second / 1e6);
  if (steps_per_second >= 1e3) return fmt::format("{:.1f}k", steps_per_second / 1e3);
  return fmt::format("{:.0f}", steps_per_second);
}

}  // namespace

std::string format_duration(double seconds) {
  const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  return fmt::format("{}:{:02}:{:02}", total / 3600, (total / 60) % 60, total % 60);
}

std::string format_progress(const ProgressReading& reading) {
  // The share is of the whole run, from t = 0; the rate and the ETA are of this run (or resumption) alone.
  const double done = reading.simulated_time - reading.start_time;
  const double percent = reading.end_time > 0.0
                             ? 100.0 * std::clamp(reading.simulated_time / reading.end_time, 0.0, 1.0)
                             : 100.0;
  std::string text =
      fmt::format("t = {:.3f} / {:.3f} s ({:.1f}%)", reading.simulated_time, reading.end_time, percent);
  if (reading.elapsed_seconds > 0.0) {
    text += fmt::format("  {} steps/s",
                        format_rate(static_cast<double>(reading.steps) / reading.elapsed_seconds));
  } else {
    text += "  -- steps/s";
  }
  if (done > 0.0 && reading.elapsed_seconds > 0.0) {
    const double remaining = std::max(0.0, reading.end_time - reading.simulated_time);
    text += "  ETA " + format_duration(remaining * reading.elapsed_seconds / done);
  } else {
    text += "  ETA --";
  }
  return text;
}

ProgressDisplay::Mode ProgressDisplay::detect_mode(std::FILE* out) {
  return isatty(fileno(out)) != 0 ? Mode::terminal : Mode::lines;
}

ProgressDisplay::ProgressDisplay(std::FILE* out, double end_time, Mode mode, double line_interval_seconds,
                                 double start_time)
    : out_(out),
      start_time_(start_time),
      end_time_(end_time),
      mode_(mode),
      interval_(mode == Mode::terminal ? terminal_refresh_seconds : line_interval_seconds),
      start_(std::chrono::steady_clock::now()) {
  last_reading_.start_time = start_time;
  last_reading_.simulated_time = start_time;
  last_reading_.end_time = end_time;
}

ProgressDisplay::~ProgressDisplay() {
  if (!finished_ && printed_ > 0) {
    finish_at(last_reading_.simulated_time, last_reading_.steps, last_reading_.elapsed_seconds);
  }
}

double ProgressDisplay::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressDisplay::update(double simulated_time, std::int64_t steps) {
  update_at(simulated_time, steps, elapsed());
}

void ProgressDisplay::update_at(double simulated_time, std::int64_t steps, double elapsed_seconds) {
  last_reading_ = {start_time_, simulated_time, end_time_, steps, elapsed_seconds};
  if (mode_ == Mode::off || finished_) return;
  // The first line waits one interval too: a run that ends sooner needs no progress.
  const double since = elapsed_seconds - last_print_.value_or(0.0);
  if (since < interval_) return;
  print(last_reading_, false);
  last_print_ = elapsed_seconds;
}

void ProgressDisplay::finish(double simulated_time, std::int64_t steps) {
  finish_at(simulated_time, steps, elapsed());
}

void ProgressDisplay::finish_at(double simulated_time, std::int64_t steps, double elapsed_seconds) {
  if (finished_) return;
  finished_ = true;
  last_reading_ = {start_time_, simulated_time, end_time_, steps, elapsed_seconds};
  if (mode_ == Mode::off) return;
  print(last_reading_, true);
}

void ProgressDisplay::print(const ProgressReading& reading, bool final) {
  std::string text = format_progress(reading);
  if (final) text += fmt::format("  done in {}", format_duration(reading.elapsed_seconds));
  if (mode_ == Mode::terminal) {
    // Pad over the remains of a longer previous line, then return to its start.
    const std::size_t width = text.size();
    if (width < last_width_) text.append(last_width_ - width, ' ');
    last_width_ = width;
    fmt::print(out_, "\r{}{}", text, final ? "\n" : "");
  } else {
    fmt::print(out_, "{}\n", text);
  }
  std::fflush(out_);
  ++printed_;
}

}  // namespace debrislab::app
