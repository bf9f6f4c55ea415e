// debrislab lab and simulate on a lab scene, run as a user runs them: every stage into one folder, a run
// killed with SIGKILL that h5dump and the renderer still read and that --resume finishes bit for bit.
#include <catch2/catch.hpp>

#include <fmt/format.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "cli.hpp"
#include "debrislab/sim/run_file.hpp"
#include "support/run_file_edit.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using namespace debrislab;
using namespace debrislab::test;

namespace {

const std::string small_lab = DEBRISLAB_SOURCE_DIR "/tests/data/small_lab.toml";

}  // namespace

TEST_CASE("lab runs, renders and reports a scene into one folder, and keeps a complete run", "[cli][lab]") {
  const fs::path out = scratch_folder("lab");
  const Result first = run("--threads 1 lab '" + small_lab + "' -o '" + out.string() + "'");
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  CHECK(fs::is_regular_file(out / "runs" / "small_lab.h5"));
  CHECK(fs::is_regular_file(out / "runs" / "small_lab.xdmf"));
  for (const char* figure :
       {"frames/1-side_t0300ms.png", "frames/2-top_t0800ms.png", "frames/3-highspeed_t0500ms.png",
        "1-side_panel.png", "1-side_panel.txt", "2-top_panel.png", "3-highspeed_panel.png",
        "bin_before_release.png", "geometry.png", "deposit_side.png", "deposit_top.png",
        "highspeed/highspeed.apng.png", "highspeed/highspeed_00000.png", "deposit.gltf", "deposit.txt"}) {
    INFO(figure);
    CHECK(fs::is_regular_file(out / "figures" / "small_lab" / figure));
  }
  for (const char* file : {"index.html", "report.pdf", "metrics.json", "metrics.csv"}) {
    INFO(file);
    CHECK(fs::is_regular_file(out / "report" / file));
  }
  CHECK_THAT(first.output, Contains("event           front_at_outlet"));
  // The panels' captions say what and when, and the report shows them under the panels.
  CHECK_THAT(file_text((out / "figures" / "small_lab" / "1-side_panel.txt").string()),
             Contains("Side view along the valley at t = 0.3, 0.5, 0.8, 1.0, 1.5 and 2.0 s"));
  CHECK_THAT(file_text((out / "report" / "index.html").string()),
             Contains("Side view along the valley at t = 0.3"));
  CHECK_THAT(first.output, Contains("claims:"));
  // The deposit in 3-D: the report's viewer page beside its model and three.js, all in the folder.
  const std::string index_html = file_text((out / "report" / "index.html").string());
  CHECK_THAT(index_html, Contains("<figure class=\"model\"><iframe src=\"images/"));
  CHECK(fs::is_regular_file(out / "report" / "images" / "js" / "three.min.js"));

  // The plan outline `render --figure outlines` draws is the report's: its extents are the deposit length
  // (and width) the report states.
  const fs::path outlines = out / "outlines";
  REQUIRE(run("render '" + (out / "runs" / "small_lab.h5").string() + "' --figure outlines -o '" +
              outlines.string() + "'")
              .exit_code == 0);
  CHECK(fs::is_regular_file(outlines / "outlines.png"));
  CHECK(fs::is_regular_file(outlines / "outlines.svg"));
  // The contour map is the report's chart, its PNG at the resolution asked for, its SVG beside it.
  const fs::path contour = out / "contour";
  REQUIRE(run("render '" + (out / "runs" / "small_lab.h5").string() + "' --figure contour --dpi 192 -o '" +
              contour.string() + "'")
              .exit_code == 0);
  const std::string png = file_text((contour / "contour_map.png").string());
  REQUIRE(png.size() > 24);  // the width: the first field of the IHDR chunk, 4 bytes big-endian at offset 16
  CHECK(((static_cast<unsigned char>(png[16]) << 24) | (static_cast<unsigned char>(png[17]) << 16) |
         (static_cast<unsigned char>(png[18]) << 8) | static_cast<unsigned char>(png[19])) == 2000);
  CHECK(fs::is_regular_file(contour / "contour_map.svg"));
  CHECK_THAT(file_text((contour / "contour_map.txt").string()), Contains("contours every"));
  CHECK(run("render '" + (out / "runs" / "small_lab.h5").string() + "' --figure contour --dpi 5 -o '" +
            contour.string() + "'")
            .exit_code == 2);
  double min_x = HUGE_VAL, max_x = -HUGE_VAL, min_y = HUGE_VAL, max_y = -HUGE_VAL;
  std::size_t points = 0;
  {
    std::istringstream csv(file_text((outlines / "outlines.csv").string()));
    std::string line;
    std::getline(csv, line);
    CHECK(line == "run,x_m,y_m");
    while (std::getline(csv, line)) {
      const auto last = line.rfind(','), middle = line.rfind(',', last - 1);
      const double x = std::stod(line.substr(middle + 1, last - middle - 1)),
                   y = std::stod(line.substr(last + 1));
      min_x = std::min(min_x, x), max_x = std::max(max_x, x), min_y = std::min(min_y, y),
      max_y = std::max(max_y, y);
      ++points;
    }
  }
  REQUIRE(points > 10);
  std::map<std::string, double> stated;
  {
    std::istringstream csv(file_text((out / "report" / "metrics.csv").string()));
    std::string line;
    while (std::getline(csv, line)) {
      for (const char* id : {"deposit_length_m", "deposit_width_m"}) {
        if (line.find(std::string(",") + id + ",") != std::string::npos)
          stated[id] = std::stod(line.substr(line.rfind(',') + 1));
      }
    }
  }
  REQUIRE(stated.contains("deposit_length_m"));
  // report --json: where the report went and the claims' tally, one JSON object.
  const Result reported = run("report '" + (out / "runs" / "small_lab.h5").string() + "' -o '" +
                              (out / "json_report").string() + "' --json");
  REQUIRE(reported.exit_code == 0);
  const std::string object = reported.output.substr(reported.output.rfind("\n{") + 1);
  CHECK_THAT(object, Contains("\"runs\":1") && Contains("\"claims\":{") && Contains("report.pdf"));
  CHECK(reported.output.find("reading ") == std::string::npos);
  CHECK(max_x - min_x == Approx(stated.at("deposit_length_m")).margin(1e-9));
  if (stated.contains("deposit_width_m") && std::isfinite(stated.at("deposit_width_m")))
    CHECK(max_y - min_y == Approx(stated.at("deposit_width_m")).margin(1e-9));

  // Again: the run file is complete for the same scene and is kept, the figures and report are rebuilt. The
  // lab removes only the figures it made: a file a user put beside them stays.
  const auto written = fs::last_write_time(out / "runs" / "small_lab.h5");
  write_text((out / "figures" / "small_lab" / "notes.txt").string(), "mine");
  const Result second = run("--threads 1 lab '" + small_lab + "' -o '" + out.string() + "'");
  INFO(second.output);
  REQUIRE(second.exit_code == 0);
  CHECK_THAT(second.output, Contains("is complete for this scene: kept"));
  CHECK(fs::last_write_time(out / "runs" / "small_lab.h5") == written);
  CHECK(file_text((out / "figures" / "small_lab" / "notes.txt").string()) == "mine");
  CHECK(fs::is_regular_file(out / "figures" / "small_lab" / "geometry.png"));
  CHECK(file_text((out / "figures" / "small_lab" / ".debrislab-made").string()).find("notes.txt") ==
        std::string::npos);
}

TEST_CASE("lab refuses a scene whose name cannot name its run file and figures, and deletes nothing",
          "[cli][lab][output]") {
  const fs::path out = scratch_folder("dot_dot");
  fs::copy_file(small_lab, out / "...toml");
  fs::create_directories(out / "lab");
  write_text((out / "lab" / "keep.txt").string(), "mine");
  const Result result =
      run("lab '" + small_lab + "' '" + (out / "...toml").string() + "' -o '" + (out / "lab").string() + "'");
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("has the name '..'"));
  CHECK(file_text((out / "lab" / "keep.txt").string()) == "mine");
}

TEST_CASE("a lab run killed with SIGKILL is readable up to its last frame and resumes bit for bit",
          "[cli][lab]") {
  const fs::path out = scratch_folder("kill");
  const std::string whole = (out / "whole.h5").string();
  const std::string killed = (out / "killed.h5").string();
  const std::string log = (out / "killed.log").string();
  REQUIRE(run("--threads 1 simulate '" + small_lab + "' -o '" + whole + "'").exit_code == 0);

  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen(log.c_str(), "w", stderr);
    execl(DEBRISLAB_EXECUTABLE, DEBRISLAB_EXECUTABLE, "--threads", "1", "simulate", small_lab.c_str(), "-o",
          killed.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Once the fill has settled (its progress says so), let the flow go on for a while, then kill it mid-write.
  const auto flowing = [&log] {
    std::ifstream in(log);
    return std::string(std::istreambuf_iterator<char>(in), {}).find("flow from the release") !=
           std::string::npos;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!flowing() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  REQUIRE(kill(child, SIGKILL) == 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(fs::exists(killed));

  std::size_t frames_left = 0;
  double last_frame = 0.0;  // how far the run got depends on the machine's load
  {
    const runfile::Reader reader(killed);
    frames_left = reader.frame_times(runfile::Stream::regular).size();
    if (frames_left > 0) last_frame = reader.frame_times(runfile::Stream::regular).back();
    CHECK(frames_left >= 1);
    CHECK(reader.has_checkpoint());
    CHECK_FALSE(reader.events().contains("end"));
  }
  const Result dump = run_shell("h5dump -H '" + killed + "'");
  CHECK(dump.exit_code == 0);
  const Result render = run(fmt::format("render '{}' --size 320x180 --times {} -o '{}'", killed, last_frame,
                                        (out / "figures").string()));
  INFO(render.output);
  CHECK(render.exit_code == 0);
  // A time beyond its last frame is refused with the frames it has, not drawn from the last one.
  const Result beyond =
      run("render '" + killed + "' --size 320x180 --times 10 -o '" + (out / "figures").string() + "'");
  CHECK(beyond.exit_code == 2);
  CHECK_THAT(beyond.output, Contains("no frame at t = 10 s") && Contains("the last at"));

  const Result resumed = run("--threads 1 simulate --resume '" + killed + "'");
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  const runfile::Reader a(whole), b(killed);
  const auto times = a.frame_times(runfile::Stream::regular);
  REQUIRE(b.frame_times(runfile::Stream::regular) == times);
  REQUIRE(b.frame_times(runfile::Stream::highspeed) == a.frame_times(runfile::Stream::highspeed));
  CHECK(a.frame(runfile::Stream::regular, times.size() - 1).position ==
        b.frame(runfile::Stream::regular, times.size() - 1).position);
  CHECK(a.events().at("accumulation_complete") == b.events().at("accumulation_complete"));
  CHECK(a.events().at("front_at_outlet") == b.events().at("front_at_outlet"));
}

TEST_CASE("lab --jobs simulates scenes side by side in their own processes, with the run files of one job",
          "[cli][lab]") {
  const fs::path out = scratch_folder("jobs");
  // Two scenes: the test scene and the same with another seed.
  const std::string text = file_text(small_lab);
  const std::string a = (out / "a.toml").string(), b = (out / "b.toml").string();
  write_text(a, text);
  const std::size_t seed = text.find("seed = 5");
  REQUIRE(seed != std::string::npos);
  write_text(b, std::string(text).replace(seed, 8, "seed = 6"));

  const std::string lab = (out / "lab").string();
  const Result side_by_side = run("--threads 2 lab --jobs 2 '" + a + "' '" + b + "' -o '" + lab + "'");
  INFO(side_by_side.output);
  REQUIRE(side_by_side.exit_code == 0);
  CHECK_THAT(side_by_side.output, Contains("simulating 2 scenes, 2 at a time on 1 thread each"));
  for (const char* stem : {"a", "b"}) {
    INFO(stem);
    CHECK(fs::is_regular_file(out / "lab" / "runs" / (std::string(stem) + ".h5")));
    CHECK_THAT(file_text((out / "lab" / "runs" / (std::string(stem) + ".log")).string()),
               Contains("event           front_at_outlet"));
    CHECK(fs::is_regular_file(out / "lab" / "figures" / stem / "deposit_top.png"));
  }
  CHECK(fs::is_regular_file(out / "lab" / "report" / "report.pdf"));
  // Each child's summary is printed when it ends.
  const std::string finished = "finished        ";
  const std::size_t first = side_by_side.output.find(finished);
  REQUIRE(first != std::string::npos);
  CHECK(side_by_side.output.find(finished, first + 1) != std::string::npos);

  // The run file is the one simulate writes in this process on one thread.
  const std::string reference = (out / "reference.h5").string();
  REQUIRE(run("--threads 1 simulate '" + b + "' -o '" + reference + "'").exit_code == 0);
  const runfile::Reader expected(reference), actual((out / "lab" / "runs" / "b.h5").string());
  const auto times = expected.frame_times(runfile::Stream::regular);
  REQUIRE(actual.frame_times(runfile::Stream::regular) == times);
  CHECK(actual.frame(runfile::Stream::regular, times.size() - 1).position ==
        expected.frame(runfile::Stream::regular, times.size() - 1).position);
  CHECK(actual.events().at("accumulation_complete") == expected.events().at("accumulation_complete"));

  // Complete run files are kept: nothing is simulated again.
  const Result again = run("--threads 2 lab --jobs 2 '" + a + "' '" + b + "' -o '" + lab + "'");
  INFO(again.output);
  REQUIRE(again.exit_code == 0);
  CHECK_THAT(again.output, !Contains("simulating"));
  CHECK_THAT(again.output, Contains("is complete for this scene: kept"));
}

namespace {
// The small lab scene with seeds 5, 6 and 7 as OUT/s5.toml ... s7.toml; their paths, quoted for a shell.
std::string small_lab_seeds_5_to_7(const fs::path& out) {
  const std::string text = file_text(small_lab);
  const std::size_t seed = text.find("seed = 5");
  REQUIRE(seed != std::string::npos);
  std::string scenes;
  for (const char* s : {"5", "6", "7"}) {
    const std::string scene = (out / (std::string("s") + s + ".toml")).string();
    write_text(scene, std::string(text).replace(seed, 8, std::string("seed = ") + s));
    scenes += " '" + scene + "'";
  }
  return scenes;
}

// Runs `lab --jobs 2` of `scenes` (quoted paths, as small_lab_seeds_5_to_7 gives them) into `lab` for 0.3 s
// of flow, and applies the sed expression `edit` to `file` once s5 and s6 run (the third scene waits for one
// of them to end).
Result lab_editing_a_file_meanwhile(const std::string& scenes, const std::string& lab,
                                    const std::string& edit, const fs::path& file) {
  return run_shell(
      fmt::format("'{exe}' --threads 2 lab --jobs 2{scenes} -o '{lab}' --set lab.duration=0.3 & pid=$!; "
                  "until [ -f '{lab}/runs/s5.log' ] && [ -f '{lab}/runs/s6.log' ]; do sleep 0.01; done; "
                  "sed -i '{edit}' '{file}'; wait $pid",
                  fmt::arg("exe", DEBRISLAB_EXECUTABLE), fmt::arg("scenes", scenes), fmt::arg("lab", lab),
                  fmt::arg("edit", edit), fmt::arg("file", file.string())));
}
}  // namespace

TEST_CASE("lab --jobs runs every scene with its own program when a build replaces the file meanwhile",
          "[cli][lab]") {
  const fs::path out = scratch_folder("replaced");
  const fs::path program = out / "debrislab";
  fs::copy_file(DEBRISLAB_EXECUTABLE, program);
  const std::string scenes = small_lab_seeds_5_to_7(out);
  // Two scenes start at once, the third when one has ended: after the program's file was deleted, as a
  // rebuild does (the linker writes a new file under the old name).
  const std::string lab = (out / "lab").string();
  const Result result =
      run_shell("'" + program.string() + "' --threads 2 lab --jobs 2" + scenes + " -o '" + lab +
                "' --set lab.duration=0.3 & pid=$!; until [ \"$(readlink /proc/$pid/exe)\" = '" +
                program.string() + "' ]; do sleep 0.01; done; rm '" + program.string() + "'; wait $pid");
  INFO(result.output);
  CHECK_FALSE(fs::exists(program));
  REQUIRE(result.exit_code == 0);
  for (const char* stem : {"s5", "s6", "s7"}) {
    INFO(stem);
    const runfile::Reader reader((out / "lab" / "runs" / (std::string(stem) + ".h5")).string());
    CHECK(reader.events().contains("end"));
  }
}

TEST_CASE("lab --jobs runs the scene text it read at its start, and refuses a scene file changed since",
          "[cli][lab]") {
  const fs::path out = scratch_folder("edited");
  const std::string scenes = small_lab_seeds_5_to_7(out);
  // Two scenes start at once, the third when one has ended: s7.toml's seed is edited once the first two run.
  const std::string lab = (out / "lab").string();
  const Result result = lab_editing_a_file_meanwhile(scenes, lab, "s/seed = 7/seed = 8/", out / "s7.toml");
  INFO(result.output);
  CHECK(result.exit_code == 1);
  CHECK_THAT(file_text(lab + "/runs/s7.log"), Contains("s7.toml: the scene file, or a file it reads"));
  CHECK_FALSE(fs::exists(lab + "/runs/s7.h5"));
  for (const char* stem : {"s5", "s6"}) {
    INFO(stem);
    CHECK(runfile::Reader(lab + "/runs/" + stem + ".h5").events().contains("end"));
  }
}

TEST_CASE("a run file records the files its scene read, and a lab runs a scene again whose curve changed",
          "[cli][lab]") {
  const fs::path out = scratch_folder("curve");
  const std::string scene = (out / "scene.toml").string();
  fs::copy_file(small_lab, scene);
  fs::create_directories(out / "gradations");
  const fs::path curve = out / "gradations" / "coarse.csv";  // beside the scene: read before the shipped one
  fs::copy_file(DEBRISLAB_SOURCE_DIR "/scenes/gradations/coarse.csv", curve);
  const std::string curve_path = fs::absolute(curve).lexically_normal().string();
  const std::string lab =
      fmt::format("--threads 1 lab '{}' -o '{}' --set lab.duration=0.3", scene, (out / "lab").string());
  const std::string run_path = (out / "lab" / "runs" / "scene.h5").string();

  const Result first = run(lab);
  INFO(first.output);
  REQUIRE(first.exit_code == 0);
  // 0.3 s is too short for the debris to come to rest: the run and the report say so.
  CHECK_THAT(first.output, Contains("warning: " + run_path +
                                    ": the debris had not come to rest when the run "
                                    "reached its duration (t = 0.3 s)"));
  CHECK_THAT(first.output, Contains("had not come to rest when the run reached its end at t = 0.3 s"));
  // As sha256sum writes it: `sha256sum -c` checks the run's inputs.
  CHECK(runfile::Reader(run_path).header().input_files ==
        runfile::sha256_hex(file_text(curve.string())) + "  " + curve_path + "\n");
  CHECK_THAT(run(lab).output, Contains("is complete for this scene: kept"));

  // Another curve under the same name: the run file is not this scene's run any more.
  std::string text = file_text(curve.string());
  const std::size_t row = text.find("\n5,0.45\n");
  REQUIRE(row != std::string::npos);
  write_text(curve.string(), text.replace(row, 8, "\n5,0.55\n"));
  const Result again = run(lab);
  INFO(again.output);
  CHECK(again.exit_code == 0);
  CHECK_THAT(again.output, !Contains("kept"));
  CHECK(runfile::Reader(run_path).header().input_files ==
        runfile::sha256_hex(file_text(curve.string())) + "  " + curve_path + "\n");

  // A run file written before the inputs were recorded is judged by its scene text alone: kept.
  REQUIRE(delete_root_attribute(run_path, "input_files"));
  write_text(curve.string(), file_text(curve.string()) + "# edited\n");
  CHECK_THAT(run(lab).output, Contains("is complete for this scene: kept"));
}

TEST_CASE("lab --jobs refuses a scene whose gradation curve changed after the lab read it", "[cli][lab]") {
  const fs::path out = scratch_folder("curve_jobs");
  small_lab_seeds_5_to_7(out);
  // s7 reads a curve of its own, beside it; it is edited once s5 and s6 run.
  fs::create_directories(out / "seven" / "gradations");
  fs::rename(out / "s7.toml", out / "seven" / "s7.toml");
  const fs::path curve = out / "seven" / "gradations" / "coarse.csv";
  fs::copy_file(DEBRISLAB_SOURCE_DIR "/scenes/gradations/coarse.csv", curve);
  const std::string lab = (out / "lab").string();
  const std::string moved = " '" + (out / "s5.toml").string() + "' '" + (out / "s6.toml").string() + "' '" +
                            (out / "seven" / "s7.toml").string() + "'";
  const Result result = lab_editing_a_file_meanwhile(moved, lab, "s/^5,0.45$/5,0.55/", curve);
  INFO(result.output);
  CHECK(result.exit_code == 1);
  CHECK_THAT(file_text(lab + "/runs/s7.log"),
             Contains("s7.toml: the scene file, or a file it reads (" +
                      fs::absolute(curve).lexically_normal().string() + "), changed after the lab"));
  CHECK_FALSE(fs::exists(lab + "/runs/s7.h5"));
  for (const char* stem : {"s5", "s6"}) {
    INFO(stem);
    CHECK(runfile::Reader(lab + "/runs/" + stem + ".h5").events().contains("end"));
  }
}

TEST_CASE("lab refuses two scenes that would write one run file", "[cli][lab]") {
  const fs::path out = scratch_folder("same_stem");
  fs::create_directories(out / "x");
  fs::create_directories(out / "y");
  fs::copy_file(small_lab, out / "x" / "scene.toml");
  fs::copy_file(small_lab, out / "y" / "scene.toml");
  const Result result = run("lab --jobs 2 '" + (out / "x" / "scene.toml").string() + "' '" +
                            (out / "y" / "scene.toml").string() + "' -o '" + (out / "lab").string() + "'");
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("would both write") && Contains("give scene files different names"));
  CHECK_FALSE(fs::exists(out / "lab" / "runs" / "scene.h5"));
}

TEST_CASE("a scene that fails stops neither the others' runs nor their figures, and the lab writes no report",
          "[cli][lab]") {
  const fs::path out = scratch_folder("one_fails");
  const std::string good = (out / "good.toml").string(), bad = (out / "bad.toml").string();
  write_text(good, file_text(small_lab));
  // Settling may last one step: the fill cannot have settled, and the run fails at once.
  write_text(bad, file_text(small_lab) + "\n[lab.settle]\nmax_time = 1e-5\n");

  for (const std::string jobs : {"1", "2"}) {
    INFO("--jobs " << jobs);
    const fs::path lab = out / ("jobs" + jobs);
    // Figures an earlier lab made for the failing scene go (they would show another run), and with them the
    // folder it made.
    fs::create_directories(lab / "figures" / "bad");
    write_text((lab / "figures" / "bad" / "deposit_top.png").string(), "an earlier run's figure");
    write_text((lab / "figures" / "bad" / ".debrislab-made").string(), "deposit_top.png\n");
    // The failing scene first: the one after it still runs.
    const Result result =
        run("--threads 2 lab --jobs " + jobs + " '" + bad + "' '" + good + "' -o '" + lab.string() + "'");
    INFO(result.output);
    CHECK(result.exit_code == 1);
    CHECK_THAT(result.output,
               Contains("1 of 2 scenes failed") && Contains(bad) && Contains("no report was written"));
    CHECK(fs::is_regular_file(lab / "figures" / "good" / "deposit_top.png"));
    CHECK_FALSE(fs::exists(lab / "figures" / "bad"));
    CHECK_FALSE(fs::exists(lab / "report" / "index.html"));
    const runfile::Reader kept((lab / "runs" / "good.h5").string());
    CHECK(kept.events().contains("end"));
  }
  // Side by side, the failure's log holds the child's error.
  CHECK_THAT(file_text((out / "jobs2" / "runs" / "bad.log").string()), Contains("has not settled"));
}

TEST_CASE(
    "sweep runs every point of a sweep file, a bad point fails alone, the same with --jobs 2, and a rerun "
    "keeps the finished points",
    "[cli][sweep]") {
  const fs::path out = scratch_folder("sweep");
  const std::string sweep = (out / "study.toml").string();
  write_text(sweep,
             "[sweep]\ntitle = \"seeds and a bad friction\"\nscenes = [\"" + small_lab +
                 "\"]\n[sweep.axes]\n\"lab.friction.ball_ball\" = [0.4, -1.0]\n\"lab.seed\" = [1, 2]\n");
  const std::string serial = (out / "serial").string(), side_by_side = (out / "jobs2").string();
  const Result first = run("--threads 2 sweep '" + sweep + "' -o '" + serial + "'");
  const Result second = run("--threads 2 sweep '" + sweep + "' -o '" + side_by_side + "' --jobs 2");
  INFO(first.output << "\n" << second.output);
  CHECK(first.exit_code == 1);  // two points have a bad value
  CHECK(second.exit_code == 1);
  const std::string manifest = file_text(serial + "/sweep.csv");
  INFO(manifest);
  CHECK_THAT(manifest,
             Contains("point,scene,lab.friction.ball_ball,lab.seed,run_file,status,wall_time_s,message"));
  CHECK_THAT(manifest,
             Contains("small_lab_ball_ball-0.4_seed-1,") && Contains("small_lab_ball_ball-0.4_seed-2,"));
  CHECK_THAT(manifest, Contains("small_lab_ball_ball--1.0_seed-2,"));
  CHECK_THAT(manifest, Contains(",invalid,,\"--set lab.friction.ball_ball=-1.0"));
  for (const char* point : {"small_lab_ball_ball-0.4_seed-1", "small_lab_ball_ball-0.4_seed-2"}) {
    INFO(point);
    CHECK_THAT(manifest, Contains(std::string(point) + ".h5,complete,"));
    const runfile::Reader a(serial + "/runs/" + point + ".h5"), b(side_by_side + "/runs/" + point + ".h5");
    CHECK(a.checkpoint().reals.at("position") == b.checkpoint().reals.at("position"));
    CHECK_THAT(a.header().scene_text, Contains("--set lab.friction.ball_ball=0.4"));
  }
  CHECK(file_text(side_by_side + "/sweep.csv").size() > 0);
  // Over MPI ranks (a work queue: rank 0 hands the points to ranks 1 and 2): the same statuses and bits.
  REQUIRE(run_shell("command -v mpirun > /dev/null").exit_code == 0);  // openmpi-bin: tools/install-deps.sh
  const std::string over_ranks = (out / "mpi").string();
  const Result mpi = run_shell(
      fmt::format("mpirun {} --oversubscribe -np 3 '{}' --threads 1 sweep '{}' -o '{}'",
                  geteuid() == 0 ? "--allow-run-as-root" : "", DEBRISLAB_EXECUTABLE, sweep, over_ranks));
  INFO(mpi.output);
  CHECK(mpi.exit_code == 1);
  CHECK_THAT(mpi.output, Contains("over 2 ranks") && Contains("rank 1 ") && Contains("rank 2 "));
  const std::string mpi_manifest = file_text(over_ranks + "/sweep.csv");
  CHECK_THAT(mpi_manifest, Contains(",invalid,,\"--set lab.friction.ball_ball=-1.0"));
  for (const char* point : {"small_lab_ball_ball-0.4_seed-1", "small_lab_ball_ball-0.4_seed-2"}) {
    CHECK_THAT(mpi_manifest, Contains(std::string(point) + ".h5,complete,"));
    const runfile::Reader a(serial + "/runs/" + point + ".h5"), b(over_ranks + "/runs/" + point + ".h5");
    CHECK(a.checkpoint().reals.at("position") == b.checkpoint().reals.at("position"));
  }
  // The two seeds are one group of the report, pooled; results.csv has a row a complete point, a column a
  // metric.
  CHECK_THAT(file_text(serial + "/report/index.html"), Contains("2 seeds"));
  const std::string results = file_text(serial + "/results.csv");
  CHECK(results.rfind("point,run_file,lab.friction.ball_ball,lab.seed,seed,", 0) == 0);
  CHECK_THAT(results, Contains("centroid_x_m [m]") && Contains("\nsmall_lab_ball_ball-0.4_seed-2,") &&
                          !Contains("ball_ball--1.0"));
  // A chart of each charted metric against the swept friction (seeds pooled), in the report.
  CHECK(fs::is_regular_file(serial + "/figures/sweep-centroid_x_m-lab.friction.ball_ball.png"));
  CHECK(fs::is_regular_file(serial + "/figures/sweep-centroid_x_m-lab.friction.ball_ball.svg"));
  CHECK_THAT(file_text(serial + "/report/index.html"), Contains("sweep-centroid_x_m-lab.friction.ball_ball"));
  // Again: finished points are kept, nothing is simulated.
  const Result again = run("--threads 2 sweep '" + sweep + "' -o '" + serial + "'");
  CHECK_THAT(again.output, Contains("is complete for this scene: kept") && !Contains("settling the bin"));
}

TEST_CASE("a sweep stopped while a point runs resumes that point from its checkpoint", "[cli][sweep]") {
  const fs::path out = scratch_folder("sweep_stopped");
  const std::string sweep = (out / "study.toml").string();
  write_text(sweep, "[sweep]\nscenes = [\"" + small_lab + "\"]\n[sweep.axes]\n\"lab.seed\" = [4]\n");
  const std::string folder = (out / "study").string();
  const std::string run_path = folder + "/runs/small_lab_seed-4.h5";
  // Stopped once the point's run file is there (its first checkpoint), as a Ctrl-C would stop it.
  const Result stopped = run_shell(fmt::format(
      "'{exe}' --threads 1 sweep '{sweep}' -o '{out}' > '{out}.log' 2>&1 & pid=$!; "
      "for i in $(seq 1 600); do [ -f '{run}' ] && break; sleep 0.05; done; sleep 0.5; kill -INT $pid; "
      "wait $pid; echo \"exit $?\"",
      fmt::arg("exe", DEBRISLAB_EXECUTABLE), fmt::arg("sweep", sweep), fmt::arg("out", folder),
      fmt::arg("run", run_path)));
  INFO(stopped.output << file_text(folder + ".log"));
  REQUIRE_THAT(stopped.output, Contains("exit 130"));
  REQUIRE(runfile::Reader(run_path).has_checkpoint());
  // The manifest says so.
  CHECK_THAT(file_text(folder + "/sweep.csv"), Contains("small_lab_seed-4.h5,interrupted,"));
  const Result resumed = run("--threads 1 sweep '" + sweep + "' -o '" + folder + "'");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK_THAT(resumed.output, Contains("was interrupted: resuming from its checkpoint"));
  CHECK_THAT(file_text(folder + "/sweep.csv"), Contains("small_lab_seed-4.h5,complete,"));
  // The resumed point is the run of its scene without a stop.
  const std::string whole = (out / "whole.h5").string();
  REQUIRE(run("--threads 1 simulate '" + small_lab + "' --set lab.seed=4 -o '" + whole + "'").exit_code == 0);
  CHECK(runfile::Reader(run_path).checkpoint().reals.at("position") ==
        runfile::Reader(whole).checkpoint().reals.at("position"));
}

TEST_CASE("a sweep over MPI ranks stopped while a point runs says which to resume, and resumes them",
          "[cli][sweep]") {
  REQUIRE(run_shell("command -v mpirun > /dev/null").exit_code == 0);  // openmpi-bin: tools/install-deps.sh
  const fs::path out = scratch_folder("sweep_mpi_stopped");
  const std::string sweep = (out / "study.toml").string();
  write_text(sweep, "[sweep]\nscenes = [\"" + small_lab + "\"]\n[sweep.axes]\n\"lab.seed\" = [4, 5, 6]\n");
  const std::string folder = (out / "study").string();
  const std::string mpirun =
      fmt::format("mpirun {} --oversubscribe -np 2 '{}' --threads 1 sweep '{}' -o '{}'",
                  geteuid() == 0 ? "--allow-run-as-root" : "", DEBRISLAB_EXECUTABLE, sweep, folder);
  // Rank 1 runs the seeds in turn; once seed 5's run file is there, both ranks get SIGTERM, as a batch
  // system's stop sends it (the ranks are mpirun's children).
  const Result stopped = run_shell(fmt::format(
      "{mpirun} > '{out}.log' 2>&1 & pid=$!; "
      "for i in $(seq 1 600); do [ -f '{out}/runs/small_lab_seed-5.h5' ] && break; sleep 0.05; done; "
      "sleep 0.5; pkill -TERM -P $pid; wait $pid; echo \"exit $?\"",
      fmt::arg("mpirun", mpirun), fmt::arg("out", folder)));
  const std::string log = file_text(folder + ".log");
  INFO(stopped.output << log);
  REQUIRE_THAT(stopped.output, Contains("exit 143"));
  CHECK_THAT(log, Contains("stopped         sweep stopped by signal 15"));
  const std::string manifest = file_text(folder + "/sweep.csv");
  INFO(manifest);
  // The complete point with its wall time, the interrupted one to resume, the last not run.
  CHECK(std::regex_search(manifest, std::regex("small_lab_seed-4\\.h5,complete,[0-9]+\\.[0-9],")));
  CHECK_THAT(manifest,
             Contains("small_lab_seed-5.h5,interrupted,") && Contains("small_lab_seed-6.h5,not run,"));
  const Result resumed = run_shell(mpirun + " 2>&1");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK_THAT(resumed.output,
             Contains("small_lab_seed-4.h5 is complete for this scene: kept") &&
                 Contains("small_lab_seed-5.h5 was interrupted: resuming from its checkpoint"));
  for (const char* point : {"small_lab_seed-4", "small_lab_seed-5", "small_lab_seed-6"}) {
    CHECK_THAT(file_text(folder + "/sweep.csv"), Contains(std::string(point) + ".h5,complete,"));
  }
}
