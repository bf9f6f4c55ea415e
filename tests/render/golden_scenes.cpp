#include "golden_scenes.hpp"

#include <fmt/format.h>

#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/error.hpp"

namespace debrislab::render::golden {

Image render_scene(Renderer& renderer, const std::string& scene, const std::string& view_name) {
  const FlumeGeometry lab = synthetic::paper_flume();
  SceneStyle style;
  if (scene == "flow") {
    const auto particles = synthetic::chute_flow(lab, 400, 0.3, 2.4, 0.008, 0.06, 7, 0.5);
    return renderer.render_view(particles, synthetic::lab_flume(lab, false), &lab, parse_view(view_name),
                                style, golden_size);
  }
  if (scene == "bin") {
    const auto particles = synthetic::bin_fill(lab, 300, 0.01, 0.06, 3);
    return renderer.render_view(particles, synthetic::lab_flume(lab, true), &lab, parse_view(view_name),
                                style, golden_size);
  }
  if (scene == "deposit") {
    const auto particles = synthetic::valley_deposit(lab, 400, 0.008, 0.06, 5, 2.0);
    return renderer.render_view(particles, synthetic::lab_flume(lab, false), &lab, parse_view(view_name),
                                style, golden_size);
  }
  if (scene == "flume") {
    style.show_time = false;
    style.show_legend = false;
    return renderer.render_view(ParticleSet{}, synthetic::lab_flume(lab, true), &lab, parse_view(view_name),
                                style, golden_size);
  }
  throw InputError(fmt::format(
      "golden scene {}: unknown (flow, bin, deposit, flume; the charts' are the report's)", scene));
}

}  // namespace debrislab::render::golden
