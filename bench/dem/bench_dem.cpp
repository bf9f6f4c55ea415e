// DEM throughput on the peers' start states (../shared/peers): the same particles, walls, time step and
// number of steps as the LIGGGHTS and LAMMPS inputs there, with the paper's contact law (PFC linear model
// with rolling resistance: Ec = 1e7 Pa, kappa = 1, damping 0.4 / 0.2, friction 0.4 ball-ball and 0.15
// ball-wall, rolling resistance 0.1, dt = 1e-5 s, skin 2 mm).
//
//   bench_dem --peers ../shared/peers --case b2_44k --threads 1,2
//
// Prints one line per thread count: particles, timed steps, loop seconds, particle-steps per second and where
// the time went. b1 cases are periodic in x and y for the peers; here the box is closed by four frictionless
// side walls at the spheres' extent instead.
#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/scene_file.hpp"

namespace {

using debrislab::sim::Vec3;

struct Case {
  std::string data_file;
  int warm_steps = 0;
  int timed_steps = 0;
};

debrislab::sim::ContactParams paper_law(double friction) {
  debrislab::sim::ContactParams p;
  p.friction = friction;
  p.rolling_friction = 0.1;
  return p;
}

void add_rectangle(debrislab::sim::Scene& scene, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                   int group) {
  debrislab::sim::WallSpec wall;
  wall.facet_group = group;
  wall.triangles.push_back({a, b, c});
  wall.triangles.push_back({a, c, d});
  scene.walls.push_back(wall);
}

debrislab::sim::Scene make_scene(const std::string& peers, const std::string& name, Case& out) {
  debrislab::sim::Scene scene;
  scene.source_path = peers + "/" + name;
  scene.particle_groups = {"grain"};
  scene.facet_groups = {"wall", "side"};
  scene.time_step = 1.0e-5;
  scene.safety_factor = 1.0;
  scene.neighbor_skin = 0.002;
  scene.contacts.push_back({0, 0, false, paper_law(0.4)});
  scene.contacts.push_back({0, 0, true, paper_law(0.15)});
  scene.contacts.push_back({0, 1, true, paper_law(0.0)});
  if (name == "b2_44k") {
    out = {peers + "/b2_44k.data", 200, 1000};
    scene.particles = debrislab::sim::read_lammps_data_file(out.data_file, 0);
    for (const char* mesh : {"planes", "sidewalls", "valley", "hopper_back"}) {
      debrislab::sim::WallSpec wall;
      wall.name = mesh;
      wall.triangles = debrislab::sim::read_stl_file(peers + "/mesh/" + mesh + ".stl");
      scene.walls.push_back(wall);
    }
  } else if (name == "b1_20k" || name == "b1_100k") {
    out = {peers + "/" + name + ".data", 400, name == "b1_20k" ? 1000 : 500};
    // The peers' box is periodic in x and y, so spheres straddle its edges; side walls there would cut into
    // them and blast them out. The walls stand at the spheres' own extent instead.
    scene.particles = debrislab::sim::read_lammps_data_file(out.data_file, 0);
    std::array<double, 4> b = {HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
    for (const auto& p : scene.particles) {
      b[0] = std::min(b[0], p.position.x() - p.radius), b[1] = std::max(b[1], p.position.x() + p.radius);
      b[2] = std::min(b[2], p.position.y() - p.radius), b[3] = std::max(b[3], p.position.y() + p.radius);
    }
    const double top = 1.0;
    add_rectangle(scene, Vec3(b[0], b[2], 0), Vec3(b[1], b[2], 0), Vec3(b[1], b[3], 0), Vec3(b[0], b[3], 0),
                  0);
    add_rectangle(scene, Vec3(b[0], b[2], 0), Vec3(b[0], b[3], 0), Vec3(b[0], b[3], top),
                  Vec3(b[0], b[2], top), 1);
    add_rectangle(scene, Vec3(b[1], b[2], 0), Vec3(b[1], b[3], 0), Vec3(b[1], b[3], top),
                  Vec3(b[1], b[2], top), 1);
    add_rectangle(scene, Vec3(b[0], b[2], 0), Vec3(b[1], b[2], 0), Vec3(b[1], b[2], top),
                  Vec3(b[0], b[2], top), 1);
    add_rectangle(scene, Vec3(b[0], b[3], 0), Vec3(b[1], b[3], 0), Vec3(b[1], b[3], top),
                  Vec3(b[0], b[3], top), 1);
  } else {
    throw debrislab::InputError(fmt::format("--case {}: expected b1_20k, b1_100k or b2_44k", name));
  }
  return scene;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("DEM throughput on the peers' start states");
  std::string peers = DEBRISLAB_SHARED_DIR "/peers";
  std::string name = "b2_44k";
  std::vector<int> threads = {1, 2};
  app.add_option("--peers", peers, "folder with the peers' data files and meshes")->capture_default_str();
  app.add_option("--case", name, "b1_20k, b1_100k or b2_44k");
  app.add_option("--threads", threads, "thread counts to time")->delimiter(',');
  CLI11_PARSE(app, argc, argv);
  try {
    Case c;
    const debrislab::sim::Scene scene = make_scene(peers, name, c);
    for (const int t : threads) {
      omp_set_num_threads(t);
      debrislab::sim::Engine engine(scene);
      for (int s = 0; s < c.warm_steps; ++s) engine.step();
      const auto before = engine.stage_times();
      const auto start = std::chrono::steady_clock::now();
      for (int s = 0; s < c.timed_steps; ++s) engine.step();
      const double loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const auto after = engine.stage_times();
      const double n = static_cast<double>(engine.particle_count());
      std::printf(
          "debrislab %s threads=%d particles=%zu steps=%d loop_s=%.3f particle_steps_per_s=%.3g "
          "contacts=%zu neighbours=%.0f%% balls=%.0f%% walls=%.0f%% integration=%.0f%% hash=%016llx\n",
          name.c_str(), t, engine.particle_count(), c.timed_steps, loop, n * c.timed_steps / loop,
          engine.contact_count(), 100 * (after.neighbor_build - before.neighbor_build) / loop,
          100 * (after.ball_contacts - before.ball_contacts) / loop,
          100 * (after.wall_contacts - before.wall_contacts) / loop,
          100 * (after.integration - before.integration) / loop,
          static_cast<unsigned long long>(engine.state_hash()));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_dem: %s\n", e.what());
    return 2;
  }
  return 0;
}
