// The render stage as `lab` and `demo` use it: the figure set of one run, in the layout the report reads
// (report::collect_figures).
#pragma once

#include <string>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/report/metrics.hpp"

namespace debrislab::app {

struct FigureSetOptions {
  render::GlBackend backend = render::GlBackend::egl;
  render::ImageSize size{1280, 720};           ///< frame sets, setup and deposit
  render::ImageSize highspeed_size{640, 360};  ///< every high-speed frame (hundreds of them)
};

/// Renders into `directory`: the side, top and high-speed views at the paper's times (Fig. 3, 4, 11), the
/// bin before release and the geometry (Fig. 9, 10), the final deposit side and top (Fig. 4, 12), the
/// deposit thickness as a contour map (Fig. 7a, from the report's metrics), and the
/// high-speed sequence with its animation in `directory`/highspeed. Returns the number of files written.
std::size_t render_figure_set(const std::string& run_path, const std::string& directory,
                              const FigureSetOptions& options);

/// The report's metrics of a lab run (its deposit, thickness grid, outline and profile): what the deposit
/// figures draw. InputError when the run is not a lab run.
report::RunMetrics deposit_metrics(const render::RunInput& run);

/// The deposit thickness of the run's last frame (the report's deposit selection and grid) as a contour map
/// with labelled isolines, `directory`/contour_map.png (Fig. 7a); nothing when no deposit lies in the valley.
render::WrittenFiles write_contour_map(render::Renderer& renderer, const render::RunInput& run,
                                       const std::string& directory, render::ImageSize size);

}  // namespace debrislab::app
