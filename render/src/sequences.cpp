#include "debrislab/render/sequences.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"

namespace debrislab::render {
namespace {

using Clock = std::chrono::steady_clock;

/// Writes PNGs on a worker thread, one at a time, so encoding overlaps the next render.
class PngQueue {
 public:
  void push(Image image, std::string path) {
    wait();
    pending_ = std::async(std::launch::async, [image = std::move(image), path = std::move(path)] {
      write_png(image, path, png_fast_compression);
    });
  }
  /// Rethrows a failed write.
  void wait() {
    if (pending_.valid()) pending_.get();
  }
  ~PngQueue() {
    if (pending_.valid()) pending_.wait();
  }

 private:
  std::future<void> pending_;
};

std::string in_directory(const std::string& directory, const std::string& name) {
  std::filesystem::create_directories(directory);
  return (std::filesystem::path(directory) / name).string();
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The box round the particles of `set` along each axis, without the farthest `share` of them on either side
// (a sphere thrown far does not widen it), grown by `pad` [m]. Empty sets give an empty box.
Box3 particle_box(const ParticleSet& set, double share, double pad) {
  Box3 box{{HUGE_VAL, HUGE_VAL, HUGE_VAL}, {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}};
  if (set.position.empty()) return box;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> values;
    for (const Point3& p : set.position) values.push_back(p[k]);
    const auto at = [&](double q) {
      const auto n = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
      std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(n), values.end());
      return values[n];
    };
    box.low[k] = at(share) - pad;
    box.high[k] = at(1.0 - share) + pad;
  }
  return box;
}

Box3 united(const Box3& a, const Box3& b) {
  Box3 box;
  for (int k = 0; k < 3; ++k) {
    box.low[k] = std::min(a.low[k], b.low[k]);
    box.high[k] = std::max(a.high[k], b.high[k]);
  }
  return box;
}

// write_frame_set, keeping a copy of each frame drawn in `drawn` when it is given (for a panel).
WrittenFiles draw_frames(Renderer& renderer, const RunInput& run, View view, const std::vector<double>& times,
                         const std::string& directory, const std::string& prefix, const SceneStyle& style,
                         ImageSize size, std::vector<Image>* drawn) {
  const auto start = Clock::now();
  // The frame of each time (a time the run has no frame of is an error, never a neighbouring frame), named by
  // its own time; a frame asked for twice is drawn once.
  std::vector<ParticleSet> frames;
  std::vector<std::string> paths;
  for (double time : times) {
    ParticleSet particles = run.particles_at(time);
    const std::string path = in_directory(
        directory,
        fmt::format("{}_t{:04d}ms.png", prefix, static_cast<long>(std::lround(particles.time * 1000))));
    if (std::find(paths.begin(), paths.end(), path) != paths.end()) continue;
    paths.push_back(path);
    frames.push_back(std::move(particles));
  }
  // The side and top views of a lab run follow the debris: one camera for all the frames, framed on the
  // valley and on what the frames' particles cover (the paper's movement photographs, Fig. 3).
  SceneStyle framed = style;
  if (run.lab() != nullptr && !framed.frame && (view == View::side || view == View::top) && !frames.empty()) {
    Box3 box = valley_box(view, *run.lab());
    for (const ParticleSet& particles : frames) box = united(box, particle_box(particles, 0.001, 0.1));
    framed.frame = box;
  }
  WrittenFiles written;
  PngQueue queue;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const ParticleSet& particles = frames[k];
    const std::string& path = paths[k];
    Image image =
        renderer.render_view(particles, run.facets_at(particles.time), run.lab(), view, framed, size);
    if (drawn != nullptr) drawn->push_back(image);
    queue.push(std::move(image), path);
    written.files.push_back(path);
  }
  queue.wait();
  written.seconds = seconds_since(start);
  return written;
}

}  // namespace

WrittenFiles write_frame_set(Renderer& renderer, const RunInput& run, View view,
                             const std::vector<double>& times, const std::string& directory,
                             const std::string& prefix, const SceneStyle& style, ImageSize size) {
  return draw_frames(renderer, run, view, times, directory, prefix, style, size, nullptr);
}

void write_caption(const std::string& png_path, const std::string& caption) {
  OutputFile file(std::filesystem::path(png_path).replace_extension(".txt").string(), "caption");
  std::ofstream out(file.temporary());
  out << caption << "\n";
  out.close();
  if (!out) file.fail_with_errno();
  file.commit();
}

WrittenFiles write_frame_panel(Renderer& renderer, const RunInput& run, View view,
                               const std::vector<double>& times, const std::string& directory,
                               const std::string& prefix, const std::string& what, const SceneStyle& style,
                               ImageSize size) {
  const auto start = Clock::now();
  const std::string frames = (std::filesystem::path(directory) / "frames").string();
  std::vector<Image> images;
  WrittenFiles written = draw_frames(renderer, run, view, times, frames, prefix, style, size, &images);
  const std::string path = in_directory(directory, prefix + "_panel.png");
  write_png(compose_panel(images, 3, 2), path, png_fast_compression);
  std::string list;
  for (std::size_t k = 0; k < times.size(); ++k)
    list += fmt::format("{}{:.1f}", k == 0 ? "" : k + 1 == times.size() ? " and " : ", ", times[k]);
  write_caption(
      path, fmt::format("{} at t = {} s{}", what, list, style.caption.empty() ? "" : ": " + style.caption));
  written.files.push_back(path);
  written.seconds = seconds_since(start);
  return written;
}

WrittenFiles write_highspeed_sequence(Renderer& renderer, const RunInput& run, const std::string& directory,
                                      const SceneStyle& style, ImageSize size, double frames_per_second) {
  const auto start = Clock::now();
  const std::vector<double> times = run.frame_times(FrameStream::highspeed);
  if (times.empty()) {
    throw InputError(
        fmt::format("{}: the run file has no high-speed frames (scene key high_speed)", run.path()));
  }
  WrittenFiles written;
  const std::string animation_path = in_directory(directory, "highspeed.apng.png");
  AnimatedPngWriter animation(animation_path, size.width, size.height, static_cast<int>(times.size()),
                              frames_per_second);
  PngQueue queue;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const ParticleSet particles = run.particles(FrameStream::highspeed, k);
    Image image = renderer.render_view(particles, run.facets_at(particles.time), run.lab(), View::highspeed,
                                       style, size);
    animation.add_frame(image);
    const std::string path = in_directory(directory, fmt::format("highspeed_{:05d}.png", k));
    queue.push(std::move(image), path);
    written.files.push_back(path);
  }
  queue.wait();
  animation.finish();
  written.files.push_back(animation_path);
  written.seconds = seconds_since(start);
  return written;
}

WrittenFiles write_setup_figures(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, ImageSize size) {
  const auto start = Clock::now();
  WrittenFiles written;
  const auto times = run.frame_times(FrameStream::regular);
  if (times.empty()) throw InputError(fmt::format("{}: the run file has no regular frames", run.path()));
  // Before release the gate is still there: take the walls just before the first frame.
  const ParticleSet initial = run.particles(FrameStream::regular, 0);
  const double before = std::nextafter(times.front(), -HUGE_VAL) - 1e-9;
  const std::string bin_path = in_directory(directory, "bin_before_release.png");
  write_png(renderer.render_view(initial, run.facets_at(before), run.lab(), View::bin, style, size), bin_path,
            png_fast_compression);
  write_caption(bin_path,
                "The settled fill in the bin before release, the gate closed (the paper's Fig. 10)" +
                    (style.caption.empty() ? std::string() : ": " + style.caption));
  written.files.push_back(bin_path);
  SceneStyle walls_only = style;
  walls_only.show_legend = false;
  walls_only.show_time = false;
  const std::string geometry_path = in_directory(directory, "geometry.png");
  write_png(
      renderer.render_view(ParticleSet{}, run.facets_at(before), run.lab(), View::geometry, walls_only, size),
      geometry_path, png_fast_compression);
  write_caption(geometry_path,
                "The flume: bin, start-up and sliding zones, side walls and the V valley (the paper's "
                "Fig. 2 and 9)");
  written.files.push_back(geometry_path);
  written.seconds = seconds_since(start);
  return written;
}

WrittenFiles write_final_deposit(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, ImageSize size) {
  const auto start = Clock::now();
  const auto times = run.frame_times(FrameStream::regular);
  if (times.empty()) throw InputError(fmt::format("{}: the run file has no regular frames", run.path()));
  const ParticleSet last = run.particles(FrameStream::regular, times.size() - 1);
  const FacetSet walls = run.facets_at(last.time);
  // The top view is framed on the deposit along the valley (the last frame's spheres, the farthest 0.5% at
  // either end left out, inside the valley's length), the side view on the valley's cross-section.
  SceneStyle on_deposit = style;
  if (const FlumeGeometry* lab = run.lab(); lab != nullptr && !style.frame && !last.position.empty()) {
    Box3 box = valley_box(View::top, *lab);
    const Box3 along = particle_box(last, 0.005, 0.1);
    box.low[1] = std::max(box.low[1], along.low[1]);
    box.high[1] = std::min(box.high[1], along.high[1]);
    on_deposit.frame = box;
  }
  WrittenFiles written;
  PngQueue queue;
  for (View view : {View::side, View::top}) {
    const std::string path = in_directory(directory, fmt::format("deposit_{}.png", to_string(view)));
    queue.push(
        renderer.render_view(last, walls, run.lab(), view, view == View::top ? on_deposit : style, size),
        path);
    write_caption(path,
                  fmt::format("The final deposit at t = {:.2f} s, {} (the paper's Fig. {}){}", last.time,
                              view == View::side ? "side view along the valley, landslide bank left"
                                                 : "top view, the landslide side at the bottom",
                              view == View::side ? "4a, 8 and 12" : "4b, 7 and 12",
                              style.caption.empty() ? "" : ": " + style.caption));
    written.files.push_back(path);
  }
  queue.wait();
  written.seconds = seconds_since(start);
  return written;
}

WrittenFiles write_deposit_model(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, std::size_t max_spheres) {
  const auto start = Clock::now();
  const auto times = run.frame_times(FrameStream::regular);
  if (times.empty()) throw InputError(fmt::format("{}: the run file has no regular frames", run.path()));
  const ParticleSet last = run.particles(FrameStream::regular, times.size() - 1);
  const std::string path = in_directory(directory, "deposit.gltf");
  const ModelContents model = renderer.write_model(last, run.facets_at(last.time), style, max_spheres, path);
  const std::string which =
      model.spheres == model.spheres_available
          ? fmt::format("all {} spheres", model.spheres)
          : fmt::format("the {} largest of {} spheres (d >= {:.1f} mm; the smaller ones are left out)",
                        model.spheres, model.spheres_available, 1e3 * model.smallest_diameter);
  write_caption(path,
                fmt::format("The final deposit at t = {:.2f} s in 3-D, {}, coloured by diameter; drag to "
                            "rotate, scroll to zoom{}",
                            last.time, which, style.caption.empty() ? "" : ": " + style.caption));
  return {{path}, seconds_since(start)};
}

}  // namespace debrislab::render
