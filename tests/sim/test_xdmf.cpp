// The XDMF sidecar as ParaView's Xdmf3 readers see it: read with libxdmf3, frame k of each stream must hold
// the positions the run file holds, every particle a cell, the walls without the lab's boundaries and with a
// removed wall only before its removal; a run killed while it wrote has a sidecar up to its last checkpoint.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <XdmfAttribute.hpp>
#include <XdmfDomain.hpp>
#include <XdmfGeometry.hpp>
#include <XdmfGridCollection.hpp>
#include <XdmfReader.hpp>
#include <XdmfTime.hpp>
#include <XdmfTopology.hpp>
#include <XdmfUnstructuredGrid.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "debrislab/sim/run_file.hpp"

namespace rf = debrislab::runfile;

namespace {

constexpr std::size_t kParticles = 5;

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::path(DEBRISLAB_BINARY_DIR) / "test_xdmf";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::filesystem::remove(path);
  return path.string();
}

/// Three walls of one triangle each: a floor, a gate removed at t = 0.15 s, the lab's fence.
rf::Facets three_walls() {
  rf::Facets f;
  for (int w = 0; w < 3; ++w) {
    const double z = 0.1 * w;
    f.vertices.push_back({{{0.0, 0.0, z}, {1.0, 0.0, z}, {0.0, 1.0, z}}});
    f.group.push_back(w == 2 ? 1 : 0);
    f.wall.push_back(w);
  }
  f.removal_time = {HUGE_VAL, 0.15, HUGE_VAL};
  f.group_names = {"landslide", "valley"};
  f.wall_names = {"floor", "gate", "boundary_fence"};
  return f;
}

rf::Frame frame_at(double time, int stream) {
  rf::Frame frame;
  frame.time = time;
  for (std::size_t i = 0; i < kParticles; ++i) {
    const auto x = static_cast<float>(i), t = static_cast<float>(time);
    frame.position.push_back({x, 10.0f * t + static_cast<float>(stream), -x * t});
    frame.velocity.push_back({t, x, 1.0f});
    frame.angular_velocity.push_back({0.0f, 0.0f, x + t});
  }
  return frame;
}

rf::Writer new_run(const std::string& path) {
  rf::Header header;
  header.scene_text = "synthetic";
  rf::Particles particles;
  for (std::size_t i = 0; i < kParticles; ++i) {
    particles.radius.push_back(0.01 * static_cast<double>(i + 1));
    particles.density.push_back(2650.0);
    particles.group.push_back(0);
    particles.size_class.push_back(static_cast<std::int32_t>(i % 2));
  }
  particles.group_names = {"debris"};
  return rf::Writer(path, header, particles, three_walls());
}

const std::vector<double> kRegular = {0.0, 0.1, 0.2, 0.3};
const std::vector<double> kHighSpeed = {0.0, 1.0 / 179.0, 2.0 / 179.0};

boost::shared_ptr<XdmfDomain> read_sidecar(const std::string& run_path) {
  std::filesystem::path sidecar(run_path);
  sidecar.replace_extension(".xdmf");
  REQUIRE(std::filesystem::exists(sidecar));
  return shared_dynamic_cast<XdmfDomain>(XdmfReader::New()->read(sidecar.string()));
}

boost::shared_ptr<XdmfGridCollection> particle_collection(const boost::shared_ptr<XdmfDomain>& domain,
                                                          const std::string& name) {
  for (unsigned c = 0; c < domain->getNumberGridCollections(); ++c) {
    if (domain->getGridCollection(c)->getName() == name) return domain->getGridCollection(c);
  }
  return {};
}

/// Every frame of `collection` against the run file's frames of `stream`.
void check_stream(const boost::shared_ptr<XdmfGridCollection>& collection, const rf::Reader& run,
                  rf::Stream stream) {
  const std::vector<double> times = run.frame_times(stream);
  REQUIRE(collection);
  REQUIRE(collection->getNumberUnstructuredGrids() == times.size());
  for (unsigned k = 0; k < times.size(); ++k) {
    const auto grid = collection->getUnstructuredGrid(k);
    CHECK(grid->getTime()->getValue() == times[k]);
    const rf::Frame frame = run.frame(stream, k);
    const auto geometry = grid->getGeometry();
    geometry->read();
    REQUIRE(geometry->getNumberPoints() == kParticles);
    grid->getTopology()->read();
    CHECK(grid->getTopology()->getNumberElements() == kParticles);  // one cell a particle
    const auto velocity = grid->getAttribute("velocity");
    const auto spin = grid->getAttribute("angular_velocity");
    const auto radius = grid->getAttribute("radius");
    REQUIRE(velocity);
    REQUIRE(spin);
    REQUIRE(radius);
    velocity->read();
    spin->read();
    radius->read();
    for (unsigned i = 0; i < kParticles; ++i) {
      for (unsigned c = 0; c < 3; ++c) {
        CHECK(geometry->getValue<float>(3 * i + c) == frame.position[i][c]);
        CHECK(velocity->getValue<float>(3 * i + c) == frame.velocity[i][c]);
        CHECK(spin->getValue<float>(3 * i + c) == frame.angular_velocity[i][c]);
      }
      CHECK(radius->getValue<double>(i) == run.particles().radius[i]);
    }
  }
}

/// The walls' facets present in a walls grid, by their first corner's z (0, 0.1, 0.2: floor, gate, fence).
std::set<int> walls_in(const boost::shared_ptr<XdmfUnstructuredGrid>& grid) {
  const auto topology = grid->getTopology();
  const auto geometry = grid->getGeometry();
  topology->read();
  geometry->read();
  std::set<int> walls;
  for (unsigned e = 0; e < topology->getNumberElements(); ++e) {
    const unsigned point = topology->getValue<unsigned>(3 * e);
    walls.insert(static_cast<int>(std::lround(geometry->getValue<double>(3 * point + 2) * 10.0)));
  }
  return walls;
}

}  // namespace

TEST_CASE("libxdmf3 reads every frame of both streams as the run file holds it", "[run_file][xdmf]") {
  const std::string path = scratch("run.h5");
  {
    rf::Writer writer = new_run(path);
    for (const double t : kRegular) writer.append_frame(rf::Stream::regular, frame_at(t, 0));
    for (const double t : kHighSpeed) writer.append_frame(rf::Stream::highspeed, frame_at(t, 1));
  }
  const rf::Reader run(path);
  const auto domain = read_sidecar(path);
  check_stream(particle_collection(domain, "particles_regular"), run, rf::Stream::regular);
  check_stream(particle_collection(domain, "particles_highspeed"), run, rf::Stream::highspeed);

  // The walls: the gate until its removal at 0.15 s, the floor throughout, the fence never.
  const auto walls = particle_collection(domain, "walls");
  REQUIRE(walls);
  REQUIRE(walls->getNumberUnstructuredGrids() == 2);
  CHECK(walls->getUnstructuredGrid(0)->getTime()->getValue() == 0.0);
  CHECK(walls_in(walls->getUnstructuredGrid(0)) == std::set<int>{0, 1});
  CHECK(walls->getUnstructuredGrid(1)->getTime()->getValue() == 0.15);
  CHECK(walls_in(walls->getUnstructuredGrid(1)) == std::set<int>{0});
}

TEST_CASE(
    "a run killed while it wrote has a sidecar up to its last checkpoint, a new run replaces a stale one",
    "[run_file][xdmf]") {
  const std::string path = scratch("killed.h5");
  std::filesystem::path sidecar(path);
  sidecar.replace_extension(".xdmf");
  {
    // A stale sidecar of an earlier run at that name, with more frames than the new run will have.
    rf::Writer earlier = new_run(path);
    for (const double t : kRegular) earlier.append_frame(rf::Stream::regular, frame_at(t, 0));
  }
  std::filesystem::remove(path);
  const pid_t child = fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // Two frames and a checkpoint, then a third frame, then killed: no close, no destructor.
    rf::Writer writer = new_run(path);
    writer.append_frame(rf::Stream::regular, frame_at(0.0, 0));
    writer.append_frame(rf::Stream::regular, frame_at(0.1, 0));
    rf::Checkpoint checkpoint;
    checkpoint.time = 0.1;
    checkpoint.reals["x"] = {1.0};
    writer.write_checkpoint(checkpoint);
    writer.append_frame(rf::Stream::regular, frame_at(0.2, 0));
    _exit(0);
  }
  int status = 0;
  REQUIRE(waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  const rf::Reader run(path);
  REQUIRE(run.frame_times(rf::Stream::regular).size() == 3);
  const auto collection = particle_collection(read_sidecar(path), "particles_regular");
  REQUIRE(collection);
  // The sidecar of the checkpoint: its two frames read right from the file as the killed run left it.
  REQUIRE(collection->getNumberUnstructuredGrids() == 2);
  for (unsigned k = 0; k < 2; ++k) {
    const auto geometry = collection->getUnstructuredGrid(k)->getGeometry();
    geometry->read();
    const rf::Frame frame = run.frame(rf::Stream::regular, k);
    for (unsigned i = 0; i < kParticles; ++i) {
      for (unsigned c = 0; c < 3; ++c) CHECK(geometry->getValue<float>(3 * i + c) == frame.position[i][c]);
    }
  }
  // write_xdmf describes the file as it is now: all three frames.
  rf::write_xdmf(path);
  REQUIRE(particle_collection(read_sidecar(path), "particles_regular")->getNumberUnstructuredGrids() == 3);
}
