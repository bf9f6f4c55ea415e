// The small deterministic scenes of the golden-image tests (a few hundred seeded spheres, 480 x 270).
#pragma once

#include <string>

#include "debrislab/render/renderer.hpp"

namespace debrislab::render::golden {

/// The fixed resolution of every golden image.
inline constexpr ImageSize golden_size{480, 270};

/// Renders scene `scene` (flow, bin, deposit, flume) in `view` (a View name). Throws InputError for unknown
/// names. The charts' goldens are the report's (tests/report/chart_golden.cpp).
Image render_scene(Renderer& renderer, const std::string& scene, const std::string& view);

}  // namespace debrislab::render::golden
