// The debrislab executable, run as a user runs it: exit codes, --help and --version, check on every shipped
// scene, and malformed scenes that must give a clear message and exit code 2, never a crash.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <sstream>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "cli.hpp"
#include "debrislab/sim/run_file.hpp"
#include "support/run_file_edit.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using namespace debrislab::test;

namespace {

std::string write_scene(const fs::path& folder, const std::string& name, const std::string& text) {
  const fs::path path = folder / name;
  std::ofstream(path) << text;
  return path.string();
}

const std::string valid_scene = R"([simulation]
duration = 0.1
[groups]
particles = ["grain"]
facets = ["floor"]
[[particle]]
position = [0.0, 0.0, 0.02]
radius = 0.01
[[wall]]
type = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = [1.0, 1.0]
[[contact]]
between = ["grain", "floor"]
)";

}  // namespace

TEST_CASE("the version flag prints the version and the git revision", "[cli]") {
  const Result result = run("--version");
  CHECK(result.exit_code == 0);
  CHECK_THAT(result.output, Contains("debrislab 0."));
  CHECK_THAT(result.output, Contains("(git "));
}

TEST_CASE("the help flag works on the program and on every subcommand", "[cli]") {
  const Result top = run("--help");
  CHECK(top.exit_code == 0);
  for (const char* name : {"check", "simulate", "render", "report", "lab", "demo", "sweep", "export"}) {
    CHECK_THAT(top.output, Contains(name));
    const Result sub = run(std::string(name) + " --help");
    INFO(name << ":\n" << sub.output);
    CHECK(sub.exit_code == 0);
    CHECK_THAT(sub.output, Contains("Usage"));
  }
  CHECK_THAT(top.output, Contains("--threads"));
}

TEST_CASE("command-line mistakes exit with code 2", "[cli]") {
  CHECK(run("").exit_code == 2);            // no subcommand
  CHECK(run("frobnicate").exit_code == 2);  // unknown subcommand
  CHECK(run("check --no-such-option x.toml").exit_code == 2);
  CHECK(run("check").exit_code == 2);  // missing scene
  const Result threads = run("--threads -1 check x.toml");
  CHECK(threads.exit_code == 2);
  CHECK_THAT(threads.output, Contains("--threads"));
}

TEST_CASE("a misspelt option is named with the closest one the command has", "[cli]") {
  const auto simulate = run("simulate '" DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml' --forc");
  CHECK(simulate.exit_code == 2);
  CHECK_THAT(simulate.output, Catch::Contains("simulate: unknown option --forc: did you mean '--force'?"));
  const auto global = run("--quite check '" DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml'");
  CHECK(global.exit_code == 2);
  CHECK_THAT(global.output, Catch::Contains("unknown option --quite: did you mean '--quiet'?"));
  const auto far = run("report x.h5 -o y --colour");
  CHECK(far.exit_code == 2);
  CHECK_THAT(far.output,
             Catch::Contains("report: unknown option --colour") && !Catch::Contains("did you mean"));
}

TEST_CASE("check and simulate give their results as JSON objects with --json, and --quiet silences the rest",
          "[cli]") {
  // Lines of the output that are JSON objects (warnings about a busy machine may come on stderr beside them).
  const auto objects = [](const std::string& output) {
    std::vector<nlohmann::json> found;
    std::istringstream lines(output);
    std::string line;
    while (std::getline(lines, line)) {
      if (!line.empty() && line.front() == '{') found.push_back(nlohmann::json::parse(line));
    }
    return found;
  };
  const auto folder = debrislab::test::scratch_folder("cli_json");
  const std::string scene = DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml";
  const auto checked = run("check --json '" + scene + "' '" + (folder / "none.toml").string() + "'");
  CHECK(checked.exit_code == 2);
  const auto plans = objects(checked.output);
  REQUIRE(plans.size() == 2);
  CHECK(plans[0]["valid"] == true);
  CHECK(plans[0]["particles"] == 2.0);
  CHECK(plans[0]["time_step_s"] == 1e-5);
  CHECK(plans[1]["valid"] == false);
  CHECK(plans[1]["error"].get<std::string>().find("none.toml") != std::string::npos);

  const std::string out = (folder / "two.h5").string();
  const auto simulated = run("simulate '" + scene + "' -o '" + out + "' --json");
  REQUIRE(simulated.exit_code == 0);
  CHECK(simulated.output.find("simulated       ") == std::string::npos);  // no text summary
  const auto summary = objects(simulated.output);
  REQUIRE(summary.size() == 1);
  CHECK(summary[0]["run_file"] == out);
  CHECK(summary[0]["particles"] == 2);
  CHECK(summary[0]["steps"] == 1000);
  CHECK(summary[0]["events_s"]["end"].get<double>() == Approx(0.01));

  const auto quiet = run("--quiet simulate '" + scene + "' -o '" + out + "' --force");
  CHECK(quiet.exit_code == 0);
  CHECK(quiet.output.find("run file") == std::string::npos);
  CHECK(quiet.output.find("t = ") == std::string::npos);  // no progress either
  const auto loud = run("simulate '" + scene + "' -o '" + out + "' --force");
  CHECK(loud.output.find("run file        " + out) != std::string::npos);
}

TEST_CASE("export writes a run's last frame and walls, and refuses a format or a time it cannot give",
          "[cli][export]") {
  const auto folder = debrislab::test::scratch_folder("cli_export");
  const std::string run_file = (folder / "two.h5").string();
  REQUIRE(run("--quiet simulate '" DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml' -o '" + run_file + "'")
              .exit_code == 0);
  const std::string data = (folder / "two.data").string();
  const auto exported = run("export '" + run_file + "' --format lammps -o '" + data + "' --json");
  REQUIRE(exported.exit_code == 0);
  const auto summary = nlohmann::json::parse(exported.output.substr(exported.output.find('{')));
  CHECK(summary["particles"] == 2);
  CHECK(summary["time_s"].get<double>() == Approx(0.01));
  CHECK(summary["stream"] == "regular");
  CHECK_THAT(debrislab::test::file_text(data), Contains("2 atoms") && Contains("Velocities"));

  const auto format = run("export '" + run_file + "' --format xyz -o '" + data + "'");
  CHECK(format.exit_code == 2);
  CHECK_THAT(format.output, Contains("--format 'xyz': expected lammps"));
  const auto time = run("export '" + run_file + "' --time 0.00123 --format csv -o '" + data + "'");
  CHECK(time.exit_code == 2);
  CHECK_THAT(time.output, Contains("no frame at t = 0.00123 s") && Contains(run_file));
  const auto missing = run("export '" + (folder / "none.h5").string() + "' --format csv -o '" + data + "'");
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, Contains("none.h5"));
}

TEST_CASE("cmake --install gives a binary that finds its shipped scenes and gradation curves in its prefix",
          "[cli][install]") {
  const auto folder = debrislab::test::scratch_folder("install");
  const std::string prefix = (folder / "prefix").string();
  const auto installed = debrislab::test::run_shell(
      "'" DEBRISLAB_CMAKE_COMMAND "' --install '" DEBRISLAB_BINARY_DIR "' --prefix '" + prefix + "'");
  INFO(installed.output);
  REQUIRE(installed.exit_code == 0);
  const std::string binary = prefix + "/bin/debrislab";
  const std::string shared = prefix + "/share/debrislab/scenes";
  CHECK(std::filesystem::is_regular_file(shared + "/gradations/even.csv"));
  CHECK(std::filesystem::is_regular_file(shared + "/README.md"));
  CHECK(std::filesystem::is_regular_file(prefix + "/share/doc/debrislab/design.md"));
  CHECK(std::filesystem::is_regular_file(prefix + "/share/doc/debrislab/LICENSE"));
  // A lab scene away from any gradations/ folder: its curve comes from the prefix, not the source tree.
  const std::string scene = (folder / "group2.toml").string();
  std::filesystem::copy_file(shared + "/group2.toml", scene);
  const auto checked = debrislab::test::run_shell("'" + binary + "' check --json '" + scene + "'");
  INFO(checked.output);
  REQUIRE(checked.exit_code == 0);
  const auto plan = nlohmann::json::parse(checked.output.substr(checked.output.find('{')));
  CHECK(plan["gradation_curve"] == shared + "/gradations/even.csv");
  const auto demo = debrislab::test::run_shell("'" + binary + "' demo --help");
  CHECK_THAT(demo.output, Contains(shared + "/demo.toml"));
}

TEST_CASE("check prints a plan for every shipped scene", "[cli]") {
  int scenes = 0;
  for (const auto& entry : fs::directory_iterator(DEBRISLAB_SOURCE_DIR "/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    const Result result = run("--threads 1 check '" + entry.path().string() + "'");
    INFO(entry.path().string() << ":\n" << result.output);
    CHECK(result.exit_code == 0);
    CHECK_THAT(result.output, Contains("particles"));
    CHECK_THAT(result.output, Contains("critical step"));
    CHECK_THAT(result.output, Contains("time step"));
    CHECK_THAT(result.output, Contains("steps"));
    CHECK_THAT(result.output, Contains("run time"));
    ++scenes;
  }
  CHECK(scenes >= 11);
  const Result group = run("check '" DEBRISLAB_SOURCE_DIR "/scenes/group2.toml'");
  CHECK_THAT(group.output, Contains("about 44,000"));
  CHECK_THAT(group.output, Contains("r = 2 mm"));
}

TEST_CASE("check of a valid scene gives the plan's numbers", "[cli]") {
  const fs::path folder = scratch_folder("valid");
  const Result result = run("check '" + write_scene(folder, "one.toml", valid_scene + "\n") + "'");
  CHECK(result.exit_code == 0);
  CHECK_THAT(result.output, Contains("1 (grain 1)"));
  CHECK_THAT(result.output, Contains("1 wall, 2 facets in 1 facet group"));
  CHECK_THAT(result.output, Contains("set by the sphere r = 10 mm"));
}

TEST_CASE("malformed scenes exit with code 2 and say what is wrong", "[cli]") {
  const fs::path folder = scratch_folder("malformed");
  struct Case {
    const char* name;
    std::string text;
    const char* expected;
  };
  std::string wrong_type = valid_scene;
  wrong_type.replace(wrong_type.find("radius = 0.01"), 13, "radius = \"big\"");
  std::string out_of_range = valid_scene;
  out_of_range.replace(out_of_range.find("radius = 0.01"), 13, "radius = -0.01");
  std::string unknown_group = valid_scene;
  unknown_group.replace(unknown_group.find("type = \"plane\""), 14, "type = \"plane\"\ngroup = \"flor\"");
  std::string no_rule = valid_scene;
  no_rule.replace(no_rule.find("between = [\"grain\", \"floor\"]"), 28, "between = [\"grain\", \"grain\"]");
  const Case cases[] = {
      {"syntax.toml", "[simulation\nduration = 1\n", "syntax.toml:1: TOML syntax error"},
      {"unknown_key.toml", valid_scene + "frcition = 0.3\n",
       "unknown_key.toml:16: [[contact]] #1: unknown key 'frcition'"},
      {"wrong_type.toml", wrong_type, "wrong_type.toml:8: [[particle]] #1 key 'radius' = 'big'"},
      {"out_of_range.toml", out_of_range,
       "out_of_range.toml:8: [[particle]] #1 key 'radius' = -0.01: expected a positive length in metres"},
      {"empty.toml", "", "empty.toml:1: the scene file is empty"},
      {"unknown_group.toml", unknown_group, "key 'group' = 'flor'"},
      {"no_rule.toml", no_rule, "no [[contact]] rule for groups \"grain\" and \"floor\""},
      {"bad_stl.toml", valid_scene + "\n[[wall]]\ntype = \"stl\"\npath = \"absent.stl\"\n",
       "absent.stl: cannot open STL file"},
      {"big_step.toml", "[simulation]\nduration = 0.1\ntime_step = 0.01\n" + valid_scene.substr(28),
       "exceeds safety_factor"},
      {"lab.toml", "[lab]\ngradation = \"medium\"\n", "lab.toml:2: [lab] key 'gradation' = 'medium'"},
  };
  for (const Case& c : cases) {
    const std::string path = write_scene(folder, c.name, c.text);
    for (const char* command : {"check", "simulate"}) {
      const Result result = run(std::string(command) + " '" + path + "'");
      INFO(command << " " << c.name << ":\n" << result.output);
      CHECK(result.exit_code == 2);
      CHECK_THAT(result.output, Contains(c.expected));
    }
  }
}

TEST_CASE("a missing scene file exits with code 2 and names the file", "[cli]") {
  for (const char* command : {"check", "simulate", "lab"}) {
    const Result result = run(std::string(command) + " /no/such/scene.toml");
    INFO(command << ":\n" << result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, Contains("/no/such/scene.toml: cannot open scene file"));
  }
}

TEST_CASE("check reports every bad scene of a list, then exits with code 2", "[cli]") {
  const fs::path folder = scratch_folder("list");
  const std::string good = write_scene(folder, "good.toml", valid_scene);
  const std::string bad = write_scene(folder, "bad.toml", "[simulation]\n");
  const Result result = run("check '" + bad + "' '" + good + "' /no/such.toml");
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, Contains("bad.toml"));
  CHECK_THAT(result.output, Contains("/no/such.toml"));
  CHECK_THAT(result.output, Contains("critical step"));  // the good one's plan
  CHECK_THAT(result.output, Contains("2 of 3 scene files are invalid"));
}

TEST_CASE("simulate never replaces a file by accident", "[app][output]") {
  using debrislab::test::run;
  const auto folder = debrislab::test::scratch_folder("simulate_output");
  const std::string scene = (folder / "two.toml").string();
  std::filesystem::copy_file(DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml", scene);
  const std::string out = (folder / "run.h5").string();
  REQUIRE(run("simulate '" + scene + "' -o '" + out + "'").exit_code == 0);
  const auto before = std::filesystem::last_write_time(out);

  const auto again = run("simulate '" + scene + "' -o '" + out + "'");
  CHECK(again.exit_code == 2);
  CHECK_THAT(again.output, Catch::Contains("run.h5 exists: give another -o, or --force to replace it"));
  CHECK(std::filesystem::last_write_time(out) == before);
  CHECK(run("simulate '" + scene + "' -o '" + out + "' --force").exit_code == 0);

  const std::string scene_text = debrislab::test::file_text(scene);
  const auto onto_scene = run("simulate '" + scene + "' -o '" + scene + "' --force");
  CHECK(onto_scene.exit_code == 2);
  CHECK_THAT(onto_scene.output, Catch::Contains("is the scene file itself"));
  CHECK(debrislab::test::file_text(scene) == scene_text);

  const auto sidecar = run("simulate '" + scene + "' -o '" + (folder / "run.xdmf").string() + "'");
  CHECK(sidecar.exit_code == 2);
  CHECK_THAT(sidecar.output, Catch::Contains("not ending in .xdmf"));
  CHECK_FALSE(std::filesystem::exists(folder / "run.xdmf.partial"));

  const auto empty = run("simulate '" + scene + "' -o ''");
  CHECK(empty.exit_code == 2);
  CHECK_THAT(empty.output, Catch::Contains("-o is empty"));

  const auto device = run("simulate '" + scene + "' -o /dev/null --force");
  CHECK(device.exit_code == 2);
  CHECK_THAT(device.output, Catch::Contains("is not a regular file"));
  CHECK(std::filesystem::is_character_file("/dev/null"));
}

TEST_CASE("report refuses a generic run, and an incomplete lab run unless asked, and then marks it",
          "[app][report]") {
  using debrislab::test::run;
  const auto folder = debrislab::test::scratch_folder("report_incomplete");
  const std::string scene = (folder / "escape.toml").string();
  // A generic scene: one sphere flying out of a small domain, the run fails at about 0.05 s.
  debrislab::test::write_text(scene, R"([simulation]
duration = 0.5
output_interval = 0.01
time_step = 1.0e-4
gravity = [0.0, 0.0, 0.0]
[simulation.domain]
lower = [-1.0, -1.0, -1.0]
upper = [1.0, 1.0, 1.0]
[groups]
particles = ["grain"]
[[particle]]
position = [0.0, 0.0, 0.0]
velocity = [20.0, 0.0, 0.0]
radius = 0.01
)");
  const std::string generic = (folder / "escape.h5").string();
  REQUIRE(run("simulate '" + scene + "' -o '" + generic + "'").exit_code == 1);
  REQUIRE(std::filesystem::exists(generic));
  const auto not_lab = run("report '" + generic + "' -o '" + (folder / "generic").string() + "'");
  CHECK(not_lab.exit_code == 2);
  CHECK_THAT(not_lab.output,
             Catch::Contains("is a run of a generic scene") && Catch::Contains("escape.xdmf"));
  CHECK_FALSE(std::filesystem::exists(folder / "generic" / "index.html"));
  const auto lab_of_generic = run("lab '" + scene + "' -o '" + (folder / "lab").string() + "'");
  CHECK(lab_of_generic.exit_code == 2);
  CHECK_THAT(lab_of_generic.output, Catch::Contains("a generic scene, not a lab scene"));

  // A lab run stopped by SIGTERM in its flow (its progress says when the flow has begun): incomplete.
  const std::string out = (folder / "stopped.h5").string();
  const auto stopped = debrislab::test::run_shell(fmt::format(
      "'{exe}' --threads 1 simulate '{scene}' -o '{run}' > '{run}.log' 2>&1 & pid=$!; "
      "for i in $(seq 1 600); do grep -q 'flow from the release' '{run}.log' && break; sleep 0.05; done; "
      "sleep 0.5; kill -TERM $pid; "
      "wait $pid; echo \"exit $?\"",
      fmt::arg("exe", DEBRISLAB_EXECUTABLE),
      fmt::arg("scene", DEBRISLAB_SOURCE_DIR "/tests/data/small_lab.toml"), fmt::arg("run", out)));
  REQUIRE_THAT(stopped.output, Catch::Contains("exit 143"));
  const auto refused = run("report '" + out + "' -o '" + (folder / "refused").string() + "'");
  CHECK(refused.exit_code == 1);
  CHECK_THAT(refused.output,
             Catch::Contains("stopped.h5: the run stopped at t = ") && Catch::Contains("--allow-incomplete"));
  CHECK_FALSE(std::filesystem::exists(folder / "refused" / "index.html"));

  const auto marked =
      run("report '" + out + "' -o '" + (folder / "marked").string() + "' --allow-incomplete");
  CHECK(marked.exit_code == 0);
  const std::string html = debrislab::test::file_text((folder / "marked" / "index.html").string());
  CHECK_THAT(html, Catch::Contains("INCOMPLETE: the run stopped at t = ") &&
                       Catch::Contains("[INCOMPLETE RUN]") &&
                       Catch::Contains("INCOMPLETE RUNS are among these verdicts") &&
                       Catch::Contains("Deposit metrics [INCOMPLETE RUN: the run stopped at t = "));

  // A run file with a parameter this version does not know (a misspelt key written by hand): reported, and
  // the parameter named in a warning rather than silently ignored.
  const std::string edited = (folder / "edited.h5").string();
  std::filesystem::copy_file(out, edited);
  REQUIRE(debrislab::test::add_run_parameter(edited, "valey_depth", 0.32));
  const auto warned =
      run("report '" + edited + "' -o '" + (folder / "edited").string() + "' --allow-incomplete");
  CHECK(warned.exit_code == 0);
  CHECK_THAT(warned.output,
             Catch::Contains("edited.h5: parameter valey_depth is not known to this version") &&
                 Catch::Contains("is not used"));
}

TEST_CASE("a misspelt subcommand, --times nan and --resume with a scene are refused clearly", "[app][cli]") {
  using debrislab::test::run;
  const auto misspelt = run("simulat scenes/demo.toml");
  CHECK(misspelt.exit_code == 2);
  CHECK_THAT(misspelt.output, Catch::Contains("'simulat' is not a subcommand of debrislab") &&
                                  Catch::Contains("did you mean 'simulate'?"));
  const auto unknown = run("frobnicate");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.output,
             Catch::Contains("(they are check, simulate, render, report, lab, demo, sweep, export)"));
  CHECK_THAT(unknown.output, !Catch::Contains("did you mean"));

  const auto folder = debrislab::test::scratch_folder("cli_refusals");
  const std::string out = (folder / "two.h5").string();
  REQUIRE(run("simulate '" DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml' -o '" + out + "'").exit_code == 0);
  const auto nan_time = run("render '" + out + "' -o '" + (folder / "fig").string() + "' --times nan");
  CHECK(nan_time.exit_code == 2);
  CHECK_THAT(nan_time.output, Catch::Contains("--times nan: expected times in s, zero or more"));
  const auto resume =
      run("simulate '" DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml' --resume '" + out + "'");
  CHECK(resume.exit_code == 2);
  CHECK_THAT(resume.output,
             Catch::Contains("continues that run file as it is: expected no scene file, no -o and no --set"));
}

namespace {

/// The valid scene run for 100 s of simulated time (about 5 s of wall time), written into `folder`.
std::string write_long_scene(const fs::path& folder) {
  std::string scene = valid_scene;
  scene.replace(scene.find("duration = 0.1"), 14, "duration = 100\noutput_interval = 0.5");
  return write_scene(folder, "long.toml", scene);
}

/// Runs `scene_path` into `run_path` in the background and sends it `signal` ("TERM", "INT") once its run
/// file exists and it has run half a second more: "exit <code>" and the run's output.
Result run_and_signal(const std::string& scene_path, const std::string& run_path, const std::string& signal) {
  return run_shell(fmt::format(
      "'{}' --threads 1 simulate '{}' -o '{}' > '{}.log' 2>&1 & pid=$!; "
      "for i in $(seq 1 400); do [ -f '{}' ] && break; sleep 0.05; done; sleep 0.5; kill -{} $pid; "
      "wait $pid; echo \"exit $?\"; cat '{}.log'",
      DEBRISLAB_EXECUTABLE, scene_path, run_path, run_path, run_path, signal, run_path));
}

}  // namespace

TEST_CASE("SIGTERM and SIGINT end a run with a checkpoint and a sidecar, and it resumes to its end",
          "[app][signals]") {
  const fs::path folder = scratch_folder("signals");
  const std::string scene_path = write_long_scene(folder);
  for (const auto& [name, number] : {std::pair{"TERM", 15}, std::pair{"INT", 2}}) {
    const std::string run_path = (folder / (std::string(name) + ".h5")).string();
    const Result stopped = run_and_signal(scene_path, run_path, name);
    INFO(stopped.output);
    CHECK_THAT(stopped.output, Contains(fmt::format("exit {}", 128 + number)));
    CHECK_THAT(stopped.output, Contains(fmt::format("stopped by signal {} at t = ", number)) &&
                                   Contains("debrislab simulate --resume " + run_path));
    CHECK(fs::exists(folder / (std::string(name) + ".xdmf")));
    {
      const debrislab::runfile::Reader reader(run_path);
      CHECK(reader.has_checkpoint());
      CHECK(reader.checkpoint().time > 0.0);
      CHECK(reader.checkpoint().time < 100.0);
      CHECK(reader.events().count("failed") == 0);
      CHECK(reader.events().count("end") == 0);
    }
    const Result resumed = run("--threads 1 simulate --resume '" + run_path + "'");
    INFO(resumed.output);
    CHECK(resumed.exit_code == 0);
    const auto events = debrislab::runfile::Reader(run_path).events();
    CHECK(events.at("end") == Approx(100.0));
    // A finished run is not run again, and its file stays as it is.
    const Result again = run("--threads 1 simulate --resume '" + run_path + "'");
    CHECK(again.exit_code == 0);
    CHECK_THAT(again.output, Contains("nothing to resume"));
    CHECK(debrislab::runfile::Reader(run_path).events() == events);
  }
}

TEST_CASE("a run resumed by another version than the one that wrote it says so and records it",
          "[app][signals]") {
  const fs::path folder = scratch_folder("resumed_by");
  const std::string run_path = (folder / "run.h5").string();
  const Result stopped = run_and_signal(write_long_scene(folder), run_path, "TERM");
  INFO(stopped.output);
  REQUIRE_THAT(stopped.output, Contains("exit 143"));
  // As if an earlier version had started it.
  REQUIRE(debrislab::test::set_root_text_attribute(run_path, "code_version", "0123older"));
  const double resumed_at = debrislab::runfile::Reader(run_path).checkpoint().time;
  const Result resumed = run("--threads 1 simulate --resume '" + run_path + "'");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  const std::string build = debrislab::runfile::build_code_version();
  CHECK_THAT(resumed.output, Contains("warning: " + run_path +
                                      ": written so far by debrislab 0123older, "
                                      "resumed by " +
                                      build) &&
                                 Contains("label resumed_by"));
  const debrislab::runfile::Header header = debrislab::runfile::Reader(run_path).header();
  CHECK(header.code_version == "0123older");
  CHECK(header.labels.at("resumed_by") == fmt::format("{} at t = {:.6g} s", build, resumed_at));
}

TEST_CASE("a lab run stopped by SIGTERM while its fill settles resumes from there to the whole run's end",
          "[app][signals]") {
  const fs::path folder = scratch_folder("settling_signal");
  const std::string scene = DEBRISLAB_SOURCE_DIR "/tests/data/small_lab.toml";
  const std::string whole = (folder / "whole.h5").string(), stopped_path = (folder / "stopped.h5").string();
  REQUIRE(run("--threads 1 --quiet simulate '" + scene + "' -o '" + whole + "'").exit_code == 0);
  // Its file appears with the settling's first checkpoint; the settling takes about 2 s of wall time.
  const Result stopped = run_and_signal(scene, stopped_path, "TERM");
  INFO(stopped.output);
  CHECK_THAT(stopped.output, Contains("exit 143"));
  CHECK_THAT(stopped.output, Contains("stopped by signal 15 while the bin's fill settled") &&
                                 Contains("debrislab simulate --resume " + stopped_path));
  {
    const debrislab::runfile::Reader reader(stopped_path);
    CHECK(reader.has_checkpoint());
    CHECK(reader.frame_times(debrislab::runfile::Stream::regular).empty());
    CHECK(reader.events().empty());
  }
  // Nothing to draw or report yet: the message says how to go on.
  const Result report = run("report '" + stopped_path + "' -o '" + (folder / "report").string() + "'");
  CHECK(report.exit_code == 2);
  CHECK_THAT(report.output,
             Contains("stopped before its first frame") && Contains("--resume " + stopped_path));
  const Result resumed = run("--threads 1 simulate --resume '" + stopped_path + "'");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK_THAT(resumed.output, Contains("settling the bin's fill") && Contains("flow from the release"));
  const debrislab::runfile::Reader a(whole), b(stopped_path);
  const auto times = a.frame_times(debrislab::runfile::Stream::regular);
  REQUIRE(times == b.frame_times(debrislab::runfile::Stream::regular));
  CHECK(a.frame(debrislab::runfile::Stream::regular, times.size() - 1).position ==
        b.frame(debrislab::runfile::Stream::regular, times.size() - 1).position);
  CHECK(a.header().parameters.at("settle_time_s") == b.header().parameters.at("settle_time_s"));
}

TEST_CASE("a second simulate on a run file being written is refused, with or without --force",
          "[app][output]") {
  const fs::path folder = scratch_folder("two_writers");
  const std::string scene_path = write_long_scene(folder);
  const std::string run_path = (folder / "run.h5").string();
  // The first run in the background; the second while it writes; then the first is stopped.
  const Result both = run_shell(fmt::format(
      "'{exe}' --threads 1 simulate '{scene}' -o '{run}' > '{run}.log' 2>&1 & pid=$!; "
      "for i in $(seq 1 400); do [ -f '{run}' ] && break; sleep 0.05; done; "
      "'{exe}' --threads 1 simulate '{scene}' -o '{run}' --force 2>&1; echo \"second exit $?\"; "
      "kill -TERM $pid; wait $pid; echo \"first exit $?\"",
      fmt::arg("exe", DEBRISLAB_EXECUTABLE), fmt::arg("scene", scene_path), fmt::arg("run", run_path)));
  INFO(both.output);
  CHECK_THAT(both.output, Contains("second exit 2") && Contains("first exit 143"));
  CHECK_THAT(both.output, Contains(run_path + " is being written by another run (process "));
  // The first run's file is whole and resumable, and nobody's lock is left behind.
  const debrislab::runfile::Reader reader(run_path);
  CHECK(reader.has_checkpoint());
  CHECK_FALSE(fs::exists(run_path + ".lock"));
}

TEST_CASE("a full disk is named as such, and leaves no file that looks complete", "[app][output][root]") {
  if (geteuid() != 0) {
    WARN("skipped: mounting a small file system to fill needs root");
    return;
  }
  const fs::path disk = scratch_folder("full_disk");
  if (run_shell("mount -t tmpfs -o size=400k tmpfs '" + disk.string() + "'").exit_code != 0) {
    WARN("skipped: cannot mount a tmpfs here");
    return;
  }
  const std::string scene = DEBRISLAB_SOURCE_DIR "/scenes/box_settle.toml";
  const Result simulated =
      run("--threads 1 simulate '" + scene + "' -o '" + (disk / "box.h5").string() + "'");
  // A run big enough to render, made elsewhere, drawn into the full disk.
  const fs::path elsewhere = scratch_folder("full_disk_run");
  const std::string run_path = (elsewhere / "box.h5").string();
  const Result made = run("--threads 1 simulate '" + scene + "' -o '" + run_path + "'");
  const Result rendered = run("render '" + run_path + "' --size 1280x720 --times 0.3,0.5 -o '" +
                              (disk / "figures").string() + "'");
  std::vector<fs::path> partial;
  for (const auto& entry : fs::recursive_directory_iterator(disk)) {
    if (entry.path().extension() == ".partial") partial.push_back(entry.path());
  }
  run_shell("umount '" + disk.string() + "'");
  INFO(simulated.output);
  CHECK(simulated.exit_code == 1);
  CHECK_THAT(simulated.output, Contains("box.h5") && Contains("No space left on device"));
  REQUIRE(made.exit_code == 0);
  INFO(rendered.output);
  CHECK(rendered.exit_code == 1);
  CHECK_THAT(rendered.output, Contains("cannot write PNG image") && Contains("No space left on device"));
  CHECK(partial.empty());
}

TEST_CASE("an output folder that cannot be made is bad input, named, not an internal error",
          "[app][output]") {
  const fs::path folder = scratch_folder("no_folder");
  write_text((folder / "a_file").string(), "in the way");
  for (const std::string& command : {"simulate '" + write_scene(folder, "one.toml", valid_scene) + "' -o '" +
                                         (folder / "missing" / "run.h5").string() + "'",
                                     "render '" + (folder / "missing.h5").string() + "' -o '" +
                                         (folder / "a_file" / "figures").string() + "'"}) {
    const Result result = run(command);
    INFO(command << "\n" << result.output);
    CHECK(result.exit_code == 2);
    CHECK_THAT(result.output, !Contains("internal error"));
  }
  // A real run file drawn into a folder under a file.
  const std::string run_path = (folder / "one.h5").string();
  REQUIRE(run("simulate '" + (folder / "one.toml").string() + "' -o '" + run_path + "'").exit_code == 0);
  const Result render =
      run("render '" + run_path + "' -o '" + (folder / "a_file" / "figures").string() + "'");
  INFO(render.output);
  CHECK(render.exit_code == 2);
  CHECK_THAT(render.output,
             Contains("a_file/figures") && Contains("Not a directory") && !Contains("internal error"));
}

TEST_CASE(
    "an override (set on the command line) of a scene key is checked like the file, recorded, and runs as "
    "the edited scene",
    "[app][set]") {
  const fs::path folder = scratch_folder("set");
  const std::string scene = write_scene(folder, "one.toml", valid_scene);
  std::string edited_text = valid_scene;
  edited_text.replace(edited_text.find("radius = 0.01"), 13, "radius = 0.012");
  edited_text.replace(edited_text.find("duration = 0.1"), 14, "duration = 0.05");
  const std::string edited = write_scene(folder, "edited.toml", edited_text);
  const std::string overridden_run = (folder / "overridden.h5").string(),
                    edited_run = (folder / "edited.h5").string();
  const Result overridden = run("--threads 1 simulate '" + scene + "' -o '" + overridden_run +
                                "' --set particle.1.radius=0.012 --set simulation.duration=0.05");
  INFO(overridden.output);
  REQUIRE(overridden.exit_code == 0);
  REQUIRE(run("--threads 1 simulate '" + edited + "' -o '" + edited_run + "'").exit_code == 0);
  const debrislab::runfile::Reader a(overridden_run), b(edited_run);
  CHECK(a.particles().radius == b.particles().radius);
  REQUIRE(a.frame_times(debrislab::runfile::Stream::regular) ==
          b.frame_times(debrislab::runfile::Stream::regular));
  const auto last = a.frame_times(debrislab::runfile::Stream::regular).size() - 1;
  CHECK(a.frame(debrislab::runfile::Stream::regular, last).position ==
        b.frame(debrislab::runfile::Stream::regular, last).position);
  for (const char* state : {"position", "velocity", "angular_velocity"}) {
    CHECK(a.checkpoint().reals.at(state) == b.checkpoint().reals.at(state));
  }
  // The run file holds the scene as run, overrides named, so that it is reproducible from the file alone.
  CHECK_THAT(a.header().scene_text, Contains("--set particle.1.radius=0.012") && Contains("0.012"));
  const Result resumed = run("--threads 1 simulate --resume '" + overridden_run + "'");
  CHECK_THAT(resumed.output, Contains("nothing to resume"));

  // Bad overrides: exit 2 naming the override, the key and the value.
  for (const auto& [set, expected] :
       {std::pair{"simulation.duration=-1", "--set simulation.duration=-1"},
        std::pair{"simulation.duratoin=1", "unknown key 'duratoin'"}, std::pair{"simulation=3", "simulation"},
        std::pair{"particle.9.radius=0.1", "an array of 1 tables"},
        std::pair{"nokeyvalue", "expected KEY=VALUE"}}) {
    const Result bad = run("check '" + scene + "' --set " + set);
    INFO(set << "\n" << bad.output);
    CHECK(bad.exit_code == 2);
    CHECK_THAT(bad.output, Contains(expected));
  }
}
