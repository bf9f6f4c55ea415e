// Render speed on Mesa's llvmpipe: the budget is under 1 s for a 1920x1080 frame of 127,000
// spheres (render plus PNG write) and under 10 s for a six-frame figure set of a full-scale run.
// Prints one line a measurement; a few frames only (the machine is shared).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/run_file.hpp"

using namespace debrislab;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// Process CPU time (all threads) [s]: on a shared machine the wall time alone overstates the cost.
double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

constexpr int sphere_count = 127000;  // the mainly-fine bin of the paper (section 4.1)

/// A run file of `count` spheres with one regular frame at each paper time: the flow front advancing down
/// the chute into the valley, as a full-scale run's frames would hold it.
void write_bench_run(const std::string& path, const render::FlumeGeometry& lab, int count) {
  runfile::Header header;
  header.code_version = "bench";
  header.scene_path = "bench_render";
  header.scene_text = "synthetic";
  const render::FacetSet flume = render::synthetic::lab_flume(lab, false);
  runfile::Facets facets;
  facets.group_names = flume.group_names;
  for (std::size_t t = 0; t < flume.triangles.size(); ++t) {
    facets.vertices.push_back(flume.triangles[t]);
    facets.group.push_back(flume.group[t]);
    facets.wall.push_back(0);
    facets.removal_time.push_back(HUGE_VAL);
  }
  runfile::Particles particles;
  particles.group_names = {"debris"};
  bool constants_written = false;
  std::unique_ptr<runfile::Writer> writer;
  for (double time : render::paper_frame_times) {
    const double front = 0.6 + 1.2 * time;
    const render::ParticleSet set =
        render::synthetic::chute_flow(lab, count, std::max(0.0, front - 2.0), front, 0.004, 0.03, 42, time);
    if (!constants_written) {
      particles.radius = set.radius;
      particles.density.assign(set.radius.size(), 2650.0);
      particles.group.assign(set.radius.size(), 0);
      particles.size_class.assign(set.radius.size(), -1);
      writer = std::make_unique<runfile::Writer>(path, header, particles, facets);
      constants_written = true;
    }
    runfile::Frame frame;
    frame.time = time;
    for (const auto& p : set.position) {
      frame.position.push_back(
          {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    }
    frame.velocity.assign(frame.position.size(), {0.0f, 0.0f, 0.0f});
    frame.angular_velocity.assign(frame.position.size(), {0.0f, 0.0f, 0.0f});
    writer->append_frame(runfile::Stream::regular, frame);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string backend_name = argc > 2 && std::string(argv[1]) == "--backend" ? argv[2] : "egl";
  const render::ImageSize size{1920, 1080};
  const render::FlumeGeometry lab = render::synthetic::paper_flume();
  auto start = Clock::now();
  render::Renderer renderer(render::parse_gl_backend(backend_name));
  fmt::print("context ({}, {}): {:.3f} s\n", backend_name, renderer.gl_renderer(), since(start));

  // A sheet of fine debris along the whole chute, mostly 4-20 mm as in the mainly-fine gradation.
  const render::ParticleSet flow =
      render::synthetic::chute_flow(lab, sphere_count, 0.0, 2.9, 0.004, 0.03, 42, 0.8);
  const render::FacetSet flume = render::synthetic::lab_flume(lab, false);
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "debrislab_bench_render";
  std::filesystem::create_directories(out);
  render::SceneStyle style;
  for (render::View view : {render::View::highspeed, render::View::highspeed, render::View::top}) {
    start = Clock::now();
    const double cpu_start = cpu_seconds();
    const render::Image image = renderer.render_view(flow, flume, &lab, view, style, size);
    const double render_seconds = since(start);
    const double render_cpu = cpu_seconds() - cpu_start;
    start = Clock::now();
    render::write_png(image, (out / "fast.png").string(), render::png_fast_compression);
    const double fast_seconds = since(start);
    start = Clock::now();
    render::write_png(image, (out / "default.png").string(), render::png_default_compression);
    const double default_seconds = since(start);
    fmt::print(
        "{} spheres, {} view, {}x{}: render {:.3f} s (CPU {:.3f} s), PNG level 1 {:.3f} s ({} kB), level 6 "
        "{:.3f} s ({} kB); render + PNG level 1 = {:.3f} s\n",
        flow.position.size(), render::to_string(view), size.width, size.height, render_seconds, render_cpu,
        fast_seconds, std::filesystem::file_size(out / "fast.png") / 1024, default_seconds,
        std::filesystem::file_size(out / "default.png") / 1024, render_seconds + fast_seconds);
  }
  // The six-frame figure set from a run file (reading, rendering, PNG on the worker thread).
  const std::string run_path = (out / "bench_run.h5").string();
  start = Clock::now();
  write_bench_run(run_path, lab, sphere_count);
  fmt::print("bench run file written in {:.2f} s\n", since(start));
  const render::RunInput run(run_path);
  for (render::View view : {render::View::highspeed, render::View::side}) {
    const double cpu_start = cpu_seconds();
    const render::WrittenFiles written =
        render::write_frame_set(renderer, run, view, render::paper_frame_times, (out / "frames").string(),
                                render::to_string(view), style, size);
    fmt::print("six-frame set, {} view, {} spheres, {}x{}: {:.2f} s ({:.3f} s a frame), CPU {:.2f} s\n",
               render::to_string(view), sphere_count, size.width, size.height, written.seconds,
               written.seconds / 6.0, cpu_seconds() - cpu_start);
  }
  return 0;
}
