#include "render_stage.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "debrislab/render/image.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/sim/run_file.hpp"
#include "run_stage.hpp"

namespace debrislab::app {

std::size_t render_figure_set(const std::string& run_path, const std::string& directory,
                              const FigureSetOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const render::RunInput run(run_path);
  render::Renderer renderer(options.backend);
  render::SceneStyle style;
  style.caption = run.caption();
  // The colour map spans the run's own diameters (a scaled scene has larger ones).
  const runfile::Reader reader(run_path);
  warn_unknown_parameters(reader);
  const std::vector<double> radius = reader.particles().radius;
  if (!radius.empty()) {
    const auto [smallest, largest] = std::minmax_element(radius.begin(), radius.end());
    style.min_diameter_mm = 2e3 * *smallest;
    style.max_diameter_mm = std::max(2e3 * *largest, style.min_diameter_mm * 1.01);
  }
  std::filesystem::create_directories(directory);
  std::size_t files = 0;
  const auto count = [&](const render::WrittenFiles& written) { files += written.files.size(); };
  // File names sort in the report's order; each figure's caption is in the .txt beside it. The paper's
  // frame times the run did not reach (a scene whose high-speed window ends earlier) are left out and named.
  const std::vector<double> frame_times = run.frame_times(render::FrameStream::regular);
  std::vector<double> times;
  for (double t : render::paper_frame_times) {
    if (!frame_times.empty() && t <= frame_times.back() + 0.5 * reader.header().time_step) times.push_back(t);
  }
  if (times.size() < render::paper_frame_times.size()) {
    fmt::print("frames          the run ends at t = {:.3g} s: no frames for the paper's times after it\n",
               frame_times.empty() ? 0.0 : frame_times.back());
  }
  count(render::write_setup_figures(renderer, run, directory, style, options.size));
  count(render::write_frame_panel(renderer, run, render::View::side, times, directory, "1-side",
                                  "Side view along the valley", style, options.size));
  count(render::write_frame_panel(renderer, run, render::View::top, times, directory, "2-top", "Top view",
                                  style, options.size));
  count(render::write_frame_panel(renderer, run, render::View::highspeed, times, directory, "3-highspeed",
                                  "The chute through its side wall (the high-speed camera's view)", style,
                                  options.size));
  count(render::write_final_deposit(renderer, run, directory, style, options.size));
  count(render::write_deposit_model(renderer, run, directory, style));
  if (!run.frame_times(render::FrameStream::highspeed).empty()) {
    count(render::write_highspeed_sequence(renderer, run,
                                           (std::filesystem::path(directory) / "highspeed").string(), style,
                                           options.highspeed_size));
  }
  fmt::print("rendered {} files into {} in {:.1f} s ({})\n", files, directory,
             std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
             renderer.gl_renderer());
  std::fflush(stdout);
  return files;
}

}  // namespace debrislab::app
