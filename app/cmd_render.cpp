// debrislab render: figures from run files, drawn off-screen (no X server, no GPU).
//
//   debrislab render RUN.h5 --view side|top|highspeed|bin|geometry --times 0.3,0.5,... -o DIR
//   debrislab render RUN.h5 --figure highspeed -o DIR        numbered high-speed frames + animated PNG
//   debrislab render RUN.h5 --figure setup -o DIR            the bin before release, the geometry
//   debrislab render RUN.h5 --figure deposit -o DIR          the final deposit, side and top
//   debrislab render RUN.h5 --figure model -o DIR            the final deposit as a glTF model (deposit.gltf)
//   debrislab render RUN.h5 --figure contour -o DIR          the deposit thickness, contour map (PNG, SVG)
//   debrislab render A.h5 B.h5 C.h5 --figure outlines -o DIR plan outlines overlaid (PNG, SVG and CSV)
//   debrislab render A.h5 B.h5 C.h5 --figure profiles -o DIR side profiles overlaid (PNG and SVG)
// The contour map, the outlines and the profiles are the report's charts (report/charts.hpp) of the report's
// metrics (the deposit, its thickness grid, outline and profile as the report computes and states them):
// `--size` sets the pixels of a view, `--dpi` the resolution of a chart.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"
#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/report/charts.hpp"
#include "debrislab/report/metrics.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/report/run_input.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "debrislab/sim/run_file.hpp"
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
  double dpi = report::kScreenDpi;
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

/// A lab run as the report reads it: its lab geometry and its metrics (the deposit, its thickness grid,
/// outline and profile), what the deposit figures draw. InputError when the run is not a lab run.
struct DepositReading {
  report::LabGeometry geometry;
  report::RunMetrics metrics;
};

DepositReading read_deposit(const render::RunInput& run) {
  run.flume();  // a lab run, or the error that says the figure is for lab runs only
  const runfile::Reader reader(run.path());
  const report::RunInput input = report::read_run_input(reader, run.path());
  return {input.geometry, report::compute_metrics(input)};
}

render::WrittenFiles written(const report::Figure& figure) {
  return {{figure.png_path, figure.vector_path}, 0.0};
}

/// The deposit thickness of the run's last frame as the report's contour map, `directory`/contour_map.png
/// and .svg (Fig. 7a) with its caption; nothing when no deposit lies in the valley.
render::WrittenFiles write_contour_map(const render::RunInput& run, const std::string& directory,
                                       double dpi) {
  const DepositReading deposit = read_deposit(run);
  const report::ThicknessGrid& grid = deposit.metrics.thickness;
  if (std::none_of(grid.thickness.begin(), grid.thickness.end(), [](double t) { return t > 0.0; })) {
    fmt::print(stderr, "debrislab render: {}: no deposit in the valley, no contour map\n", run.path());
    return {};
  }
  const std::string stem = (std::filesystem::path(directory) / "contour_map").string();
  const report::Figure figure =
      report::draw_thickness_map(grid, deposit.geometry, run.caption(), stem, 1000, 420, dpi);
  render::write_caption(stem + ".png", figure.caption);
  return written(figure);
}

/// The plan outlines of the runs' deposits, each the outer loop of its largest part: the report's outline
/// (report::plan_outline, whose area, length and width the report states), in the paper's plan axes (Fig.
/// 6), and its points in the lab frame as `directory`/outlines.csv.
report::LineChart outline_chart(const std::vector<render::RunInput>& runs, const std::string& directory) {
  report::LineChart chart{"Deposit outlines in plan",
                          "along the outlet edge, y - chute centre (m)",
                          "from the outlet, x - outlet x (m)",
                          {},
                          {},
                          false,
                          true};
  std::string csv = "run,x_m,y_m\n";
  for (const auto& run : runs) {
    const report::RunMetrics metrics = read_deposit(run).metrics;
    const std::vector<report::Point2>* outer = metrics.outline.outer_loop();
    if (outer == nullptr) {
      fmt::print(stderr, "debrislab render: {}: no deposit in the valley, no outline\n", run.path());
      continue;
    }
    const sim::FlumeGeometry& flume = run.flume();
    report::Series curve{run.caption(), {}, {}, true};
    for (std::size_t k = 0; k <= outer->size(); ++k) {  // closed: back to the first point
      const auto& p = (*outer)[k % outer->size()];
      curve.x.push_back(p[1] - flume.chute_centre_y);
      curve.y.push_back(p[0] - flume.outlet[0]);
      if (k < outer->size())
        csv += fmt::format("{},{:.17g},{:.17g}\n", report::csv_field(run.path()), p[0], p[1]);
    }
    chart.series.push_back(std::move(curve));
  }
  std::filesystem::create_directories(directory);
  write_output_file((std::filesystem::path(directory) / "outlines.csv").string(), csv, "CSV table");
  return chart;
}

/// The deposit profiles along the chute centre line: the report's (report::centreline_profile), with the
/// valley's section under them.
report::LineChart profile_chart(const std::vector<render::RunInput>& runs) {
  report::LineChart chart{
      "Side profiles on the chute centre line", "x across the valley (m)", "z (m)", {}, {}, false, true};
  for (const auto& run : runs) {
    const report::Profile profile = read_deposit(run).metrics.profile;
    if (chart.guides.empty()) chart.guides.push_back({"valley", profile.x, profile.valley_z});
    chart.series.push_back({run.caption(), profile.x, profile.surface_z});  // NaN: no deposit, a gap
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
    report(write_contour_map(runs.front(), options.output, options.dpi));
  } else if (options.figure == "deposit") {
    style.caption = runs.front().caption();
    report(render::write_final_deposit(renderer, runs.front(), options.output, style, size));
  } else if (options.figure == "model") {
    style.caption = runs.front().caption();
    report(render::write_deposit_model(renderer, runs.front(), options.output, style));
  } else if (options.figure == "outlines") {
    const std::string stem = (std::filesystem::path(options.output) / "outlines").string();
    report(
        written(report::draw_line_chart(outline_chart(runs, options.output), stem, 1000, 520, options.dpi)));
  } else if (options.figure == "profiles") {
    const std::string stem = (std::filesystem::path(options.output) / "profiles").string();
    report(written(report::draw_line_chart(profile_chart(runs), stem, 1000, 460, options.dpi)));
  } else {
    throw InputError(fmt::format(
        "--figure {}: expected frames, highspeed, setup, deposit, model, contour, outlines or profiles",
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
                      "frames (default), highspeed, setup, deposit, model, contour, outlines, profiles");
  command->add_option("--view", options->view,
                      "for --figure frames: side (default), top, highspeed, bin, geometry");
  command
      ->add_option("--times", options->times,
                   "for --figure frames: times in s (default 0.3,0.5,0.8,1.0,1.5,2.0)")
      ->delimiter(',');
  command->add_option("--size", options->size, "image size of a view, WIDTHxHEIGHT (default 1920x1080)");
  command
      ->add_option("--dpi", options->dpi,
                   "resolution of a chart's PNG (contour, outlines, profiles; default 96, the SVG is vector)")
      ->check(CLI::Range(24.0, 1200.0));
  command->add_option("--gl-backend", options->backend,
                      "OpenGL context: egl (default, surfaceless) or osmesa");
  command->callback([options] { run_render(*options); });
}

}  // namespace debrislab::app
