// Figure sets written to a folder: frames at chosen times, the high-speed sequence with its animation,
// the bin before release, the geometry and the final deposit. PNG encoding overlaps the next render.
#pragma once

#include <string>
#include <vector>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/run_input.hpp"

namespace debrislab::render {

/// The paper's frame times (Fig. 3, 11).
inline const std::vector<double> paper_frame_times = {0.3, 0.5, 0.8, 1.0, 1.5, 2.0};

/// What a figure set wrote and how long it took.
struct WrittenFiles {
  std::vector<std::string> files;
  double seconds = 0.0;
};

/// One PNG of the frame of each time, `<prefix>_t<the frame's time in ms>.png` in `directory`; InputError
/// naming the nearest frames for a time the run has no frame of (RunInput::particles_at), before any is
/// drawn. The side and top views of a lab run follow the debris: one camera for all the frames, framed on the
/// valley and on what the frames' particles cover (unless `style.frame` says otherwise).
WrittenFiles write_frame_set(Renderer& renderer, const RunInput& run, View view,
                             const std::vector<double>& times, const std::string& directory,
                             const std::string& prefix, const SceneStyle& style, ImageSize size);

/// "<png's stem>.txt" beside a figure: its caption, one line, which the report shows under it.
void write_caption(const std::string& png_path, const std::string& caption);

/// A figure panel as the paper's Fig. 3 and 11: the frames of `times` (write_frame_set, into
/// `directory`/frames) three to a row at half their size in `directory`/`<prefix>_panel.png`, each stamped
/// with its time, and its caption: "<what> at t = 0.3, 0.5, ... s" and the run's caption.
WrittenFiles write_frame_panel(Renderer& renderer, const RunInput& run, View view,
                               const std::vector<double>& times, const std::string& directory,
                               const std::string& prefix, const std::string& what, const SceneStyle& style,
                               ImageSize size);

/// The high-speed animation's playback rate: the 179 frames per second of the paper's camera slowed down
/// about 18 times, so that the flow can be followed by eye (the report shows this animation).
inline constexpr double highspeed_playback_fps = 10.0;

/// Every high-speed frame as `highspeed_00000.png`... and `highspeed.apng.png`, an animated PNG that
/// browsers play (at `frames_per_second`). Throws InputError when the run has no high-speed frames.
WrittenFiles write_highspeed_sequence(Renderer& renderer, const RunInput& run, const std::string& directory,
                                      const SceneStyle& style, ImageSize size,
                                      double frames_per_second = highspeed_playback_fps);

/// The bin before release (first regular frame, gate in place) and the geometry (walls only).
WrittenFiles write_setup_figures(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, ImageSize size);

/// The last frame in the side and the top view: `deposit_side.png` (the valley's cross-section),
/// `deposit_top.png` (framed on the deposit along the valley).
WrittenFiles write_final_deposit(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, ImageSize size);

/// Spheres a deposit model holds at most: about 16 MB of glTF, which a browser opens in a few seconds.
inline constexpr std::size_t deposit_model_spheres = 30000;

/// The last frame as a glTF model, `deposit.gltf` (Renderer::write_model, at most `max_spheres`, the
/// largest), with its caption (which says when the smallest spheres are left out).
WrittenFiles write_deposit_model(Renderer& renderer, const RunInput& run, const std::string& directory,
                                 const SceneStyle& style, std::size_t max_spheres = deposit_model_spheres);

}  // namespace debrislab::render
