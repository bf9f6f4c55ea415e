// debrislab export: a run's frame as a LAMMPS data file, VTK PolyData and CSV, its walls as STL; the LAMMPS
// file and the STL read back as a scene give the same particles and walls (the round trip into LIGGGHTS).
// Moving walls are drawn and exported where they are at the frame's time.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>
#include <catch2/catch.hpp>

#include "debrislab/render/export.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/scene_file.hpp"

using namespace debrislab;

namespace {

const std::filesystem::path scratch =
    std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "render_export";

// Three spheres dropped into a box with two particle groups, and a plate rising at 0.2 m/s for 0.05 s.
constexpr const char* kScene = R"([simulation]
duration = 0.1
output_interval = 0.02
seed = 3

[groups]
particles = ["sand", "gravel"]
facets = ["box", "lift"]

[[particle]]
position = [0.0, 0.0, 0.05]
velocity = [0.1, 0.0, 0.0]
radius = 0.01
group = "sand"

[[particle]]
position = [0.03, 0.0, 0.06]
radius = 0.012
density = 2500
group = "gravel"

[[particle]]
position = [-0.03, 0.01, 0.07]
angular_velocity = [0.0, 3.0, 0.0]
radius = 0.008
group = "sand"

[[wall]]
name = "container"
type = "box"
lower = [-0.1, -0.1, 0.0]
upper = [0.1, 0.1, 0.2]
open = ["+z"]
group = "box"

[[wall]]
name = "plate"
type = "plane"
point = [0.3, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
size = [0.1, 0.1]
group = "lift"
motion = { velocity = [0.0, 0.0, 0.2], start = 0.0, end = 0.05 }

[[contact]]
between = ["sand", "sand"]

[[contact]]
between = ["sand", "gravel"]

[[contact]]
between = ["gravel", "gravel"]

[[contact]]
between = ["sand", "box"]

[[contact]]
between = ["gravel", "box"]

[[contact]]
between = ["sand", "lift"]

[[contact]]
between = ["gravel", "lift"]
)";

// The small run, in a folder of its own for each test (ctest runs tests side by side).
std::string small_run(const std::string& folder) {
  std::filesystem::create_directories(scratch / folder);
  const std::string scene_path = (scratch / folder / "drop.toml").string();
  std::ofstream(scene_path) << kScene;
  const std::string run_path = (scratch / folder / "drop.h5").string();
  sim::RunOptions options;
  options.output_path = run_path;
  sim::run_scene(sim::read_scene_file(scene_path), options);
  return run_path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("an exported LAMMPS data file and STL walls read back as a scene give the run's frame",
          "[export]") {
  const std::string run = small_run("lammps");
  const runfile::Reader reader(run);
  const std::vector<double> times = reader.frame_times(runfile::Stream::regular);
  REQUIRE(times.size() == 6);
  const double time = times[2];  // 0.04 s: the plate is still rising
  const runfile::Frame frame = reader.frame(runfile::Stream::regular, 2);

  const std::string data = (scratch / "state.data").string();
  const render::ExportedState state = render::export_state(run, time, render::ExportFormat::lammps, data);
  CHECK(state.time == time);
  CHECK(state.stream == "regular");
  CHECK(state.particles == 3);
  CHECK(state.left_out == 0);
  const std::vector<std::string> walls = render::export_walls(run, time, (scratch / "walls").string());
  REQUIRE(walls.size() == 2);

  // The state as a scene: the data file's spheres (ordered by id) and the two STL surfaces.
  const std::string scene_path = (scratch / "reimported.toml").string();
  std::ofstream(scene_path) << fmt::format(
      "[simulation]\nduration = 0.1\n[groups]\nparticles = [\"all\"]\nfacets = [\"box\", \"lift\"]\n"
      "[[particle_file]]\npath = \"state.data\"\nformat = \"lammps\"\n"
      "[[wall]]\ntype = \"stl\"\npath = \"walls-box.stl\"\ngroup = \"box\"\n"
      "[[wall]]\ntype = \"stl\"\npath = \"walls-lift.stl\"\ngroup = \"lift\"\n"
      "[[contact]]\nbetween = [\"all\", \"all\"]\n[[contact]]\nbetween = [\"all\", \"box\"]\n"
      "[[contact]]\nbetween = [\"all\", \"lift\"]\n");
  const sim::Scene scene = sim::read_scene_file(scene_path);
  const runfile::Particles& constants = reader.particles();
  REQUIRE(scene.particles.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const sim::ParticleSpec& p = scene.particles[i];
    CHECK(p.radius == constants.radius[i]);
    CHECK(p.density == constants.density[i]);
    for (int a = 0; a < 3; ++a) {
      CHECK(p.position[a] == static_cast<double>(frame.position[i][a]));
      CHECK(p.velocity[a] == static_cast<double>(frame.velocity[i][a]));
      CHECK(p.angular_velocity[a] == static_cast<double>(frame.angular_velocity[i][a]));
    }
  }
  // The box's 10 triangles (top open) as stored; the plate moved up by 0.2 m/s x 0.04 s.
  REQUIRE(scene.walls.size() == 2);
  CHECK(scene.walls[0].triangles.size() == 10);
  REQUIRE(scene.walls[1].triangles.size() == 2);
  const runfile::Facets& facets = reader.facets();
  for (std::size_t f = 0; f < facets.vertices.size(); ++f) {
    if (facets.wall[f] != 1) continue;
    CHECK(facets.vertices[f][0][2] == 0.0);
  }
  for (const sim::Triangle& t : scene.walls[1].triangles) {
    CHECK(t.a.z() == Approx(0.2 * time).margin(1e-7));
    CHECK(t.b.z() == Approx(0.2 * time).margin(1e-7));
    CHECK(t.c.z() == Approx(0.2 * time).margin(1e-7));
  }
  // After its motion ends the plate stays where it stopped: drawn there too.
  const render::RunInput input(run);
  const render::FacetSet drawn = input.facets_at(times.back());
  int plate_corners = 0;
  for (std::size_t t = 0; t < drawn.triangles.size(); ++t) {
    if (drawn.group_names[drawn.group[t]] != "lift") continue;
    for (const auto& corner : drawn.triangles[t]) {
      CHECK(corner[2] == Approx(0.2 * 0.05));
      ++plate_corners;
    }
  }
  CHECK(plate_corners == 6);
}

TEST_CASE("an exported frame as CSV and VTK PolyData holds every sphere with its constants", "[export]") {
  const std::string run = small_run("csv_vtp");
  const runfile::Reader reader(run);
  const runfile::Frame last =
      reader.frame(runfile::Stream::regular, reader.frame_times(runfile::Stream::regular).size() - 1);

  const std::string csv = (scratch / "state.csv").string();
  const render::ExportedState state = render::export_state(run, std::nullopt, render::ExportFormat::csv, csv);
  CHECK(state.time == last.time);
  const std::string text = read_text(csv);
  CHECK(text.starts_with("id,group,size_class,radius_m,density_kg_m3,x_m,y_m,z_m,"));
  CHECK(std::count(text.begin(), text.end(), '\n') == 4);
  CHECK(text.find("\n2,gravel,-1,0.012,2500,") != std::string::npos);

  const std::string vtp = (scratch / "state.vtp").string();
  render::export_state(run, std::nullopt, render::ExportFormat::vtp, vtp);
  vtkNew<vtkXMLPolyDataReader> polydata_reader;
  polydata_reader->SetFileName(vtp.c_str());
  polydata_reader->Update();
  vtkPolyData* polydata = polydata_reader->GetOutput();
  REQUIRE(polydata->GetNumberOfPoints() == 3);
  CHECK(polydata->GetNumberOfVerts() == 3);
  vtkDataArray* radius = polydata->GetPointData()->GetArray("radius");
  vtkDataArray* velocity = polydata->GetPointData()->GetArray("velocity");
  REQUIRE(radius != nullptr);
  REQUIRE(velocity != nullptr);
  for (vtkIdType i = 0; i < 3; ++i) {
    CHECK(radius->GetTuple1(i) == reader.particles().radius[static_cast<std::size_t>(i)]);
    CHECK(velocity->GetComponent(i, 0) == static_cast<double>(last.velocity[static_cast<std::size_t>(i)][0]));
    CHECK(polydata->GetPoint(i)[2] == static_cast<double>(last.position[static_cast<std::size_t>(i)][2]));
  }
}

TEST_CASE("export refuses a time with no frame and an unknown format", "[export]") {
  const std::string run = small_run("refused");
  try {
    render::export_state(run, 0.03, render::ExportFormat::csv, (scratch / "none.csv").string());
    FAIL("a time between two frames was exported");
  } catch (const InputError& error) {
    const std::string message = error.what();
    CHECK(message.find("no frame at t = 0.03 s") != std::string::npos);
    CHECK(message.find("regular frames at 0.02") != std::string::npos);
  }
  CHECK_THROWS_WITH(
      render::export_state(run, 0.5, render::ExportFormat::csv, (scratch / "none.csv").string()),
      Catch::Contains("nearest: regular frame at 0.1"));
  CHECK(!render::parse_export_format("xyz"));
  CHECK(render::parse_export_format("vtp") == render::ExportFormat::vtp);
}
