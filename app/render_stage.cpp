#include "render_stage.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::app {

std::size_t render_figure_set(const std::string& run_path, const std::string& directory,
                              const FigureSetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const render::RunInput run(run_path);
  render::Renderer renderer(options.backend);
  render::SceneStyle style;
  style.caption = run.caption();
  // The colour map spans the run's own diameters (a scaled scene has larger ones).
  const std::vector<double> radius = runfile::Reader(run_path).particles().radius;
  if (!radius.empty()) {
    const auto [smallest, largest] = std::minmax_element(radius.begin(), radius.end());
    style.min_diameter_mm = 2e3 * *smallest;
    style.max_diameter_mm = std::max(2e3 * *largest, style.min_diameter_mm * 1.01);
  }
  std::filesystem::create_directories(directory);
  std::size_t files = 0;
  const auto count = [&](const render::WrittenFiles& written) { files += written.files.size(); };
  // File names sort in the report's order; captions come from them ("1-side_t0300" -> "side t0300").
  count(render::write_setup_figures(renderer, run, directory, style, options.size));
  count(render::write_frame_set(renderer, run, render::View::side, render::paper_frame_times, directory, "1-side",
                                style, options.size));
  count(render::write_frame_set(renderer, run, render::View::top, render::paper_frame_times, directory, "2-top",
                                style, options.size));
  count(render::write_frame_set(renderer, run, render::View::highspeed, render::paper_frame_times, directory,
                                "3-highspeed", style, options.size));
  count(render::write_final_deposit(renderer, run, directory, style, options.size));
  if (!run.frame_times(render::FrameStream::highspeed).empty()) {
    count(render::write_highspeed_sequence(renderer, run, (std::filesystem::path(directory) / "highspeed").string(),
                                           style, options.highspeed_size));
  }
  fmt::print("rendered {} files into {} in {:.1f} s ({})\n", files, directory,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), renderer.gl_renderer());
  std::fflush(stdout);
  return files;
}

}  // namespace debrislab::app
