#include "golden_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/error.hpp"

namespace debrislab::render::golden {
namespace {

/// Three synthetic deposits standing in for three gradations: shifted towards the opposite bank in turn.
std::vector<ParticleSet> three_deposits(const FlumeGeometry& lab) {
  std::vector<ParticleSet> deposits;
  for (int k = 0; k < 3; ++k) {
    ParticleSet set = synthetic::valley_deposit(lab, 400, 0.008, 0.06, 11 + k, 2.0);
    for (auto& p : set.position) {
      p[0] = std::min(p[0] + 0.05 * k, lab.valley_depth);
      p[1] = lab.chute_centre_y + (p[1] - lab.chute_centre_y) * (1.0 - 0.15 * k);
      p[2] = std::abs(p[0]) + (p[2] - std::abs(p[0])) * (1.0 - 0.2 * k);
    }
    deposits.push_back(std::move(set));
  }
  return deposits;
}

const std::array<const char*, 3> gradation_names = {"mainly fine", "even", "mainly coarse"};

LineChart outlines_chart(const FlumeGeometry& lab) {
  // The paper's plan axes (Fig. 6): along the chute outlet edge, and along the chute centre line from it.
  LineChart chart{
      "Deposit outlines in plan", "along the outlet edge (m)", "from the outlet (m)", false, true, {}};
  const auto deposits = three_deposits(lab);
  for (std::size_t k = 0; k < deposits.size(); ++k) {
    std::vector<Point2> plan;
    for (const auto& p : deposits[k].position)
      plan.push_back({p[1] - lab.chute_centre_y, p[0] + lab.valley_depth});
    const auto polygons = plan_outline(plan, 0.08);
    if (polygons.empty()) continue;
    Curve curve{gradation_names[k], {}, {}};
    for (const auto& point : polygons.front()) {
      curve.x.push_back(point[0]);
      curve.y.push_back(point[1]);
    }
    curve.x.push_back(polygons.front().front()[0]);  // close the loop
    curve.y.push_back(polygons.front().front()[1]);
    chart.curves.push_back(curve);
  }
  return chart;
}

LineChart profiles_chart(const FlumeGeometry& lab) {
  LineChart chart{"Side profiles on the chute centre line", "x (m)", "z (m)", false, true, {}};
  const double d = lab.valley_depth;
  chart.curves.push_back({"valley", {-d - 0.1, -d, 0.0, d, d + 0.1}, {d, d, 0.0, d, d}});
  const auto deposits = three_deposits(lab);
  for (std::size_t k = 0; k < deposits.size(); ++k) {
    // Highest sphere top in 2 cm bins of x within 10 cm of the centre line.
    std::map<int, double> top;
    for (std::size_t i = 0; i < deposits[k].position.size(); ++i) {
      const auto& p = deposits[k].position[i];
      if (std::abs(p[1] - lab.chute_centre_y) > 0.1) continue;
      const int bin = static_cast<int>(std::floor(p[0] / 0.02));
      top[bin] = std::max(top.count(bin) != 0 ? top[bin] : 0.0, p[2] + deposits[k].radius[i]);
    }
    Curve curve{gradation_names[k], {}, {}};
    for (const auto& [bin, z] : top) {
      curve.x.push_back((bin + 0.5) * 0.02);
      curve.y.push_back(z);
    }
    chart.curves.push_back(curve);
  }
  return chart;
}

LineChart gradation_chart() {
  // The three target curves: mass passing P(d) = s^n with s the log position of d in [4, 60] mm.
  LineChart chart{"Gradation curves", "d (mm)", "mass passing (%)", true, false, {}};
  const std::array<double, 3> exponents = {0.5, 1.0, 2.0};
  for (std::size_t k = 0; k < exponents.size(); ++k) {
    Curve target{fmt::format("{} (target)", gradation_names[k]), {}, {}};
    for (int i = 0; i <= 40; ++i) {
      const double s = i / 40.0;
      target.x.push_back(4.0 * std::pow(15.0, s));
      target.y.push_back(100.0 * std::pow(s, exponents[k]));
    }
    chart.curves.push_back(target);
  }
  return chart;
}

BarChart timing_chart() {
  return {"Times of entering the valley and completing accumulation",
          "t (s)",
          {"mainly fine", "even", "mainly coarse"},
          {"entering the valley", "accumulation complete"},
          {{0.86, 0.80, 0.72}, {2.25, 2.0, 1.8}}};
}

}  // namespace

LineChart golden_line_chart(const std::string& scene) {
  const FlumeGeometry lab = synthetic::paper_flume();
  if (scene == "outlines") return outlines_chart(lab);
  if (scene == "profiles") return profiles_chart(lab);
  if (scene == "gradation") return gradation_chart();
  throw InputError(fmt::format("golden chart {}: unknown (outlines, profiles, gradation)", scene));
}

BarChart golden_bar_chart() {
  return timing_chart();
}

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
  if (scene == "thickness") {
    ContourMapStyle map_style;
    map_style.title = "Deposit thickness";
    return renderer.render_contour_map(synthetic::mound_thickness(lab, 0.01), lab, map_style, golden_size);
  }
  if (scene == "timing") return renderer.render_chart(golden_bar_chart(), golden_size);
  if (scene == "outlines" || scene == "profiles" || scene == "gradation") {
    return renderer.render_chart(golden_line_chart(scene), golden_size);
  }
  throw InputError(
      fmt::format("golden scene {}: unknown (flow, bin, deposit, flume, thickness, outlines, profiles, "
                  "gradation, timing)",
                  scene));
}

}  // namespace debrislab::render::golden
