// The small deterministic scenes of the golden-image tests (a few hundred seeded spheres, 480 x 270).
#pragma once

#include <string>

#include "debrislab/render/renderer.hpp"

namespace debrislab::render::golden {

/// The fixed resolution of every golden image.
inline constexpr ImageSize golden_size{480, 270};

/// Renders scene `scene` (flow, bin, deposit, flume, thickness, outlines, profiles, gradation, timing)
/// in `view` (a View name, or "plan" / "chart" for maps and plots). Throws InputError for unknown names.
Image render_scene(Renderer& renderer, const std::string& scene, const std::string& view);

/// The line charts of the golden scenes "outlines", "profiles" and "gradation".
LineChart golden_line_chart(const std::string& scene);
/// The bar chart of the golden scene "timing".
BarChart golden_bar_chart();

}  // namespace debrislab::render::golden
