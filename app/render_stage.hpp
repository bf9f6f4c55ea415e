// The render stage as `lab` and `demo` use it: the figure set of one run, in the layout the report reads
// (report::collect_figures).
#pragma once

#include <string>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"

namespace debrislab::app {

struct FigureSetOptions {
  render::GlBackend backend = render::GlBackend::egl;
  render::ImageSize size{1280, 720};           ///< frame sets, setup and deposit
  render::ImageSize highspeed_size{640, 360};  ///< every high-speed frame (hundreds of them)
};

/// Renders into `directory`: the side, top and high-speed views at the paper's times (Fig. 3, 4, 11), the
/// bin before release and the geometry (Fig. 9, 10), the final deposit side and top (Fig. 4, 12) and as a
/// glTF model, and the
/// high-speed sequence with its animation in `directory`/highspeed. Returns the number of files written.
/// The maps and charts of the deposit (Fig. 5-8) are the report's (report/charts.hpp).
std::size_t render_figure_set(const std::string& run_path, const std::string& directory,
                              const FigureSetOptions& options);

}  // namespace debrislab::app
