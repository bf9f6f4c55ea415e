// The scene readers: generic DEM scenes, lab scenes, STL meshes and LAMMPS data files, and every class of
// bad input they must reject with a message naming the file, the line, the key and what was expected.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/lab.hpp"
#include "debrislab/sim/scene_file.hpp"

namespace fs = std::filesystem;
using namespace debrislab;
using namespace debrislab::sim;
using Catch::Matchers::Contains;

namespace {

/// A fresh folder per test case for the files a test writes.
fs::path scratch_folder(const std::string& name) {
  const fs::path folder =
      fs::temp_directory_path() / ("debrislab_test_scene_" + std::to_string(getpid())) / name;
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

void write_file(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The error message parse_scene gives for `text`, or "" if it parses.
std::string scene_error(const std::string& text, const std::string& path = "scenes/x.toml") {
  try {
    parse_scene(text, path);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

std::string lab_error(const std::string& text, const std::string& path = "scenes/lab.toml") {
  try {
    parse_lab_scene(text, path);
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

/// A valid two-group scene; tests append to it or replace parts of it.
const std::string base_scene = R"([simulation]
duration = 0.1

[groups]
particles = ["grain"]
facets = ["floor"]

[[particle]]
position = [0.0, 0.0, 0.02]
radius = 0.01

[[wall]]
type = "plane"
group = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = [1.0, 0.5]

[[contact]]
between = ["grain", "floor"]
)";

Vec3 triangle_normal(const Triangle& t) {
  return (t.b - t.a).cross(t.c - t.a);
}

double total_area(const std::vector<Triangle>& triangles) {
  double area = 0.0;
  for (const Triangle& t : triangles) area += 0.5 * triangle_normal(t).norm();
  return area;
}

/// A binary STL with the given triangles; its header starts with "solid", as many exporters write it.
std::string binary_stl(const std::vector<std::array<float, 9>>& triangles) {
  std::string bytes(80, ' ');
  std::memcpy(bytes.data(), "solid written by a binary exporter", 34);
  const auto count = static_cast<std::uint32_t>(triangles.size());
  bytes.append(reinterpret_cast<const char*>(&count), 4);
  for (const auto& corners : triangles) {
    const float normal[3] = {0.0f, 0.0f, 1.0f};
    bytes.append(reinterpret_cast<const char*>(normal), sizeof normal);
    bytes.append(reinterpret_cast<const char*>(corners.data()), 9 * sizeof(float));
    bytes.append(2, '\0');
  }
  return bytes;
}

}  // namespace

TEST_CASE("two-sphere scene parses with its values and the defaults", "[scene_file]") {
  const Scene scene = read_scene_file(DEBRISLAB_SOURCE_DIR "/scenes/two_spheres.toml");
  REQUIRE(scene.particles.size() == 2);
  CHECK(scene.particles[0].position.x() == Approx(-0.0125));
  CHECK(scene.particles[1].velocity.x() == Approx(-1.0));
  CHECK(scene.particles[0].radius == Approx(0.01));
  CHECK(scene.gravity.norm() == 0.0);
  CHECK(scene.time_step == Approx(1.0e-5));
  CHECK(scene.duration == Approx(0.01));
  REQUIRE(scene.contacts.size() == 1);
  CHECK(scene.contacts[0].params.dashpot_mode == DashpotMode::no_tension);
  CHECK(scene.contacts[0].params.normal_damping == Approx(0.4));
  CHECK_FALSE(scene.contacts[0].second_is_facet_group);
  CHECK(scene.walls.empty());
  CHECK(scene.source_text.find("head-on collision") != std::string::npos);
}

TEST_CASE("defaults of an almost empty scene are ContactParams' and Scene's", "[scene_file]") {
  const Scene scene = parse_scene(base_scene, "x.toml");
  const ContactParams defaults;
  REQUIRE(scene.contacts.size() == 1);
  CHECK(scene.contacts[0].second_is_facet_group);
  CHECK(scene.contacts[0].params.modulus == defaults.modulus);
  CHECK(scene.contacts[0].params.friction == defaults.friction);
  CHECK(scene.contacts[0].params.dashpot_mode == defaults.dashpot_mode);
  CHECK(scene.gravity.z() == Approx(-9.81));
  CHECK(scene.safety_factor == Approx(0.5));
  CHECK(scene.time_step == 0.0);
  CHECK(scene.particles[0].density == Approx(2650.0));
  CHECK_FALSE(scene.high_speed.has_value());
  CHECK(scene.walls[0].name == "wall1");
  CHECK(std::isinf(scene.walls[0].removal_time));
}

TEST_CASE("every shipped scene parses", "[scene_file]") {
  int generic = 0;
  int lab = 0;
  for (const auto& entry : fs::directory_iterator(DEBRISLAB_SOURCE_DIR "/scenes")) {
    if (entry.path().extension() != ".toml") continue;
    const std::string text = read_file(entry.path());
    INFO(entry.path().string());
    if (is_lab_scene(text)) {
      CHECK_NOTHROW(parse_lab_scene(text, entry.path().string()));
      ++lab;
    } else {
      CHECK_NOTHROW(read_scene_file(entry.path().string()));
      ++generic;
    }
  }
  CHECK(generic >= 4);
  CHECK(lab >= 7);  // group1..6 and demo
}

TEST_CASE("every TOML example of scenes/README.md parses", "[scene_file]") {
  const std::string readme = read_file(DEBRISLAB_SOURCE_DIR "/scenes/README.md");
  const std::regex block("```toml\n([\\s\\S]*?)```");
  int examples = 0;
  int two_sphere_examples = 0;
  for (auto it = std::sregex_iterator(readme.begin(), readme.end(), block); it != std::sregex_iterator();
       ++it) {
    const std::string text = (*it)[1].str();
    INFO("example " << examples + 1 << ":\n" << text);
    // Paths in the examples are relative to scenes/, like a scene file kept there.
    const std::string path = DEBRISLAB_SOURCE_DIR "/scenes/README.md";
    if (is_lab_scene(text)) {
      CHECK_NOTHROW(parse_lab_scene(text, path));
    } else {
      Scene scene;
      REQUIRE_NOTHROW(scene = parse_scene(text, path));
      if (scene.particles.size() == 2 && scene.walls.empty()) ++two_sphere_examples;
    }
    ++examples;
  }
  CHECK(examples >= 3);
  CHECK(two_sphere_examples >= 1);
}

TEST_CASE("bad input: TOML syntax error names the file and line", "[scene_file][bad_input]") {
  const std::string message = scene_error("[simulation]\nduration = 0.1\nradius = = 2\n");
  CHECK_THAT(message, Contains("scenes/x.toml:3:"));
  CHECK_THAT(message, Contains("TOML syntax error"));
}

TEST_CASE("bad input: unknown keys are errors at every level", "[scene_file][bad_input]") {
  SECTION("top level") {
    const std::string message = scene_error(base_scene + "\n[simulaton]\nduration = 1.0\n");
    CHECK_THAT(message, Contains("unknown key 'simulaton'"));
    CHECK_THAT(message, Contains("scenes/x.toml:22:"));
  }
  SECTION("in [[particle]]") {
    std::string text = base_scene;
    text.replace(text.find("radius = 0.01"), 13, "radius = 0.01\nradus = 0.02");
    const std::string message = scene_error(text);
    CHECK_THAT(message, Contains("scenes/x.toml:11: [[particle]] #1: unknown key 'radus' = 0.02"));
  }
  SECTION("in [simulation]") {
    const std::string message =
        scene_error("[simulation]\nduration = 0.1\ntimestep = 1e-5\n" + base_scene.substr(28));
    CHECK_THAT(message, Contains("scenes/x.toml:3: [simulation]: unknown key 'timestep'"));
  }
  SECTION("in [simulation.high_speed]") {
    const std::string message =
        scene_error(base_scene + "\n[simulation.high_speed]\nend = 0.05\nfps = 179\n");
    CHECK_THAT(message, Contains("[simulation.high_speed]: unknown key 'fps'"));
  }
  SECTION("in [[contact]]") {
    const std::string message = scene_error(base_scene + "friction_coefficient = 0.3\n");
    CHECK_THAT(message, Contains("[[contact]] #1: unknown key 'friction_coefficient'"));
  }
}

TEST_CASE("bad input: wrong type names the key, the value and the type", "[scene_file][bad_input]") {
  std::string text = base_scene;
  text.replace(text.find("radius = 0.01"), 13, "radius = \"big\"");
  const std::string message = scene_error(text);
  CHECK_THAT(message, Contains("scenes/x.toml:10: [[particle]] #1 key 'radius' = 'big': expected a positive "
                               "length in metres (got a string)"));
  CHECK_THAT(scene_error(base_scene + "dashpot_mode = 1.5\n"), Contains("key 'dashpot_mode' = 1.5"));
  std::string bad_vector = base_scene;
  bad_vector.replace(bad_vector.find("position = [0.0, 0.0, 0.02]"), 27, "position = [0.0, 0.02]");
  CHECK_THAT(scene_error(bad_vector),
             Contains("key 'position' = [ 0.0, 0.02 ]: expected a position [x, y, z]"));
}

TEST_CASE("bad input: out-of-range values", "[scene_file][bad_input]") {
  SECTION("the message of the documentation example, verbatim") {
    // Particle #3's radius is on line 12.
    const std::string text = R"([simulation]
duration = 0.1
[groups]
particles = ["grain"]
[[particle]]
position = [0.0, 0.0, 0.0]
radius = 0.01
[[particle]]
position = [0.1, 0.0, 0.0]
radius = 0.01
[[particle]]
radius = -0.01
position = [0.2, 0.0, 0.0]
[[contact]]
between = ["grain", "grain"]
)";
    CHECK(scene_error(text) ==
          "scenes/x.toml:12: [[particle]] #3 key 'radius' = -0.01: expected a positive length in metres");
  }
  SECTION("damping ratio") {
    CHECK_THAT(scene_error(base_scene + "normal_damping = 1.2\n"),
               Contains("key 'normal_damping' = 1.2: expected a critical damping ratio in [0, 1)"));
  }
  SECTION("dashpot mode") {
    CHECK_THAT(scene_error(base_scene + "dashpot_mode = 4\n"),
               Contains("key 'dashpot_mode' = 4: expected a dashpot mode 0..3"));
  }
  SECTION("negative duration") {
    std::string text = base_scene;
    text.replace(text.find("duration = 0.1"), 14, "duration = -1.0");
    CHECK_THAT(scene_error(text),
               Contains("scenes/x.toml:2: [simulation] key 'duration' = -1.0: expected a positive time"));
  }
  SECTION("high-speed window ending before it starts") {
    CHECK_THAT(scene_error(base_scene + "\n[simulation.high_speed]\nstart = 0.5\nend = 0.2\n"),
               Contains("key 'end' = 0.2: expected an end time after 'start' = 0.5 s"));
  }
  SECTION("zero normal of a plane") {
    std::string text = base_scene;
    text.replace(text.find("normal = [0.0, 0.0, 1.0]"), 24, "normal = [0.0, 0.0, 0.0]");
    CHECK_THAT(scene_error(text), Contains("[[wall]] #1 key 'normal'"));
  }
  SECTION("particle outside the domain") {
    CHECK_THAT(scene_error(base_scene + "\n[simulation.domain]\nlower = [-1, -1, 0.5]\nupper = [1, 1, 1]\n"),
               Contains("lies outside [simulation.domain]"));
  }
}

TEST_CASE("bad input: missing file, empty file, directory", "[scene_file][bad_input]") {
  const fs::path folder = scratch_folder("missing");
  const std::string missing = (folder / "nope.toml").string();
  CHECK_THROWS_WITH(read_scene_file(missing), Contains(missing + ": cannot open scene file: No such file"));
  write_file(folder / "empty.toml", "  \n\n");
  CHECK_THROWS_WITH(read_scene_file((folder / "empty.toml").string()),
                    Contains("empty.toml:1: the scene file is empty"));
  CHECK_THROWS_WITH(read_scene_file(folder.string()), Contains("it is a directory"));
  CHECK_THROWS_AS(read_scene_file(missing), InputError);
}

TEST_CASE("bad input: unknown group names", "[scene_file][bad_input]") {
  std::string text = base_scene;
  text.replace(text.find("group = \"floor\""), 15, "group = \"flor\"");
  CHECK_THAT(scene_error(text),
             Contains("scenes/x.toml:14: [[wall]] #1 key 'group' = 'flor': expected one of the "
                      "facet groups declared in [groups] facets = [\"floor\"]"));
  std::string contact = base_scene;
  contact.replace(contact.find("between = [\"grain\", \"floor\"]"), 28, "between = [\"grain\", \"ground\"]");
  CHECK_THAT(scene_error(contact), Contains("group \"ground\" is not declared in [groups]"));
  // With two particle groups, a particle must say which.
  std::string two_groups = base_scene;
  two_groups.replace(two_groups.find("particles = [\"grain\"]"), 21, "particles = [\"grain\", \"boulder\"]");
  CHECK_THAT(scene_error(two_groups), Contains("[[particle]] #1: missing key 'group'"));
  std::string twice = base_scene;
  twice.replace(twice.find("facets = [\"floor\"]"), 18, "facets = [\"grain\"]");
  CHECK_THAT(scene_error(twice), Contains("group name \"grain\" is declared twice"));
}

TEST_CASE("bad input: a pair of groups that can touch needs a contact rule", "[scene_file][bad_input]") {
  std::string text = base_scene;
  text.replace(text.find("between = [\"grain\", \"floor\"]"), 28, "between = [\"grain\", \"grain\"]");
  // One grain cannot touch itself, but it can touch the floor.
  CHECK_THAT(scene_error(text),
             Contains("scenes/x.toml:4: [groups]: no [[contact]] rule for groups \"grain\" and "
                      "\"floor\", which can touch: add a [[contact]] with between = "
                      "[\"grain\", \"floor\"]"));
  // Two grains need a grain-grain rule.
  const std::string second = base_scene + "\n[[particle]]\nposition = [0.1, 0.0, 0.02]\nradius = 0.01\n";
  CHECK_THAT(scene_error(second), Contains("no [[contact]] rule for groups \"grain\" and \"grain\""));
  // A rule given twice (in either order) is an error too.
  CHECK_THAT(scene_error(base_scene + "\n[[contact]]\nbetween = [\"floor\", \"grain\"]\n"),
             Contains("a second rule for the pair \"grain\" and \"floor\": the first is at line 19"));
  // Names with a hyphen: the rules a / b-c and a-b / c are two pairs, not one "a-b-c".
  std::string hyphens = base_scene;
  hyphens.replace(hyphens.find("particles = [\"grain\"]"), 21, "particles = [\"a\", \"a-b\"]");
  hyphens.replace(hyphens.find("facets = [\"floor\"]"), 18, "facets = [\"b-c\", \"c\"]");
  hyphens.replace(hyphens.find("between = [\"grain\", \"floor\"]"), 28, "between = [\"a\", \"b-c\"]");
  hyphens.replace(hyphens.find("group = \"floor\""), 15, "group = \"b-c\"");
  hyphens.replace(hyphens.find("radius = 0.01"), 13, "radius = 0.01\ngroup = \"a\"");
  CHECK(scene_error(hyphens + "\n[[contact]]\nbetween = [\"a-b\", \"c\"]\n").empty());
  CHECK_THAT(scene_error(base_scene + "\n[[contact]]\nbetween = [\"floor\", \"floor\"]\n"),
             Contains("facets do not touch each other"));
}

TEST_CASE("the pairs of groups that can touch and have no rule", "[scene_file]") {
  Scene scene;
  scene.source_path = "built.toml";
  scene.particle_groups = {"sand", "rock", "empty"};
  scene.facet_groups = {"bed", "unused"};
  for (const int group : {0, 1, 1}) {
    ParticleSpec p;
    p.position = Vec3(0.1 * static_cast<double>(scene.particles.size()), 0.0, 0.05);
    p.radius = 0.01;
    p.group = group;
    scene.particles.push_back(p);
  }
  WallSpec bed;
  bed.facet_group = 0;
  bed.triangles.push_back({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)});
  scene.walls.push_back(bed);
  WallSpec bare;  // a wall without triangles touches nothing
  bare.facet_group = 1;
  scene.walls.push_back(bare);
  const auto pairs = [&] {
    std::vector<std::tuple<int, int, bool>> out;
    for (const GroupPair& p : uncovered_group_pairs(scene)) {
      out.emplace_back(p.first_group, p.second_group, p.second_is_facet_group);
    }
    return out;
  };
  // One sand sphere cannot touch itself; two rocks can; "empty" has no members.
  using Pairs = std::vector<std::tuple<int, int, bool>>;
  CHECK(pairs() == Pairs{{0, 1, false}, {0, 0, true}, {1, 1, false}, {1, 0, true}});
  scene.contacts.push_back({1, 0, false, {}});  // ball-ball rules count in either order
  scene.contacts.push_back({0, 0, true, {}});
  CHECK(pairs() == Pairs{{1, 1, false}, {1, 0, true}});
  CHECK_THROWS_WITH(Engine(scene),
                    "built.toml: no [[contact]] rule between particle groups 'rock' and 'rock': add one");
  scene.contacts.push_back({1, 1, false, {}});
  CHECK_THROWS_WITH(
      Engine(scene),
      "built.toml: no [[contact]] rule between particle group 'rock' and facet group 'bed': add one");
  scene.contacts.push_back({1, 0, true, {}});
  CHECK(pairs().empty());
}

TEST_CASE("walls: plane, triangle and box geometry", "[scene_file]") {
  SECTION("a plane is a rectangle of two triangles facing its normal, first side along X for a floor") {
    const Scene scene = parse_scene(base_scene, "x.toml");
    const auto& triangles = scene.walls[0].triangles;
    REQUIRE(triangles.size() == 2);
    CHECK(total_area(triangles) == Approx(0.5).epsilon(1e-12));
    double max_x = 0.0;
    double max_y = 0.0;
    for (const Triangle& t : triangles) {
      CHECK(triangle_normal(t).normalized().z() == Approx(1.0));
      for (const Vec3* corner : {&t.a, &t.b, &t.c}) {
        max_x = std::max(max_x, corner->x());
        max_y = std::max(max_y, corner->y());
      }
    }
    CHECK(max_x == Approx(0.5));
    CHECK(max_y == Approx(0.25));
  }
  SECTION("an incline tilted about Y has its first side down the slope") {
    std::string text = base_scene;
    text.replace(text.find("normal = [0.0, 0.0, 1.0]"), 24, "normal = [0.6427876, 0.0, 0.7660444]");
    text.replace(text.find("position = [0.0, 0.0, 0.02]"), 27, "position = [0.0, 0.0, 0.5]");
    const Scene scene = parse_scene(text, "x.toml");
    double max_y = 0.0;
    for (const Triangle& t : scene.walls[0].triangles) max_y = std::max({max_y, t.a.y(), t.b.y(), t.c.y()});
    CHECK(max_y == Approx(0.25));
  }
  SECTION("a box has 12 triangles facing inwards; open faces are left out") {
    const std::string text =
        base_scene + "\n[[wall]]\ntype = \"box\"\nlower = [-0.1, -0.2, 0.0]\nupper = [0.1, 0.2, 0.3]\n";
    const Scene scene = parse_scene(text, "x.toml");
    const auto& box = scene.walls[1].triangles;
    REQUIRE(box.size() == 12);
    CHECK(total_area(box) == Approx(2 * (0.2 * 0.4 + 0.2 * 0.3 + 0.4 * 0.3)).epsilon(1e-12));
    const Vec3 centre(0.0, 0.0, 0.15);
    for (const Triangle& t : box) {
      const Vec3 to_centre = centre - (t.a + t.b + t.c) / 3.0;
      CHECK(triangle_normal(t).dot(to_centre) > 0.0);
    }
    const Scene open = parse_scene(text + "open = [\"+z\", \"-x\"]\n", "x.toml");
    CHECK(open.walls[1].triangles.size() == 8);
    CHECK_THAT(scene_error(text + "open = [\"top\"]\n"), Contains("key 'open' = [ 'top' ]"));
  }
  SECTION("a triangle wall and a wall removed at a time") {
    const std::string text =
        base_scene +
        "\n[[wall]]\nname = \"gate\"\ntype = \"triangle\"\nvertices = [[0, 0, 0], [1, 0, 0], "
        "[0, 1, 0]]\nremove_at = 0.25\n";
    const Scene scene = parse_scene(text, "x.toml");
    REQUIRE(scene.walls[1].triangles.size() == 1);
    CHECK(scene.walls[1].name == "gate");
    CHECK(scene.walls[1].removal_time == Approx(0.25));
    CHECK_THAT(scene_error(base_scene +
                           "\n[[wall]]\ntype = \"triangle\"\nvertices = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]\n"),
               Contains("key 'vertices'"));
    CHECK_THAT(
        scene_error(text +
                    "\n[[wall]]\nname = \"gate\"\ntype = \"box\"\nlower = [0, 0, 0]\nupper = [1, 1, 1]\n"),
        Contains("key 'name' = 'gate': expected a wall name used by no other wall"));
    CHECK_THAT(scene_error(base_scene + "\n[[wall]]\ntype = \"sphere\"\n"),
               Contains("key 'type' = 'sphere': expected \"plane\", \"triangle\", \"box\" or \"stl\""));
  }
}

TEST_CASE("STL: the shipped ASCII mesh and the peers' meshes", "[scene_file][stl]") {
  const std::vector<Triangle> chute = read_stl_file(DEBRISLAB_SOURCE_DIR "/scenes/meshes/chute.stl");
  REQUIRE(chute.size() == 4);
  CHECK(chute[0].a.x() == Approx(-0.4));
  CHECK(chute[0].a.z() == Approx(0.2309401));
  const std::vector<Triangle> scaled = read_stl_file(DEBRISLAB_SOURCE_DIR "/scenes/meshes/chute.stl", 1000.0);
  CHECK(scaled[0].a.x() == Approx(-400.0));

  // The peers' meshes are in the shared folder beside the source tree (CMake's DEBRISLAB_SHARED_DIR).
  const fs::path peers = DEBRISLAB_SHARED_DIR "/peers/mesh";
  if (!fs::exists(peers)) {
    FAIL("the peers' meshes are missing: " << peers
                                           << " does not exist (configure with -DDEBRISLAB_SHARED_DIR=...)");
  }
  int files = 0;
  for (const auto& entry : fs::directory_iterator(peers)) {
    if (entry.path().extension() != ".stl") continue;
    const std::string text = read_file(entry.path());
    std::size_t facets = 0;
    for (std::size_t at = text.find("endfacet"); at != std::string::npos; at = text.find("endfacet", at + 1))
      ++facets;
    INFO(entry.path().string());
    CHECK(read_stl_file(entry.path().string()).size() == facets);
    ++files;
  }
  CHECK(files >= 5);
}

TEST_CASE("STL: binary files, including a header that starts with 'solid'", "[scene_file][stl]") {
  const fs::path folder = scratch_folder("binary_stl");
  write_file(folder / "two.stl", binary_stl({{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0.5f}}));
  const std::vector<Triangle> triangles = read_stl_file((folder / "two.stl").string(), 0.5);
  REQUIRE(triangles.size() == 2);
  CHECK(triangles[0].b.x() == Approx(0.5));
  CHECK(triangles[1].c.z() == Approx(0.25));
  CHECK(total_area({triangles[0]}) == Approx(0.125));

  // The same file is readable as a wall of a scene, with its path relative to the scene.
  write_file(folder / "scene.toml", base_scene +
                                        "\n[[wall]]\ntype = \"stl\"\npath = \"two.stl\"\nscale = 0.5\n"
                                        "translate = [0.0, 0.0, 1.0]\n");
  const Scene scene = read_scene_file((folder / "scene.toml").string());
  REQUIRE(scene.walls[1].triangles.size() == 2);
  CHECK(scene.walls[1].triangles[0].a.z() == Approx(1.0));
}

TEST_CASE("bad input: broken STL files", "[scene_file][stl][bad_input]") {
  const fs::path folder = scratch_folder("bad_stl");
  const auto error_of = [&](const std::string& name, const std::string& content) {
    write_file(folder / name, content);
    try {
      read_stl_file((folder / name).string());
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  CHECK_THAT(error_of("garbage.stl", "this is not a mesh\n"), Contains("not an STL file"));
  CHECK_THAT(error_of("truncated.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n"),
             Contains("truncated.stl:4: ASCII STL ends inside a facet"));
  CHECK_THAT(error_of("letters.stl", "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 zero 0\n"),
             Contains("letters.stl:4: ASCII STL: vertex coordinate 'zero' is not a number"));
  CHECK_THAT(error_of("flat.stl",
                      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\n"
                      "endloop\nendfacet\nendsolid x\n"),
             Contains("flat.stl:2: ASCII STL facet has zero area"));
  CHECK_THAT(error_of("quad.stl",
                      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                      "vertex 0 1 0\nendloop\nendfacet\nendsolid x\n"),
             Contains("more than three vertices"));
  CHECK_THAT(error_of("none.stl", "solid x\nendsolid x\n"), Contains("STL file has no facets"));
  // A binary file whose size does not match its facet count is neither encoding.
  std::string cut = binary_stl({{0, 0, 0, 1, 0, 0, 1, 1, 0}});
  cut.resize(cut.size() - 10);
  cut.replace(0, 5, "\x01\x02\x03\x04\x05");
  CHECK_THAT(error_of("cut.stl", cut), Contains("not an STL file"));
  // In a scene, the error of the mesh comes through.
  write_file(folder / "scene.toml", base_scene + "\n[[wall]]\ntype = \"stl\"\npath = \"garbage.stl\"\n");
  CHECK_THROWS_WITH(read_scene_file((folder / "scene.toml").string()),
                    Contains("garbage.stl: not an STL file"));
  write_file(folder / "scene2.toml", base_scene + "\n[[wall]]\ntype = \"stl\"\npath = \"absent.stl\"\n");
  CHECK_THROWS_WITH(read_scene_file((folder / "scene2.toml").string()),
                    Contains("absent.stl: cannot open STL file"));
}

TEST_CASE("LAMMPS data files: atom_style sphere, ids sorted, image flags, velocities",
          "[scene_file][lammps]") {
  const fs::path folder = scratch_folder("lammps");
  write_file(folder / "small.data", R"(LAMMPS data file written by a test

3 atoms
1 atom types

0.0 1.0 xlo xhi
0.0 2.0 ylo yhi
0.0 1.0 zlo zhi

Atoms # sphere

3 1 0.004 2650.0 0.5 0.5 0.5
1 1 0.010 2500.0 0.1 0.2 0.3 0 0 0
2 1 0.006 2650.0 0.9 1.9 0.5 1 -1 0

Velocities

1 1.0 0.0 0.0 0.0 0.0 10.0
3 0.0 -2.0 0.0 0.0 0.0 0.0
2 0.0 0.0 0.0 0.0 0.0 0.0
)");
  const std::vector<ParticleSpec> particles = read_lammps_data_file((folder / "small.data").string(), 0);
  REQUIRE(particles.size() == 3);
  CHECK(particles[0].radius == Approx(0.005));
  CHECK(particles[0].density == Approx(2500.0));
  CHECK(particles[0].position.z() == Approx(0.3));
  CHECK(particles[0].velocity.x() == Approx(1.0));
  CHECK(particles[0].angular_velocity.z() == Approx(10.0));
  // Atom 2 crossed the periodic box +1 in x and -1 in y.
  CHECK(particles[1].position.x() == Approx(1.9));
  CHECK(particles[1].position.y() == Approx(-0.1));
  CHECK(particles[2].radius == Approx(0.002));
  CHECK(particles[2].velocity.y() == Approx(-2.0));

  // As a [[particle_file]] of a scene.
  write_file(folder / "scene.toml", R"([simulation]
duration = 0.1
[groups]
particles = ["bed"]
[[particle_file]]
path = "small.data"
format = "lammps"
[[contact]]
between = ["bed", "bed"]
)");
  const Scene scene = read_scene_file((folder / "scene.toml").string());
  CHECK(scene.particles.size() == 3);
}

TEST_CASE("LAMMPS: the peers' 44,000-sphere start state", "[scene_file][lammps]") {
  const std::string path = DEBRISLAB_SHARED_DIR "/peers/b2_44k.data";
  if (!fs::exists(path)) {
    FAIL("the peers' start state is missing: "
         << path << " does not exist (configure with -DDEBRISLAB_SHARED_DIR=...)");
  }
  const std::vector<ParticleSpec> particles = read_lammps_data_file(path, 0);
  REQUIRE(particles.size() == 44000);
  CHECK(particles[0].radius == Approx(0.5 * 0.0140874));
  CHECK(particles[0].position.x() == Approx(-1.6077300));
  CHECK(particles.back().position.z() == Approx(1.6591800));
}

TEST_CASE("bad input: broken LAMMPS data files", "[scene_file][lammps][bad_input]") {
  const fs::path folder = scratch_folder("bad_lammps");
  const auto error_of = [&](const std::string& body) {
    write_file(folder / "bad.data", "title\n\n2 atoms\n\n" + body);
    try {
      read_lammps_data_file((folder / "bad.data").string(), 0);
    } catch (const InputError& error) {
      return std::string(error.what());
    }
    return std::string();
  };
  CHECK_THAT(error_of("Atoms\n\n1 1 0.01 2650 0 0 0\n2 1 0.01 2650 0 0\n"),
             Contains("bad.data:8: LAMMPS data file: Atoms line has 6 columns: expected 7"));
  CHECK_THAT(error_of("Atoms\n\n1 1 0.01 2650 0 0 0\n"), Contains("section Atoms has 1 lines: expected 2"));
  CHECK_THAT(
      error_of("Atoms\n\n1 1 -0.01 2650 0 0 0\n2 1 0.01 2650 0 0 0\n"),
      Contains("bad.data:7: LAMMPS data file: diameter -0.01 of atom 1: expected a positive diameter"));
  CHECK_THAT(error_of("Atoms\n\n1 1 0.01 2650 0 0 0\n1 1 0.01 2650 1 0 0\n"),
             Contains("atom id 1 appears twice"));
  CHECK_THAT(error_of("Masses\n\n1 1.0\n"), Contains("section 'Masses' is not supported"));
  CHECK_THAT(error_of("Atoms\n\n1 1 0.01 2650 0 x 0\n2 1 0.01 2650 0 0 0\n"),
             Contains("coordinate 'x' is not a number"));
  CHECK_THAT(error_of(""), Contains("no Atoms section"));
  write_file(folder / "empty.data", "");
  CHECK_THROWS_WITH(read_lammps_data_file((folder / "empty.data").string(), 0), Contains("is empty"));
  CHECK_THROWS_WITH(read_lammps_data_file((folder / "absent.data").string(), 0), Contains("cannot open"));
  const std::string scene = base_scene + "\n[[particle_file]]\npath = \"x.data\"\nformat = \"liggghts\"\n";
  CHECK_THAT(scene_error(scene), Contains("key 'format' = 'liggghts': expected \"lammps\""));
}

TEST_CASE("frame counts", "[scene_file]") {
  Scene scene;
  scene.duration = 1.0;
  CHECK(count_frames(scene).regular == 2);
  CHECK(count_frames(scene).high_speed == 0);
  scene.output_interval = 0.1;
  CHECK(count_frames(scene).regular == 11);
  scene.high_speed = HighSpeedWindow{0.5, 2.0, 10.0};  // clipped at the end of the run
  CHECK(count_frames(scene).high_speed == 6);
}

TEST_CASE("lab scene: the paper's defaults, test groups and overrides", "[scene_file][lab]") {
  CHECK_FALSE(is_lab_scene(base_scene));
  CHECK_FALSE(is_lab_scene("not = = toml"));
  CHECK(is_lab_scene("[lab]\n"));

  const LabScene defaults = parse_lab_scene("[lab]\n", "lab.toml");
  CHECK(defaults.start_angle_deg == 60.0);
  CHECK(defaults.slide_angle_deg == 40.0);
  CHECK(defaults.gradation == Gradation::even);
  CHECK(defaults.friction.ball_ball == Approx(0.40));
  CHECK(defaults.friction.ball_landslide == Approx(0.15));
  CHECK(defaults.friction.ball_valley == Approx(0.10));
  CHECK(defaults.material.modulus == Approx(1e7));
  CHECK(defaults.density == Approx(2650.0));
  CHECK(defaults.fill_fraction == Approx(0.65));
  CHECK(defaults.high_speed.rate == Approx(179.0));

  const LabScene group4 = parse_lab_scene("[lab]\ntest_group = 4\n", "lab.toml");
  CHECK(group4.start_angle_deg == 50.0);
  CHECK(group4.gradation == Gradation::fine);
  CHECK(group4.friction.ball_ball == Approx(0.45));
  CHECK(group4.friction.ball_valley == Approx(0.12));
  // Rolling resistance graded as Table 3 grades friction: the fine material's 1.125, 1.2 and 1.2 times the
  // even material's 0.2.
  CHECK(group4.rolling_friction.ball_ball == Approx(0.225));
  CHECK(group4.rolling_friction.ball_landslide == Approx(0.24));
  CHECK(group4.rolling_friction.ball_valley == Approx(0.24));
  CHECK(defaults.rolling_friction.ball_landslide == Approx(0.2));

  const LabScene custom = parse_lab_scene(
      "[lab]\ngradation = \"coarse\"\nscale = 2.0\n[lab.friction]\nball_valley = 0.2\n"
      "[lab.rolling_friction]\nball_ball = 0.05\n[lab.flume]\nstart_angle_deg = 55\n",
      "lab.toml");
  CHECK(custom.friction.ball_ball == Approx(0.35));
  CHECK(custom.friction.ball_valley == Approx(0.2));
  CHECK(custom.rolling_friction.ball_ball == Approx(0.05));
  CHECK(custom.rolling_friction.ball_valley == Approx(0.16));  // the coarse material's default
  CHECK(custom.start_angle_deg == 55.0);

  const LabEstimate estimate = estimate_lab_scene(custom);
  CHECK(estimate.bin_volume == Approx(0.06));
  CHECK(estimate.solid_volume == Approx(0.039));
  CHECK(estimate.particle_count == Approx(15000.0 / 8.0));
  CHECK(estimate.smallest_radius == Approx(0.004));

  const std::vector<ContactRule> rules = lab_contact_rules(custom);
  REQUIRE(rules.size() == 3);
  CHECK(rules[2].second_is_facet_group);
  CHECK(rules[2].second_group == 1);
  CHECK(rules[2].params.friction == Approx(0.2));
  const Scene probe = lab_probe_scene(custom);
  CHECK(probe.particles[0].radius == Approx(0.004));
  CHECK(probe.contacts.size() == 3);
}

TEST_CASE("bad input: lab scenes", "[scene_file][lab][bad_input]") {
  CHECK_THAT(
      lab_error("[lab]\ngradation = \"medium\"\n"),
      Contains(
          "scenes/lab.toml:2: [lab] key 'gradation' = 'medium': expected \"fine\", \"even\" or \"coarse\""));
  CHECK_THAT(lab_error("[lab]\ntest_group = 2\ngradation = \"fine\"\n"),
             Contains("expected \"even\", the gradation of test_group = 2"));
  CHECK_THAT(lab_error("[lab]\ntest_group = 7\n"), Contains("key 'test_group' = 7"));
  CHECK_THAT(lab_error("[lab]\n[lab.flume]\nstart_angel_deg = 50\n"),
             Contains("scenes/lab.toml:3: [lab.flume]: unknown key 'start_angel_deg'"));
  CHECK_THAT(lab_error("[lab]\nscale = 0\n"), Contains("key 'scale' = 0: expected a positive scale factor"));
  // The largest sphere, 60 mm x scale, must fit in the 0.5 m x 0.4 m bin.
  CHECK_THAT(
      lab_error("[lab]\nscale = 7\n"),
      Contains("scenes/lab.toml:2: [lab] key 'scale' = 7: expected a scale of at most 6.662 for the largest "
               "sphere (60 mm x scale = 420 mm) to fit in the bin (0.5 m x 0.4 m)"));
  CHECK_THAT(
      lab_error("[lab]\n[lab.bin]\nwidth = 0.05\n"),
      Contains("the largest sphere (60 mm x scale = 60 mm) to fit in the bin (0.5 m x 0.05 m): set [lab.bin] "
               "length and width, or scale"));
  CHECK_THAT(lab_error("[lab]\n[lab.flume]\nstart_angle_deg = 30\n"),
             Contains("a start-up angle no smaller than slide_angle_deg = 40"));
  // An error names the key the file gives, not one it takes from a default or a test group.
  CHECK_THAT(
      lab_error("[lab]\ntest_group = 5\n[lab.flume]\nslide_angle_deg = 55\n"),
      Contains("scenes/lab.toml:4: [lab.flume] key 'slide_angle_deg' = 55: expected a sliding angle no "
               "larger than the start-up angle, 50 deg (test_group)"));
  CHECK_THAT(lab_error("[lab]\n[lab.valley]\nground_far_x = 0.2\n"),
             Contains("scenes/lab.toml:3: [lab.valley] key 'ground_far_x' = 0.2: expected an x beyond the "
                      "opposite crest at x = 0.32 m"));
  CHECK_THAT(lab_error("[lab]\n[lab.valley]\ndepth = 2.5\n"),
             Contains("scenes/lab.toml:3: [lab.valley] key 'depth' = 2.5: expected a crest inside the ground "
                      "(ground_far_x = 2 m): an x beyond the opposite crest at x = 2.5 m"));
  CHECK_THAT(
      lab_error("[lab]\n[lab.flume]\nchute_width = 0.3\n[lab.bin]\nheight = 0.2\n"),
      Contains("[lab]: the bin (0.5 m x 0.4 m) does not fit the flume's start-up zone (0.6 m x 0.3 m)"));
  CHECK_THAT(lab_error("[lab]\n[lab.bin]\nlength = 0.9\n"),
             Contains("a bin no longer than the start-up zone"));
  CHECK_THAT(lab_error("[lab]\n[lab.bin]\nfill_fraction = 1.5\n"), Contains("key 'fill_fraction' = 1.5"));
  CHECK_THAT(lab_error("[lab]\n[simulation]\nduration = 1.0\n"), Contains("unknown key 'simulation'"));
  CHECK_THAT(lab_error("\n"), Contains("the scene file is empty"));
  CHECK_THAT(lab_error("[lab]\nfriction = 0.3\n"), Contains("key 'friction' = 0.3: expected a table"));
  // A generic-scene read of a lab scene says what it is.
  CHECK_THAT(scene_error("[lab]\n"), Contains("this is a lab scene"));
}

TEST_CASE("two particles at one place are refused, naming both", "[scene][bad_input]") {
  const std::string text =
      "[simulation]\nduration = 0.1\n[groups]\nparticles = [\"grain\"]\n"
      "[[contact]]\nbetween = [\"grain\", \"grain\"]\n"
      "[[particle]]\nposition = [0.0, 0.0, 0.0]\nradius = 0.01\n"
      "[[particle]]\nposition = [0.1, 0.0, 0.0]\nradius = 0.01\n"
      "[[particle]]\nposition = [0.0, 0.0, 0.0]\nradius = 0.02\n";
  try {
    debrislab::sim::parse_scene(text, "twins.toml");
    FAIL("two particles at one place were accepted");
  } catch (const debrislab::InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Catch::Contains("twins.toml") && Catch::Contains("particles #1 and #3") &&
                            Catch::Contains("[0, 0, 0]"));
    CHECK_THAT(message, !Catch::Contains("time step"));
  }
}
