// Times NeighborGrid::build on a LAMMPS "sphere" data file (default: the b2_44k start state) or on a frame
// of a run file, and on a graded 4-60 mm bed, with 1 and 2 threads, in the file's order and in
// space-filling order.
//
//   bench_neighbor_grid [data file | RUN.h5] [--time T (the run's frame nearest T; default: the last)]
//                       [--skin 0.002] [--repeat 15] [--threads N (default: 1 and 2)]
//                       [--level-ratio R (cell size ratio of the levels)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <omp.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"
#include "neighbor_grid.hpp"

namespace {

using debrislab::sim::NeighborGrid;
using debrislab::sim::PairList;
using debrislab::sim::Vec3;

struct Spheres {
  std::vector<Vec3> position;
  std::vector<double> radius;
};

/// Reads `id type diameter density x y z` lines after "Atoms", ordered by id.
Spheres read_lammps_spheres(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw debrislab::InputError(fmt::format("{}: cannot open the data file", path));
  std::string line;
  bool atoms = false;
  struct Atom {
    long id;
    double diameter, x, y, z;
  };
  std::vector<Atom> atoms_read;
  while (std::getline(in, line)) {
    if (!atoms) {
      atoms = line.rfind("Atoms", 0) == 0;
      continue;
    }
    std::istringstream fields(line);
    Atom a{};
    int type = 0;
    double density = 0.0;
    if (fields >> a.id >> type >> a.diameter >> density >> a.x >> a.y >> a.z)
      atoms_read.push_back(a);
    else if (!atoms_read.empty() && line.find_first_not_of(" \t\r") != std::string::npos)
      break;
  }
  if (atoms_read.empty())
    throw debrislab::InputError(fmt::format("{}: no atoms after an \"Atoms\" line", path));
  std::sort(atoms_read.begin(), atoms_read.end(), [](const Atom& a, const Atom& b) { return a.id < b.id; });
  Spheres s;
  for (const Atom& a : atoms_read) {
    s.position.emplace_back(a.x, a.y, a.z);
    s.radius.push_back(0.5 * a.diameter);
  }
  return s;
}

/// The spheres of a run file at its frame of time `time` (NaN: the last frame).
Spheres read_run_frame(const std::string& path, double time) {
  const debrislab::runfile::Reader run(path);
  const debrislab::runfile::FrameIndex index =
      std::isnan(time) ? run.last_frame_index() : run.frame_index_at(time);
  const debrislab::runfile::Frame frame = run.frame(index.stream, index.index);
  Spheres s;
  s.radius = run.particles().radius;
  for (const auto& p : frame.position) s.position.emplace_back(p[0], p[1], p[2]);
  fmt::print("{}: frame at t = {:.4g} s\n", path, frame.time);
  return s;
}

/// A random bed of `count` spheres of 4-60 mm diameter (the flume's 15:1) with equal mass in every diameter
/// interval, so that small spheres dominate by number as in a graded mix; solid fraction 0.55, overlaps
/// allowed (the search does not care).
Spheres graded_bed(std::size_t count) {
  std::mt19937_64 rng(2024);
  const auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  // Number density ~ d^-3 (equal mass per diameter interval), sampled by inverting its distribution.
  const double d_min = 0.004, d_max = 0.060;
  const double a = 1.0 / (d_min * d_min), b = 1.0 / (d_max * d_max);
  Spheres s;
  double volume = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double r = 0.5 / std::sqrt(a - uniform() * (a - b));
    s.radius.push_back(r);
    volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  // A flat bed 4:2:1.
  const double unit = std::cbrt(volume / 0.55 / 8.0);
  for (std::size_t i = 0; i < count; ++i) {
    s.position.emplace_back(4 * unit * uniform(), 2 * unit * uniform(), unit * uniform());
  }
  return s;
}

Spheres reordered(const Spheres& s, const std::vector<std::int32_t>& order) {
  Spheres out;
  for (const std::int32_t i : order) {
    out.position.push_back(s.position[static_cast<std::size_t>(i)]);
    out.radius.push_back(s.radius[static_cast<std::size_t>(i)]);
  }
  return out;
}

/// Process CPU time [ms]: with one thread it is the build's own cost even on a machine shared with others.
double cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double level_ratio = 4.0;

void time_builds(const char* label, const Spheres& s, double skin, int repeat,
                 const std::vector<int>& thread_counts) {
  for (const int threads : thread_counts) {
    omp_set_num_threads(threads);
    NeighborGrid grid(skin, level_ratio);
    PairList list;
    grid.build(s.position, s.radius, list);  // warm-up: buffers reach their size
    std::vector<double> build_ms, build_cpu_ms;
    for (int r = 0; r < repeat; ++r) {
      const double c0 = cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      grid.build(s.position, s.radius, list);
      const auto t1 = std::chrono::steady_clock::now();
      build_cpu_ms.push_back(cpu_ms() - c0);
      build_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    fmt::print(
        "{:<28} {:>7} particles  {:>2} levels  {:>8} pairs  {} thread{}  build {:6.2f} ms wall (median of "
        "{}, "
        "min {:.2f}), {:6.2f} ms cpu\n",
        label, s.position.size(), grid.level_count(), list.size(), threads, threads > 1 ? "s" : " ",
        median(build_ms), repeat, *std::min_element(build_ms.begin(), build_ms.end()), median(build_cpu_ms));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = DEBRISLAB_SHARED_DIR "/peers/b2_44k.data";
  double skin = 0.002;
  int repeat = 15;
  double time = std::nan("");
  std::vector<int> thread_counts = {1, 2};
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "--skin" && a + 1 < argc)
      skin = std::atof(argv[++a]);
    else if (arg == "--threads" && a + 1 < argc)
      thread_counts = {std::atoi(argv[++a])};
    else if (arg == "--level-ratio" && a + 1 < argc)
      level_ratio = std::atof(argv[++a]);
    else if (arg == "--repeat" && a + 1 < argc)
      repeat = std::atoi(argv[++a]);
    else if (arg == "--time" && a + 1 < argc)
      time = std::atof(argv[++a]);
    else
      path = arg;
  }
  try {
    const Spheres peers = path.ends_with(".h5") ? read_run_frame(path, time) : read_lammps_spheres(path);
    const double r_min = *std::min_element(peers.radius.begin(), peers.radius.end());
    time_builds("file order", peers, skin, repeat, thread_counts);
    time_builds("space-filling order",
                reordered(peers, debrislab::sim::space_filling_order(peers.position, 2 * r_min + skin)), skin,
                repeat, thread_counts);
    const Spheres bed = graded_bed(peers.position.size());
    time_builds("graded 4-60 mm, random order", bed, skin, repeat, thread_counts);
    time_builds("graded 4-60 mm, space-filling",
                reordered(bed, debrislab::sim::space_filling_order(bed.position, 0.006)), skin, repeat,
                thread_counts);
  } catch (const debrislab::InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return 2;
  }
  return 0;
}
