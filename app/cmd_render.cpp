// debrislab render: figures from run files, drawn off-screen (no X server, no GPU).
//
//   debrislab render RUN.h5 --view side|top|highspeed|bin|geometry --times 0.3,0.5,... -o DIR
//   debrislab render RUN.h5 --figure highspeed -o DIR        numbered high-speed frames + animated PNG
//   debrislab render RUN.h5 --figure setup -o DIR            the bin before release, the geometry
//   debrislab render RUN.h5 --figure deposit -o DIR          the final deposit, side and top
//   debrislab render RUN.h5 --figure contour -o DIR          the deposit thickness as a contour map
//   debrislab render A.h5 B.h5 C.h5 --figure outlines -o DIR plan outlines overlaid (PNG and SVG)
//   debrislab render A.h5 B.h5 C.h5 --figure profiles -o DIR side profiles overlaid (PNG and SVG)
// The contour map takes the deposit and its thickness grid from the report's metrics; gradation curves and
// timing bars are drawn by the report.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/render/figures.hpp"
#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/sim/error.hpp"
#include "render_stage.hpp"

namespace debrislab::app {
namespace {

struct RenderOptions {
  std::vector<std::string> runs;
  std::string output = ".";
  std::string view = "side";
  std::vector<double> times = render::paper_frame_times;
  std::string figure = "frames";
  std::string size = "1920x1080";
  std::string backend = "egl";
  double alpha_radius = 0.05;
};

render::ImageSize parse_size(const std::string& text) {
  int width = 0;
  int height = 0;
  char separator = 0;
  if (std::sscanf(text.c_str(), "%d%c%d", &width, &separator, &height) != 3 || separator != 'x' ||
      width < 16 || height < 16 || width > 8192 || height > 8192) {
    throw InputError(
        fmt::format("--size {}: expected WIDTHxHEIGHT, 16 to 8192 pixels each (e.g. 1920x1080)", text));
  }
  return {width, height};
}

/// The deposit as the figures select it: the last frame's particles whose centre lies inside the trench
/// (between the crests, below the ground level). The report's metrics apply their own, finer selection.
std::vector<render::Point3> deposit_centres(const render::RunInput& run, std::vector<double>* radii) {
  const auto times = run.frame_times(render::FrameStream::regular);
  if (times.empty()) throw InputError(fmt::format("{}: the run file has no regular frames", run.path()));
  const render::ParticleSet last = run.particles(render::FrameStream::regular, times.size() - 1);
  const double depth = run.flume().valley_depth;
  const double crest = run.flume().crest_half_width;
  std::vector<render::Point3> centres;
  for (std::size_t i = 0; i < last.position.size(); ++i) {
    const auto& p = last.position[i];
    if (std::abs(p[0]) <= crest && p[2] <= depth && p[1] >= 0.0 && p[1] <= run.flume().valley_length) {
      centres.push_back(p);
      if (radii != nullptr) radii->push_back(last.radius[i]);
    }
  }
  return centres;
}

render::WrittenFiles write_chart(render::Renderer& renderer, const render::LineChart& chart,
                                 render::ImageSize size, const std::string& directory,
                                 const std::string& name) {
  std::filesystem::create_directories(directory);
  const std::string png = (std::filesystem::path(directory) / (name + ".png")).string();
  const std::string svg = (std::filesystem::path(directory) / (name + ".svg")).string();
  render::write_png(renderer.render_chart(chart, size), png);
  renderer.export_chart(chart, size, svg);
  return {{png, svg}, 0.0};
}

render::LineChart outline_chart(const std::vector<render::RunInput>& runs, double alpha_radius) {
  // The paper's plan axes (Fig. 6): along the chute outlet edge, and from it along the chute centre line.
  render::LineChart chart{
      "Deposit outlines in plan", "along the outlet edge (m)", "from the outlet (m)", false, true, {}};
  for (const auto& run : runs) {
    std::vector<render::Point2> plan;
    const double outlet_x = run.flume().outlet[0];
    for (const auto& p : deposit_centres(run, nullptr))
      plan.push_back({p[1] - run.flume().chute_centre_y, p[0] - outlet_x});
    const auto polygons = render::plan_outline(plan, alpha_radius);
    if (polygons.empty()) {
      fmt::print(stderr, "debrislab render: {}: fewer than 3 particles in the valley, no outline\n",
                 run.path());
      continue;
    }
    render::Curve curve{run.caption(), {}, {}};
    for (const auto& point : polygons.front()) {
      curve.x.push_back(point[0]);
      curve.y.push_back(point[1]);
    }
    curve.x.push_back(polygons.front().front()[0]);
    curve.y.push_back(polygons.front().front()[1]);
    chart.curves.push_back(std::move(curve));
  }
  return chart;
}

render::LineChart profile_chart(const std::vector<render::RunInput>& runs) {
  render::LineChart chart{"Side profiles on the chute centre line", "x (m)", "z (m)", false, true, {}};
  const double depth = runs.front().flume().valley_depth;
  const double crest = runs.front().flume().crest_half_width;
  chart.curves.push_back(
      {"valley", {-crest - 0.1, -crest, 0.0, crest, crest + 0.1}, {depth, depth, 0.0, depth, depth}});
  for (const auto& run : runs) {
    // The highest sphere top in 2 cm bins of x, within a quarter chute width of the centre line.
    constexpr double bin_width = 0.02;
    const double band = run.flume().chute_width / 4.0;
    std::vector<double> radii;
    const auto centres = deposit_centres(run, &radii);
    std::map<long, double> top;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      if (std::abs(centres[i][1] - run.flume().chute_centre_y) > band) continue;
      const long bin = std::lround(std::floor(centres[i][0] / bin_width));
      const double z = centres[i][2] + radii[i];
      if (auto found = top.find(bin); found == top.end() || z > found->second) top[bin] = z;
    }
    render::Curve curve{run.caption(), {}, {}};
    for (const auto& [bin, z] : top) {
      curve.x.push_back((static_cast<double>(bin) + 0.5) * bin_width);
      curve.y.push_back(z);
    }
    if (!curve.x.empty()) chart.curves.push_back(std::move(curve));
  }
  return chart;
}

void run_render(const RenderOptions& options) {
  for (const double t : options.times) {
    if (!std::isfinite(t) || t < 0.0) {
      throw InputError(fmt::format("render: --times {}: expected times in s, zero or more", t));
    }
  }
  const render::ImageSize size = parse_size(options.size);
  const render::GlBackend backend = render::parse_gl_backend(options.backend);
  const auto start = std::chrono::steady_clock::now();
  std::vector<render::RunInput> runs;
  for (const auto& path : options.runs) runs.emplace_back(path);
  render::Renderer renderer(backend);
  const bool overlay = options.figure == "outlines" || options.figure == "profiles";
  if (!overlay && runs.size() > 1) {
    throw InputError(
        fmt::format("--figure {} draws one run; {} were given (outlines and profiles overlay several)",
                    options.figure, runs.size()));
  }
  std::vector<std::string> files;
  auto report = [&](const render::WrittenFiles& written) {
    files.insert(files.end(), written.files.begin(), written.files.end());
  };
  render::SceneStyle style;
  if (options.figure == "frames") {
    const render::View view = render::parse_view(options.view);
    style.caption = runs.front().caption();
    report(render::write_frame_set(renderer, runs.front(), view, options.times, options.output,
                                   render::to_string(view), style, size));
  } else if (options.figure == "highspeed") {
    report(render::write_highspeed_sequence(renderer, runs.front(), options.output, style, size));
  } else if (options.figure == "setup") {
    report(render::write_setup_figures(renderer, runs.front(), options.output, style, size));
  } else if (options.figure == "contour") {
    report(write_contour_map(renderer, runs.front(), options.output, size));
  } else if (options.figure == "deposit") {
    style.caption = runs.front().caption();
    report(render::write_final_deposit(renderer, runs.front(), options.output, style, size));
  } else if (options.figure == "outlines") {
    report(
        write_chart(renderer, outline_chart(runs, options.alpha_radius), size, options.output, "outlines"));
  } else if (options.figure == "profiles") {
    report(write_chart(renderer, profile_chart(runs), size, options.output, "profiles"));
  } else {
    throw InputError(
        fmt::format("--figure {}: expected frames, highspeed, setup, deposit, contour, outlines or profiles",
                    options.figure));
  }
  for (const auto& file : files) fmt::print("{}\n", file);
  fmt::print(stderr, "debrislab render: {} files in {:.2f} s ({}, {})\n", files.size(),
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
             render::to_string(backend), renderer.gl_renderer());
}

}  // namespace

void add_render_command(CLI::App& parent, const GlobalOptions& /*global*/) {
  auto options = std::make_shared<RenderOptions>();
  CLI::App* command = parent.add_subcommand(
      "render",
      "Draw figures of run files off-screen (Mesa llvmpipe): frame sets in the side, top, high-speed, bin or "
      "geometry view, the high-speed sequence with an animation, the setup, the final deposit, plan outlines "
      "and side profiles of several runs");
  command->add_option("runs", options->runs, "run files (.h5)")->required()->check(CLI::ExistingFile);
  command->add_option("-o,--output", options->output, "output folder (created if missing)")->required();
  command->add_option("--figure", options->figure,
                      "frames (default), highspeed, setup, deposit, contour, outlines, profiles");
  command->add_option("--view", options->view,
                      "for --figure frames: side (default), top, highspeed, bin, geometry");
  command
      ->add_option("--times", options->times,
                   "for --figure frames: times in s (default 0.3,0.5,0.8,1.0,1.5,2.0)")
      ->delimiter(',');
  command->add_option("--size", options->size, "image size WIDTHxHEIGHT (default 1920x1080)");
  command->add_option("--gl-backend", options->backend,
                      "OpenGL context: egl (default, surfaceless) or osmesa");
  command
      ->add_option("--alpha-radius", options->alpha_radius,
                   "for --figure outlines: radius of the alpha shape's carving disc in m (default 0.05)")
      ->check(CLI::PositiveNumber);
  command->callback([options] { run_render(*options); });
}

}  // namespace debrislab::app
