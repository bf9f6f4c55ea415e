// debrislab render: figures from run files, drawn off-screen (no X server, no GPU).
//
//   debrislab render RUN.h5 --view side|top|highspeed|bin|geometry --times 0.3,0.5,... -o DIR
//   debrislab render RUN.h5 --figure highspeed -o DIR        numbered high-speed frames + animated PNG
//   debrislab render RUN.h5 --figure setup -o DIR            the bin before release, the geometry
//   debrislab render RUN.h5 --figure deposit -o DIR          the final deposit, side and top
//   debrislab render RUN.h5 --figure contour -o DIR          the deposit thickness as a contour map
//   debrislab render A.h5 B.h5 C.h5 --figure outlines -o DIR plan outlines overlaid (PNG, SVG and CSV)
//   debrislab render A.h5 B.h5 C.h5 --figure profiles -o DIR side profiles overlaid (PNG and SVG)
// The contour map, the outlines and the profiles draw the report's metrics (the deposit, its thickness grid,
// outline and profile as the report computes and states them); gradation curves and timing bars are drawn
// by the report.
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
#include "debrislab/report/metrics.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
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

/// The plan outlines of the runs' deposits, each the outer loop of its largest part: the report's outline
/// (report::plan_outline, whose area, length and width the report states), in the paper's plan axes (Fig.
/// 6), and its points in the lab frame as `directory`/outlines.csv.
render::LineChart outline_chart(const std::vector<render::RunInput>& runs, const std::string& directory) {
  render::LineChart chart{
      "Deposit outlines in plan", "along the outlet edge (m)", "from the outlet (m)", false, true, {}};
  std::string csv = "run,x_m,y_m\n";
  for (const auto& run : runs) {
    const report::RunMetrics metrics = deposit_metrics(run);
    const std::vector<report::Point2>* outer = metrics.outline.outer_loop();
    if (outer == nullptr) {
      fmt::print(stderr, "debrislab render: {}: no deposit in the valley, no outline\n", run.path());
      continue;
    }
    const sim::FlumeGeometry& flume = run.flume();
    render::Curve curve{run.caption(), {}, {}};
    for (std::size_t k = 0; k <= outer->size(); ++k) {  // closed: back to the first point
      const auto& p = (*outer)[k % outer->size()];
      curve.x.push_back(p[1] - flume.chute_centre_y);
      curve.y.push_back(p[0] - flume.outlet[0]);
      if (k < outer->size())
        csv += fmt::format("{},{:.17g},{:.17g}\n", report::csv_field(run.path()), p[0], p[1]);
    }
    chart.curves.push_back(std::move(curve));
  }
  std::filesystem::create_directories(directory);
  write_output_file((std::filesystem::path(directory) / "outlines.csv").string(), csv, "CSV table");
  return chart;
}

/// The deposit profiles along the chute centre line: the report's (report::centreline_profile), with the
/// valley's section under them.
render::LineChart profile_chart(const std::vector<render::RunInput>& runs) {
  render::LineChart chart{"Side profiles on the chute centre line", "x (m)", "z (m)", false, true, {}};
  bool valley = false;
  for (const auto& run : runs) {
    const report::Profile profile = deposit_metrics(run).profile;
    if (!valley) {
      chart.curves.push_back({"valley", profile.x, profile.valley_z});
      valley = true;
    }
    render::Curve curve{run.caption(), {}, {}};
    for (std::size_t k = 0; k < profile.x.size(); ++k) {
      if (std::isnan(profile.surface_z[k])) continue;
      curve.x.push_back(profile.x[k]);
      curve.y.push_back(profile.surface_z[k]);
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
  // The output folder first: a folder that cannot be made is named before any frame is looked for.
  std::filesystem::create_directories(options.output);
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
    report(write_chart(renderer, outline_chart(runs, options.output), size, options.output, "outlines"));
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
  command->callback([options] { run_render(*options); });
}

}  // namespace debrislab::app
