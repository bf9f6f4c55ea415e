// The run file: SHA-256 vectors, round trip, resume, kill safety, error messages and the XDMF sidecar.
#include <fmt/format.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "support/run_file_edit.hpp"

namespace rf = debrislab::runfile;

namespace {

// A fresh directory for one test under the build tree.
std::filesystem::path scratch_dir(const std::string& test_name) {
  const std::filesystem::path dir =
      std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "run_file" / test_name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct SyntheticRun {
  rf::Header header;
  rf::Particles particles;
  rf::Facets facets;
};

// A small run set up in one line: n particles of two groups, f facets of two walls.
SyntheticRun synthetic_run(std::size_t particle_count, std::size_t facet_count) {
  SyntheticRun run;
  run.header.code_version = "test-1.2.3";
  run.header.scene_path = "scenes/synthetic.toml";
  run.header.scene_text = "[scene]\nname = \"synthetic\"  # 60° start angle\n";
  run.header.seed = 0xfedcba9876543210ULL;
  run.header.time_step = 2.5e-6;
  run.header.thread_count = 2;
  run.header.parameters = {{"valley_depth", 0.35}, {"start_angle_deg", 60.0}, {"outlet_x", -1.25}};
  run.header.labels = {{"gradation", "even"}, {"title", "Group 2 <60°> & co"}};
  run.header.input_files = rf::sha256_hex("4,0\n60,100\n") + "  /data/curve.csv\n";
  for (std::size_t i = 0; i < particle_count; ++i) {
    run.particles.radius.push_back(0.002 + 0.001 * static_cast<double>(i));
    run.particles.density.push_back(2650.0 + static_cast<double>(i));
    run.particles.group.push_back(static_cast<std::int32_t>(i % 2));
    run.particles.size_class.push_back(i % 3 == 0 ? -1 : static_cast<std::int32_t>(i % 3));
  }
  run.particles.group_names = {"bin", "column"};
  run.particles.size_class_lower_diameter = {0.004, 0.006, 0.01};
  run.particles.size_class_upper_diameter = {0.006, 0.01, 0.02};
  for (std::size_t f = 0; f < facet_count; ++f) {
    const double x = static_cast<double>(f);
    run.facets.vertices.push_back({{{x, 0.0, 0.0}, {x + 1.0, 0.0, 0.5}, {x, 1.0, -0.25}}});
    run.facets.group.push_back(static_cast<std::int32_t>(f % 2));
    run.facets.wall.push_back(static_cast<std::int32_t>(f / 2));
    run.facets.removal_time.push_back(f == 0 ? 0.0 : std::numeric_limits<double>::infinity());
  }
  run.facets.group_names = {"landslide", "valley"};
  return run;
}

// Frame k of a synthetic run: every value is exactly representable in float32, so comparisons are exact.
rf::Frame synthetic_frame(std::size_t particle_count, std::size_t k, double time) {
  rf::Frame frame;
  frame.time = time;
  for (std::size_t i = 0; i < particle_count; ++i) {
    const auto fk = static_cast<float>(k);
    const auto fi = static_cast<float>(i);
    frame.position.push_back({fk + 0.5f * fi, -fi, 0.25f * fk});
    frame.velocity.push_back({fi, fk, -1.0f});
    frame.angular_velocity.push_back({0.125f * fi, 2.0f, -fk});
  }
  return frame;
}

void require_same_frame(const rf::Frame& actual, const rf::Frame& expected) {
  REQUIRE(actual.time == expected.time);
  REQUIRE(actual.position == expected.position);
  REQUIRE(actual.velocity == expected.velocity);
  REQUIRE(actual.angular_velocity == expected.angular_velocity);
}

// Runs `action`, which must throw an exception of type E, and returns its message.
template <class E>
std::string error_message(const std::function<void()>& action) {
  try {
    action();
  } catch (const E& error) {
    return error.what();
  }
  FAIL("no exception of the expected type was thrown");
  return {};
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count_occurrences(const std::string& text, const std::string& needle) {
  std::size_t count = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++count;
  }
  return count;
}

int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("sha256_hex reproduces the FIPS 180-2 test vectors", "[run_file]") {
  // FIPS 180-2, appendix B.1 ("abc") and B.2 (two blocks), and the empty message.
  CHECK(rf::sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(rf::sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(rf::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // FIPS 180-2, appendix B.3: one million times 'a' (many whole blocks).
  CHECK(rf::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST_CASE("the record of a scene's input files: sha256sum's lines, compared by content alone", "[run_file]") {
  const auto dir = scratch_dir("inputs");
  const std::string a = (dir / "a.csv").string(), b = (dir / "b.stl").string();
  std::ofstream(a) << "abc";
  std::ofstream(b) << "";
  const std::string record = rf::input_file_lines({a, b});
  CHECK(record == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad  " + a +
                      "\ne3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855  " + b + "\n");
  CHECK(rf::input_file_lines({}).empty());
  // Read back line by line, digest and path, a path with spaces whole.
  const std::vector<rf::InputFile> parsed =
      rf::parse_input_file_lines(record + "0123  /a dir/with  spaces.stl\n");
  REQUIRE(parsed.size() == 3);
  CHECK(parsed[0].sha256 == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(parsed[0].path == a);
  CHECK(parsed[1].path == b);
  CHECK(parsed[2].sha256 == "0123");
  CHECK(parsed[2].path == "/a dir/with  spaces.stl");
  CHECK(rf::parse_input_file_lines("").empty());
  // The same contents elsewhere are the same inputs; other contents, another order or another count are not.
  std::filesystem::create_directories(dir / "moved");
  std::filesystem::copy_file(a, dir / "moved" / "a.csv");
  std::filesystem::copy_file(b, dir / "moved" / "b.stl");
  CHECK(rf::same_input_contents(record, rf::input_file_lines({(dir / "moved" / "a.csv").string(),
                                                              (dir / "moved" / "b.stl").string()})));
  CHECK_FALSE(rf::same_input_contents(record, rf::input_file_lines({b, a})));
  CHECK_FALSE(rf::same_input_contents(record, rf::input_file_lines({a})));
  std::ofstream(a) << "abd";
  CHECK_FALSE(rf::same_input_contents(record, rf::input_file_lines({a, b})));
  CHECK_THROWS_WITH(rf::input_file_lines({(dir / "missing.csv").string()}),
                    Catch::Contains("missing.csv: cannot read a file the scene reads"));
}

TEST_CASE("a run file round trip keeps header, constants, frames, series, events and checkpoint",
          "[run_file]") {
  const auto dir = scratch_dir("round_trip");
  const std::string path = (dir / "run.h5").string();
  SyntheticRun run = synthetic_run(5, 3);
  // Beyond the 64 KiB of an HDF5 object header message: the scene text must not be limited by it.
  for (int line = 0; line < 3000; ++line)
    run.header.scene_text += fmt::format("# padding line {:05d}\n", line);
  const std::vector<double> regular_times = {0.0, 0.1, 0.2, 0.30000000000000004};
  const std::vector<double> highspeed_times = {0.0, 1.0 / 179.0, 2.0 / 179.0};
  rf::Checkpoint checkpoint;
  checkpoint.time = 0.2;
  checkpoint.step = 80000;
  checkpoint.reals = {{"position", {1.0, -2.5, 1e-300, 3.141592653589793}}, {"empty", {}}};
  checkpoint.integers = {{"contact_pairs", {0, 1, -7, std::numeric_limits<std::int64_t>::max()}}};
  {
    rf::Writer writer(path, run.header, run.particles, run.facets);
    for (std::size_t k = 0; k < regular_times.size(); ++k) {
      writer.append_frame(rf::Stream::regular, synthetic_frame(5, k, regular_times[k]));
    }
    for (std::size_t k = 0; k < highspeed_times.size(); ++k) {
      writer.append_frame(rf::Stream::highspeed, synthetic_frame(5, 100 + k, highspeed_times[k]));
    }
    writer.append_series("energy", {"time", "kinetic", "potential"}, {"s", "J", "J"}, {0.0, 0.0, 12.5});
    writer.append_series("energy", {"time", "kinetic", "potential"}, {"s", "J", "J"}, {0.1, 1.25, 11.0});
    writer.set_event("release", 0.0);
    writer.set_event("front_at_outlet", 0.8);
    writer.set_event("front_at_outlet", 0.75);  // overwritten
    rf::Checkpoint older;
    older.time = 0.1;
    older.step = 40000;
    older.reals = {{"position", {9.0}}, {"stale", {1.0}}};
    writer.write_checkpoint(older);
    writer.write_checkpoint(checkpoint);
    writer.close();
  }
  REQUIRE_FALSE(std::filesystem::exists(path + ".partial"));

  const rf::Reader reader(path);
  const rf::Header& header = reader.header();
  CHECK(header.code_version == run.header.code_version);
  CHECK(header.scene_path == run.header.scene_path);
  CHECK(header.scene_text == run.header.scene_text);
  CHECK(header.scene_hash == rf::sha256_hex(run.header.scene_text));  // filled in by the writer
  CHECK(header.input_files == run.header.input_files);
  // A run file written before the inputs were recorded: none recorded, which is not "none read".
  {
    const std::string older = (dir / "older.h5").string();
    std::filesystem::copy_file(path, older);
    REQUIRE(debrislab::test::delete_root_attribute(older, "input_files"));
    CHECK_FALSE(rf::Reader(older).header().input_files.has_value());
  }
  CHECK(header.seed == run.header.seed);
  CHECK(header.time_step == run.header.time_step);
  CHECK(header.thread_count == run.header.thread_count);
  CHECK(header.parameters == run.header.parameters);
  CHECK(header.labels == run.header.labels);

  const rf::Particles& particles = reader.particles();
  CHECK(particles.radius == run.particles.radius);
  CHECK(particles.density == run.particles.density);
  CHECK(particles.group == run.particles.group);
  CHECK(particles.size_class == run.particles.size_class);
  CHECK(particles.group_names == run.particles.group_names);
  CHECK(particles.size_class_lower_diameter == run.particles.size_class_lower_diameter);
  CHECK(particles.size_class_upper_diameter == run.particles.size_class_upper_diameter);
  CHECK(reader.unknown_parameters().empty());
  const rf::Facets& facets = reader.facets();
  CHECK(facets.vertices == run.facets.vertices);
  CHECK(facets.group == run.facets.group);
  CHECK(facets.wall == run.facets.wall);
  CHECK(facets.removal_time == run.facets.removal_time);
  CHECK(facets.group_names == run.facets.group_names);

  REQUIRE(reader.frame_times(rf::Stream::regular) == regular_times);
  REQUIRE(reader.frame_times(rf::Stream::highspeed) == highspeed_times);
  for (std::size_t k = 0; k < regular_times.size(); ++k) {
    require_same_frame(reader.frame(rf::Stream::regular, k), synthetic_frame(5, k, regular_times[k]));
  }
  require_same_frame(reader.frame(rf::Stream::highspeed, 2), synthetic_frame(5, 102, highspeed_times[2]));
  // The frame of a time, within half a time step: the regular stream first, then the high-speed one; a time
  // with no frame is refused with the frames nearest to it.
  const auto at = [&](double time) { return reader.frame_index_at(time); };
  CHECK(at(0.3).stream == rf::Stream::regular);
  CHECK(at(0.3).index == 3);
  CHECK(at(0.2 + 1e-6).index == 2);
  CHECK(at(1.0 / 179.0).stream == rf::Stream::highspeed);
  CHECK(at(1.0 / 179.0).index == 1);
  CHECK(at(0.0).stream == rf::Stream::regular);
  CHECK_THAT(error_message<debrislab::InputError>([&] { at(0.16); }),
             Catch::Contains("no frame at t = 0.16 s") &&
                 Catch::Contains("regular frames at 0.1 and 0.2 s") &&
                 Catch::Contains("highspeed frame at 0.0111732 s"));
  CHECK_THROWS_AS(at(99.0), debrislab::InputError);
  CHECK(reader.last_frame_index().stream == rf::Stream::regular);
  CHECK(reader.last_frame_index().index == 3);

  CHECK(reader.series_names() == std::vector<std::string>{"energy"});
  CHECK(reader.series_columns("energy") == std::vector<std::string>{"time", "kinetic", "potential"});
  CHECK(reader.series_units("energy") == std::vector<std::string>{"s", "J", "J"});
  CHECK(reader.series("energy") == std::vector<std::vector<double>>{{0.0, 0.0, 12.5}, {0.1, 1.25, 11.0}});
  CHECK(reader.events() == std::map<std::string, double>{{"release", 0.0}, {"front_at_outlet", 0.75}});

  REQUIRE(reader.has_checkpoint());
  const rf::Checkpoint stored = reader.checkpoint();
  CHECK(stored.time == checkpoint.time);
  CHECK(stored.step == checkpoint.step);
  CHECK(stored.reals == checkpoint.reals);
  CHECK(stored.integers == checkpoint.integers);
}

TEST_CASE("every dataset and parameter of a run file carries its unit and meaning", "[run_file]") {
  const auto dir = scratch_dir("units");
  const std::string path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(3, 2);
  {
    rf::Writer writer(path, run.header, run.particles, run.facets);
    writer.append_frame(rf::Stream::regular, synthetic_frame(3, 0, 0.0));
  }
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(file >= 0);
  const auto text_attribute = [&](const char* object, const char* name) {
    if (H5Aexists_by_name(file, object, name, H5P_DEFAULT) <= 0) return std::string("(none)");
    const hid_t attribute = H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t type = H5Aget_type(attribute);
    std::string value(H5Tget_size(type), '\0');
    H5Aread(attribute, type, value.data());
    H5Tclose(type);
    H5Aclose(attribute);
    return std::string(value.c_str());
  };
  CHECK(text_attribute("/parameters/valley_depth", "unit") == "m");
  CHECK(text_attribute("/parameters/start_angle_deg", "unit") == "deg");
  CHECK_THAT(text_attribute("/parameters/outlet_x", "description"), Catch::Contains("outlet"));
  for (const char* dataset :
       {"/particles/radius", "/particles/density", "/particles/group", "/particles/size_class",
        "/particles/size_class_lower_diameter", "/particles/index", "/facets/vertices",
        "/facets/removal_time", "/frames/regular/time", "/frames/regular/position",
        "/frames/highspeed/angular_velocity"}) {
    INFO(dataset);
    CHECK(text_attribute(dataset, "unit") != "(none)");
    CHECK(text_attribute(dataset, "description").size() > 10);
  }
  CHECK(text_attribute("/particles/radius", "unit") == "m");
  CHECK(text_attribute("/frames/regular/velocity", "unit") == "m/s");
  CHECK(text_attribute("/frames/regular/angular_velocity", "unit") == "rad/s");
  H5Fclose(file);
}

TEST_CASE("a parameter without a meaning is refused when written and named when read", "[run_file]") {
  const auto dir = scratch_dir("unknown_parameter");
  SyntheticRun run = synthetic_run(2, 1);
  run.header.parameters["valey_depth"] = 0.32;
  const std::string refused = error_message<debrislab::RunError>(
      [&] { rf::Writer((dir / "refused.h5").string(), run.header, run.particles, run.facets); });
  CHECK_THAT(refused, Catch::Contains("parameter 'valey_depth' = 0.32 has no unit and description"));

  // A file written elsewhere with a parameter this version does not know: read, and the name reported.
  run.header.parameters.erase("valey_depth");
  const std::string path = (dir / "run.h5").string();
  rf::Writer(path, run.header, run.particles, run.facets).close();
  REQUIRE(debrislab::test::add_run_parameter(path, "valey_depth", 0.32));
  const rf::Reader reader(path);
  CHECK(reader.unknown_parameters() == std::vector<std::string>{"valey_depth"});
  CHECK(reader.header().parameters.at("valey_depth") == 0.32);
}

TEST_CASE("Writer rejects frames that do not fit the run", "[run_file]") {
  const auto dir = scratch_dir("bad_frames");
  const SyntheticRun run = synthetic_run(4, 1);
  rf::Writer writer((dir / "run.h5").string(), run.header, run.particles, run.facets);
  writer.append_frame(rf::Stream::regular, synthetic_frame(4, 0, 0.5));
  const std::string short_frame = error_message<debrislab::RunError>(
      [&] { writer.append_frame(rf::Stream::regular, synthetic_frame(3, 1, 0.6)); });
  CHECK_THAT(short_frame, Catch::Contains("run.h5") && Catch::Contains("has 3 position entries (expected 4"));
  const std::string backwards = error_message<debrislab::RunError>(
      [&] { writer.append_frame(rf::Stream::regular, synthetic_frame(4, 1, 0.5)); });
  CHECK_THAT(backwards, Catch::Contains("does not exceed the previous frame time 0.5 s"));
  const std::string no_time_column =
      error_message<debrislab::RunError>([&] { writer.append_series("energy", {"kinetic"}, {"J"}, {1.0}); });
  CHECK_THAT(no_time_column, Catch::Contains("\"time\" as its first column"));
  writer.close();
  CHECK(rf::Reader((dir / "run.h5").string()).frame_times(rf::Stream::regular) == std::vector<double>{0.5});
}

TEST_CASE("a wall's prescribed motion is stored, read back and gives its displacement at a time",
          "[run_file][moving-walls]") {
  const auto dir = scratch_dir("wall_motion");
  SyntheticRun run = synthetic_run(2, 4);  // walls 0 and 1, two facets each
  run.facets.wall_names = {"gate", "floor"};
  run.facets.wall_velocity = {{0.0, 0.5, 1.0}, {0.0, 0.0, 0.0}};
  run.facets.wall_motion_start = {0.25, 0.0};
  run.facets.wall_motion_end = {0.75, std::numeric_limits<double>::infinity()};
  const std::string path = (dir / "run.h5").string();
  rf::Writer(path, run.header, run.particles, run.facets).close();
  const rf::Facets facets = rf::Reader(path).facets();
  CHECK(facets.wall_velocity == run.facets.wall_velocity);
  CHECK(facets.wall_motion_start == run.facets.wall_motion_start);
  CHECK(facets.wall_motion_end == run.facets.wall_motion_end);
  using Shift = std::array<double, 3>;
  CHECK(facets.displacement(0, 0.1) == Shift{0.0, 0.0, 0.0});
  CHECK(facets.displacement(0, 0.5) == Shift{0.0, 0.125, 0.25});
  CHECK(facets.displacement(0, 2.0) == Shift{0.0, 0.25, 0.5});  // stopped at its end
  CHECK(facets.displacement(1, 2.0) == Shift{0.0, 0.0, 0.0});

  run.facets.wall_motion_end.pop_back();
  const std::string uneven = error_message<debrislab::RunError>(
      [&] { rf::Writer((dir / "uneven.h5").string(), run.header, run.particles, run.facets); });
  CHECK_THAT(uneven, Catch::Contains("wall motion arrays differ in length") &&
                         Catch::Contains("wall_motion_end 1") && Catch::Contains("each of the 2 walls"));
}

TEST_CASE("a run continued by another version records it in its label resumed_by, once a change",
          "[run_file]") {
  const auto dir = scratch_dir("resumed_by");
  const std::string path = (dir / "run.h5").string();
  SyntheticRun run = synthetic_run(3, 2);
  REQUIRE(run.header.code_version != rf::build_code_version());
  rf::Writer(path, run.header, run.particles, run.facets).close();
  const auto label = [&] {
    const auto labels = rf::Reader(path).header().labels;
    const auto found = labels.find(rf::resumed_by_label);
    return found == labels.end() ? std::string("(none)") : found->second;
  };
  CHECK(label() == "(none)");
  CHECK(rf::last_writer_version(rf::Reader(path).header()) == "test-1.2.3");
  // This build continues the run of "test-1.2.3" at 0.5 s, then again at 0.75 s: one entry, the change.
  rf::Writer::reopen(path, 0.5).close();
  const std::string entry = rf::build_code_version() + " at t = 0.5 s";
  CHECK(label() == entry);
  rf::Writer::reopen(path, 0.75).close();
  CHECK(label() == entry);
  CHECK(rf::last_writer_version(rf::Reader(path).header()) == rf::build_code_version());
  CHECK(rf::Reader(path).header().labels.at("gradation") == "even");
  // A later change of version adds an entry; the version that wrote last is the last entry's.
  rf::Header header = rf::Reader(path).header();
  header.labels[rf::resumed_by_label] = entry + "; 0123abcd at t = 1 s";
  CHECK(rf::last_writer_version(header) == "0123abcd");

  // A run started by this build and continued by it records nothing.
  const std::string same = (dir / "same.h5").string();
  run.header.code_version.clear();
  rf::Writer(same, run.header, run.particles, run.facets).close();
  rf::Writer::reopen(same, 0.5).close();
  CHECK(rf::Reader(same).header().labels.count(rf::resumed_by_label) == 0);
}

TEST_CASE("a parameter set after the header is written is read with it, and set again replaces it",
          "[run_file]") {
  const auto dir = scratch_dir("set_parameter");
  const std::string path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(3, 2);
  {
    rf::Writer writer(path, run.header, run.particles, run.facets);
    writer.set_parameter("settle_time_s", 0.25);
    writer.set_parameter("settle_time_s", 0.5);  // a resumed settling measures it again
    const std::string unknown =
        error_message<debrislab::RunError>([&] { writer.set_parameter("settle_colour", 1.0); });
    CHECK_THAT(unknown, Catch::Contains("'settle_colour' = 1") && Catch::Contains("run_parameters.hpp"));
    writer.close();
  }
  const rf::Reader reader(path);
  CHECK(reader.header().parameters.at("settle_time_s") == 0.5);
  for (const auto& [name, value] : run.header.parameters) CHECK(reader.header().parameters.at(name) == value);
  CHECK(reader.unknown_parameters().empty());
}

TEST_CASE("a lab run resumed before its release by another version says so in its label resumed_by",
          "[run_file]") {
  const auto dir = scratch_dir("resumed_before_release");
  const std::string path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(3, 2);
  rf::Writer(path, run.header, run.particles, run.facets).close();
  rf::Writer::reopen(path, -std::numeric_limits<double>::infinity()).close();
  const rf::Header header = rf::Reader(path).header();
  CHECK(header.labels.at(rf::resumed_by_label) == rf::build_code_version() + " before the release");
  CHECK(rf::last_writer_version(header) == rf::build_code_version());
}

TEST_CASE("Writer::reopen drops the frames, series rows and events after the resume time", "[run_file]") {
  const auto dir = scratch_dir("reopen");
  const std::string path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(6, 2);
  {
    rf::Writer writer(path, run.header, run.particles, run.facets);
    for (std::size_t k = 0; k < 10; ++k) {
      const double time = 0.1 * static_cast<double>(k + 1);
      writer.append_frame(rf::Stream::regular, synthetic_frame(6, k, time));
      writer.append_series("energy", {"time", "kinetic"}, {"s", "J"}, {time, 10.0 * time});
    }
    writer.append_frame(rf::Stream::highspeed, synthetic_frame(6, 50, 0.3));
    writer.append_frame(rf::Stream::highspeed, synthetic_frame(6, 51, 0.9));
    writer.set_event("release", 0.0);
    writer.set_event("front_at_outlet", 0.8);
    rf::Checkpoint checkpoint;
    checkpoint.time = 0.5;
    checkpoint.step = 5;
    checkpoint.reals = {{"state", {0.5}}};
    writer.write_checkpoint(checkpoint);
  }
  {
    rf::Writer writer = rf::Writer::reopen(path, 0.55);
    // Appending continues after the last kept frame; a time before it is still refused.
    CHECK_THROWS_AS(writer.append_frame(rf::Stream::regular, synthetic_frame(6, 99, 0.45)),
                    debrislab::RunError);
    for (std::size_t k = 5; k < 8; ++k) {
      writer.append_frame(rf::Stream::regular,
                          synthetic_frame(6, 1000 + k, 0.1 * static_cast<double>(k + 1)));
    }
    writer.append_series("energy", {"time", "kinetic"}, {"s", "J"}, {0.6, -1.0});
  }
  const rf::Reader reader(path);
  const std::vector<double> times = reader.frame_times(rf::Stream::regular);
  REQUIRE(times.size() == 8);
  for (std::size_t k = 0; k < 5; ++k)
    require_same_frame(reader.frame(rf::Stream::regular, k), synthetic_frame(6, k, times[k]));
  for (std::size_t k = 5; k < 8; ++k) {
    require_same_frame(reader.frame(rf::Stream::regular, k),
                       synthetic_frame(6, 1000 + k, 0.1 * static_cast<double>(k + 1)));
  }
  CHECK(reader.frame_times(rf::Stream::highspeed) == std::vector<double>{0.3});
  const auto energy = reader.series("energy");
  REQUIRE(energy.size() == 6);
  CHECK(energy[4] == std::vector<double>{0.5, 5.0});
  CHECK(energy[5] == std::vector<double>{0.6, -1.0});
  CHECK(reader.events() == std::map<std::string, double>{{"release", 0.0}});
  REQUIRE(reader.has_checkpoint());
  CHECK(reader.checkpoint().step == 5);
}

namespace {

constexpr std::size_t killed_particle_count = 300;
constexpr std::size_t killed_checkpoint_size = 4000;

double killed_frame_time(std::size_t k) {
  return 1e-3 * static_cast<double>(k + 1);
}

// The child of the kill test: appends frames, series rows, events and checkpoints until it is killed.
[[noreturn]] void write_until_killed(const std::string& path, int ready_fd, bool signal_ready) {
  try {
    const SyntheticRun run = synthetic_run(killed_particle_count, 4);
    rf::Writer writer(path, run.header, run.particles, run.facets);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    for (std::size_t k = 0; std::chrono::steady_clock::now() < give_up; ++k) {
      writer.append_frame(rf::Stream::regular,
                          synthetic_frame(killed_particle_count, k, killed_frame_time(k)));
      if (k % 3 == 0)
        writer.append_series("energy", {"time", "frame"}, {"s", "1"},
                             {killed_frame_time(k), static_cast<double>(k)});
      if (k % 5 == 0) writer.set_event(fmt::format("frame_{}", k % 20), killed_frame_time(k));
      if (k % 7 == 0) {
        rf::Checkpoint checkpoint;
        checkpoint.time = killed_frame_time(k);
        checkpoint.step = static_cast<std::int64_t>(k);
        checkpoint.reals["state"].assign(killed_checkpoint_size, static_cast<double>(k));
        checkpoint.integers["ids"].assign(killed_checkpoint_size / 2, static_cast<std::int64_t>(k));
        writer.write_checkpoint(checkpoint);
      }
      if (k == 0 && signal_ready) {
        const char byte = 1;
        if (write(ready_fd, &byte, 1) != 1) _exit(5);
      }
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "writer failed: %s\n", error.what());
    _exit(2);
  }
  _exit(4);  // not killed within the time limit
}

// Forks a writer, kills it with SIGKILL at a random moment and checks what it left.
void kill_and_check(const std::filesystem::path& dir, int trial, std::mt19937_64& random) {
  const std::string path = (dir / fmt::format("killed_{}.h5", trial)).string();
  // Every fourth trial kills during file creation, the others after the first committed frame.
  const bool wait_for_first_frame = trial % 4 != 3;
  int ready[2];
  REQUIRE(pipe(ready) == 0);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    close(ready[0]);
    write_until_killed(path, ready[1], wait_for_first_frame);
  }
  close(ready[1]);
  if (wait_for_first_frame) {
    char byte = 0;
    const bool ready_signalled = read(ready[0], &byte, 1) == 1;
    if (!ready_signalled) kill(child, SIGKILL);
    REQUIRE(ready_signalled);
  }
  close(ready[0]);
  const auto delay_us = static_cast<long>(random() % (wait_for_first_frame ? 80000 : 4000));
  std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
  REQUIRE(kill(child, SIGKILL) == 0);
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  INFO("trial " << trial << ", killed " << delay_us << " us after "
                << (wait_for_first_frame ? "the first frame" : "fork"));
  REQUIRE(WIFSIGNALED(status));
  REQUIRE(WTERMSIG(status) == SIGKILL);

  if (!std::filesystem::exists(path)) {
    // Killed while creating: only the partial file may exist, and the run file is reported missing.
    REQUIRE_FALSE(wait_for_first_frame);
    CHECK_THROWS_AS(rf::Reader(path), debrislab::InputError);
    return;
  }
  const rf::Reader reader(path);
  const std::vector<double> times = reader.frame_times(rf::Stream::regular);
  if (wait_for_first_frame) REQUIRE_FALSE(times.empty());
  for (std::size_t k = 0; k < times.size(); ++k) REQUIRE(times[k] == killed_frame_time(k));
  if (!times.empty()) {
    const std::size_t last = times.size() - 1;
    require_same_frame(reader.frame(rf::Stream::regular, last),
                       synthetic_frame(killed_particle_count, last, killed_frame_time(last)));
  }
  for (const auto& row : reader.series("energy")) {
    REQUIRE(row.size() == 2);
    REQUIRE(row[0] == killed_frame_time(static_cast<std::size_t>(row[1])));
  }
  if (reader.has_checkpoint()) {
    const rf::Checkpoint checkpoint = reader.checkpoint();
    const auto step = static_cast<double>(checkpoint.step);
    REQUIRE(checkpoint.time == killed_frame_time(static_cast<std::size_t>(checkpoint.step)));
    REQUIRE(checkpoint.reals.at("state") == std::vector<double>(killed_checkpoint_size, step));
    REQUIRE(checkpoint.integers.at("ids") ==
            std::vector<std::int64_t>(killed_checkpoint_size / 2, checkpoint.step));
  }
  const std::string dump_log = path + ".h5dump.txt";
  const int header_dump = run_shell(fmt::format("h5dump -H '{}' > '{}' 2>&1", path, dump_log));
  const int time_dump =
      run_shell(fmt::format("h5dump -d /frames/regular/time '{}' >> '{}' 2>&1", path, dump_log));
  if (header_dump != 0 || time_dump != 0) {
    // Kept for inspection: the trial directory is emptied before the next trial.
    const auto kept = dir.parent_path() / fmt::format("{}_failed_{}.h5", dir.filename().string(), trial);
    std::filesystem::copy_file(path, kept, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::copy_file(dump_log, kept.string() + ".h5dump.txt",
                               std::filesystem::copy_options::overwrite_existing);
  }
  CHECK(header_dump == 0);
  CHECK(time_dump == 0);
  // The sidecar can be written for a killed run too.
  const std::string xdmf = read_text_file(rf::write_xdmf(path));
  CHECK(count_occurrences(xdmf, "<Grid Name=\"regular_") == times.size());
}

void run_kill_trials(const std::string& name, int trials, std::uint64_t seed) {
  REQUIRE(run_shell("command -v h5dump > /dev/null 2>&1") == 0);  // hdf5-tools, see tools/install-deps.sh
  const auto dir = scratch_dir(name);
  std::mt19937_64 random(seed);
  for (int trial = 0; trial < trials; ++trial) {
    kill_and_check(dir, trial, random);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
}

}  // namespace

TEST_CASE("a run killed with SIGKILL leaves a file readable up to its last complete frame", "[run_file]") {
  run_kill_trials("kill", 8, 20261213);
}

// Many more kills, for measuring (not in the default run): test_sim "[.stress]".
TEST_CASE("kill safety under many kills", "[.stress][run_file]") {
  run_kill_trials("kill_stress", 300, 7);
}

TEST_CASE("opening a missing or foreign file throws InputError naming the path", "[run_file]") {
  const auto dir = scratch_dir("errors");
  const std::string missing = (dir / "missing.h5").string();
  CHECK_THAT(error_message<debrislab::InputError>([&] { rf::Reader reader(missing); }),
             Catch::Contains(missing) && Catch::Contains("no such file"));
  CHECK_THAT(error_message<debrislab::InputError>([&] { rf::Writer::reopen(missing, 1.0); }),
             Catch::Contains(missing) && Catch::Contains("no such file"));

  const std::string text_file = (dir / "notes.h5").string();
  std::ofstream(text_file) << "not an HDF5 file\n";
  CHECK_THAT(error_message<debrislab::InputError>([&] { rf::Reader reader(text_file); }),
             Catch::Contains(text_file) && Catch::Contains("not a debrislab run file (not an HDF5 file)"));

  const std::string foreign = (dir / "foreign.h5").string();
  H5Fclose(H5Fcreate(foreign.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
  CHECK_THAT(error_message<debrislab::InputError>([&] { rf::Reader reader(foreign); }),
             Catch::Contains(foreign + ": not a debrislab run file (no attribute format_version)"));

  const std::string future = (dir / "future.h5").string();
  {
    const hid_t file = H5Fcreate(future.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute =
        H5Acreate2(file, "format_version", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    const std::int64_t version = 99;
    H5Awrite(attribute, H5T_NATIVE_INT64, &version);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Fclose(file);
  }
  CHECK_THAT(error_message<debrislab::InputError>([&] { rf::Reader reader(future); }),
             Catch::Contains(future) && Catch::Contains("format_version 99 is not supported"));

  const std::string run_path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(3, 0);
  { rf::Writer writer(run_path, run.header, run.particles, run.facets); }
  const rf::Reader reader(run_path);
  CHECK_THAT(error_message<debrislab::InputError>([&] { reader.frame(rf::Stream::regular, 0); }),
             Catch::Contains("frame 0 of stream regular does not exist (the stream has 0 frames)"));
  CHECK_THAT(error_message<debrislab::InputError>([&] { reader.frame_index_at(1.0); }),
             Catch::Contains("the run file has no frames"));
  CHECK_THAT(error_message<debrislab::InputError>([&] { reader.series("energy"); }),
             Catch::Contains("no series \"energy\""));
  CHECK_FALSE(reader.has_checkpoint());
  CHECK_THROWS_AS(reader.checkpoint(), debrislab::InputError);
}

// Append time of a full-scale frame (44,000 particles, the paper's even gradation): test_sim "[.bench]".
TEST_CASE("frame append time at full scale (44000 particles)", "[.bench][run_file]") {
  const auto dir = scratch_dir("bench");
  constexpr std::size_t particle_count = 44000;
  constexpr std::size_t frames = 40;
  const SyntheticRun run = synthetic_run(particle_count, 10);
  // A settled bed: positions on a jittered grid with velocities near zero, as after filling.
  std::mt19937_64 random(1);
  std::uniform_real_distribution<float> jitter(-1e-3f, 1e-3f);
  rf::Frame frame = synthetic_frame(particle_count, 0, 0.0);
  for (std::size_t i = 0; i < particle_count; ++i) {
    frame.position[i] = {0.01f * static_cast<float>(i % 40) + jitter(random),
                         0.01f * static_cast<float>((i / 40) % 40) + jitter(random),
                         0.01f * static_cast<float>(i / 1600) + jitter(random)};
    frame.velocity[i] = {jitter(random), jitter(random), jitter(random)};
    frame.angular_velocity[i] = {jitter(random), jitter(random), jitter(random)};
  }
  const std::string path = (dir / "run.h5").string();
  rf::Writer writer(path, run.header, run.particles, run.facets);
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < frames; ++k) {
    frame.time = 0.01 * static_cast<double>(k);
    for (auto& position : frame.position) position[2] -= 1e-4f;
    writer.append_frame(rf::Stream::regular, frame);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  writer.close();
  const auto bytes = std::filesystem::file_size(path);
  const rf::Reader reader(path);
  const auto read_start = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < frames; k += 3) {
    CHECK(reader.frame(rf::Stream::regular, k).position.size() == particle_count);
  }
  const double read_ms =
      1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count() /
      static_cast<double>((frames + 2) / 3);
  WARN(fmt::format(
      "{} frames of {} particles: append {:.2f} ms a frame, read {:.2f} ms a frame; file {:.1f} MB "
      "({:.1f} MB of raw frame data)",
      frames, particle_count, 1e3 * seconds / frames, read_ms, static_cast<double>(bytes) / 1e6,
      static_cast<double>(frames * particle_count * 36) / 1e6));
  CHECK(reader.frame_times(rf::Stream::regular).size() == frames);
}

TEST_CASE("a new run replaces an earlier file of its name only at its first checkpoint",
          "[run_file][output]") {
  const auto dir = scratch_dir("replace");
  const std::string path = (dir / "run.h5").string();
  const SyntheticRun run = synthetic_run(3, 2);
  {
    rf::Writer earlier(path, run.header, run.particles, run.facets);
    for (std::size_t k = 0; k < 4; ++k)
      earlier.append_frame(rf::Stream::regular, synthetic_frame(3, k, 0.1 * k));
  }
  rf::Writer writer(path, run.header, run.particles, run.facets);
  writer.append_frame(rf::Stream::regular, synthetic_frame(3, 7, 0.0));
  // Not yet resumable: the earlier run is still there, whole.
  CHECK(rf::Reader(path).frame_times(rf::Stream::regular).size() == 4);
  CHECK(std::filesystem::exists(path + ".partial"));
  rf::Checkpoint checkpoint;
  checkpoint.time = 0.0;
  checkpoint.reals["x"] = {1.0};
  writer.write_checkpoint(checkpoint);
  CHECK(rf::Reader(path).frame_times(rf::Stream::regular).size() == 1);
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));
}

TEST_CASE("one writer per run file: a second lock on it is refused naming the holder", "[run_file][output]") {
  const auto dir = scratch_dir("lock");
  const std::string path = (dir / "run.h5").string();
  {
    const rf::WriteLock first(path);
    CHECK(std::filesystem::exists(path + ".lock"));
    try {
      const rf::WriteLock second(path);
      FAIL("a second lock on the run file was granted");
    } catch (const debrislab::InputError& e) {
      const std::string message = e.what();
      CHECK_THAT(message, Catch::Contains(path) && Catch::Contains("another run") &&
                              Catch::Contains(std::to_string(getpid())));
    }
  }
  // Released with the first: the lock file is gone, and the next run takes it.
  CHECK_FALSE(std::filesystem::exists(path + ".lock"));
  const rf::WriteLock again(path);
}
