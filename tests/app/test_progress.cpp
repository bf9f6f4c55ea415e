// The progress display: the text of one reading, and when each mode prints.
#include <catch2/catch.hpp>

#include <cstdio>
#include <string>

#include "progress.hpp"

using namespace debrislab::app;
using Catch::Matchers::Contains;

namespace {

/// Everything written to a temporary FILE*.
std::string contents(std::FILE* file) {
  std::fflush(file);
  std::rewind(file);
  std::string text;
  for (int c = std::fgetc(file); c != EOF; c = std::fgetc(file)) text += static_cast<char>(c);
  return text;
}

int count(const std::string& text, char wanted) {
  int n = 0;
  for (char c : text) n += c == wanted ? 1 : 0;
  return n;
}

}  // namespace

TEST_CASE("durations print as h:mm:ss", "[progress]") {
  CHECK(format_duration(0.0) == "0:00:00");
  CHECK(format_duration(7.2) == "0:00:07");
  CHECK(format_duration(3723.0) == "1:02:03");
  CHECK(format_duration(-5.0) == "0:00:00");
}

TEST_CASE("a reading shows simulated time, steps per second and an extrapolated ETA", "[progress]") {
  ProgressReading reading;
  reading.end_time = 3.0;
  reading.simulated_time = 0.75;
  reading.steps = 50000;
  reading.elapsed_seconds = 10.0;
  const std::string text = format_progress(reading);
  CHECK_THAT(text, Contains("t = 0.750 / 3.000 s (25.0%)"));
  CHECK_THAT(text, Contains("5.0k steps/s"));
  // 0.75 s of simulated time took 10 s: the remaining 2.25 s take 30 s.
  CHECK_THAT(text, Contains("ETA 0:00:30"));

  ProgressReading start;
  start.end_time = 1.0;
  CHECK_THAT(format_progress(start), Contains("ETA --"));
  CHECK_THAT(format_progress(start), Contains("-- steps/s"));

  // On resume the ETA counts from where the run started again.
  ProgressReading resumed = reading;
  resumed.start_time = 0.5;
  resumed.steps = 2000000;
  CHECK_THAT(format_progress(resumed), Contains("ETA 0:01:30"));
  CHECK_THAT(format_progress(resumed), Contains("200.0k steps/s"));
  // ... and its share is still the whole run's: 0.75 of 3 s, not 0.25 of the 2.5 s left at the resumption.
  CHECK_THAT(format_progress(resumed), Contains("(25.0%)"));
}

TEST_CASE("not on a terminal: one plain line per interval, then the final line", "[progress]") {
  std::FILE* file = std::tmpfile();
  REQUIRE(file != nullptr);
  {
    ProgressDisplay display(file, 1.0, ProgressDisplay::Mode::lines, 10.0);
    for (int second = 0; second <= 35; ++second) display.update_at(second / 40.0, second * 100, second);
    CHECK(display.printed() == 3);  // at 10, 20 and 30 s
    display.finish_at(1.0, 4000, 40.0);
    CHECK(display.printed() == 4);
  }
  const std::string text = contents(file);
  CHECK(count(text, '\n') == 4);
  CHECK(count(text, '\r') == 0);
  CHECK_THAT(text, Contains("done in 0:00:40"));
  std::fclose(file);
}

TEST_CASE("on a terminal: one line rewritten in place, at most five times a second", "[progress]") {
  std::FILE* file = std::tmpfile();
  REQUIRE(file != nullptr);
  ProgressDisplay display(file, 2.0, ProgressDisplay::Mode::terminal);
  // 1 s of wall time in steps of 1/16 s (exact in binary): prints at 0.25, 0.5, 0.75 and 1.0 s.
  for (int tick = 0; tick <= 16; ++tick) display.update_at(tick / 16.0, tick * 10, tick / 16.0);
  CHECK(display.printed() == 4);
  std::string text = contents(file);
  CHECK(count(text, '\n') == 0);
  CHECK(count(text, '\r') == 4);
  display.finish_at(2.0, 2000, 1.5);
  text = contents(file);
  CHECK(count(text, '\n') == 1);
  CHECK(text.back() == '\n');
  std::fclose(file);
}

TEST_CASE("mode off prints nothing, and a display that never printed leaves no line", "[progress]") {
  std::FILE* file = std::tmpfile();
  REQUIRE(file != nullptr);
  {
    ProgressDisplay off(file, 1.0, ProgressDisplay::Mode::off);
    off.update_at(0.5, 10, 100.0);
    off.finish_at(1.0, 20, 200.0);
    CHECK(off.printed() == 0);
    ProgressDisplay quick(file, 1.0, ProgressDisplay::Mode::lines, 10.0);
    quick.update_at(1.0, 10, 0.5);  // ends before the first interval; destroyed without finish()
  }
  CHECK(contents(file).empty());
  CHECK(ProgressDisplay::detect_mode(file) == ProgressDisplay::Mode::lines);
  std::fclose(file);
}
