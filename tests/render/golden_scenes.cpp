#include "golden_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "debrislab/render/synthetic.hpp"
#include "debrislab/report/metrics.hpp"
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

/// A synthetic deposit as the report's metrics read it: at rest, over the valley.
report::RunInput as_report_run(const FlumeGeometry& lab, const ParticleSet& deposit) {
  report::RunInput run;
  run.geometry = report::LabGeometry::with_flume(lab);
  for (std::size_t i = 0; i < deposit.position.size(); ++i) {
    run.particles.radius.push_back(deposit.radius[i]);
    run.particles.density.push_back(2650.0);
    run.final.position.push_back({deposit.position[i][0], deposit.position[i][1], deposit.position[i][2]});
    run.final.velocity.push_back({0.0, 0.0, 0.0});
  }
  return run;
}

std::vector<std::size_t> everything(const report::RunInput& run) {
  std::vector<std::size_t> all(run.particles.radius.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return all;
}

LineChart outlines_chart(const FlumeGeometry& lab) {
  // The paper's plan axes (Fig. 6): along the chute outlet edge, and along the chute centre line from it;
  // the outline is the report's (report::plan_outline), the outer loop of each deposit.
  LineChart chart{
      "Deposit outlines in plan", "along the outlet edge (m)", "from the outlet (m)", false, true, {}};
  const auto deposits = three_deposits(lab);
  for (std::size_t k = 0; k < deposits.size(); ++k) {
    const report::RunInput run = as_report_run(lab, deposits[k]);
    const report::PlanOutline outline = report::plan_outline(run.particles, run.final, everything(run), 0.08);
    if (outline.outer_loop() == nullptr) continue;
    const auto& outer = *outline.outer_loop();
    Curve curve{gradation_names[k], {}, {}};
    for (std::size_t i = 0; i <= outer.size(); ++i) {  // closed
      curve.x.push_back(outer[i % outer.size()][1] - lab.chute_centre_y);
      curve.y.push_back(outer[i % outer.size()][0] - lab.outlet[0]);
    }
    chart.curves.push_back(curve);
  }
  return chart;
}

LineChart profiles_chart(const FlumeGeometry& lab) {
  // The report's profile (report::centreline_profile) of each deposit, over the valley's section.
  LineChart chart{"Side profiles on the chute centre line", "x (m)", "z (m)", false, true, {}};
  const auto deposits = three_deposits(lab);
  for (std::size_t k = 0; k < deposits.size(); ++k) {
    const report::RunInput run = as_report_run(lab, deposits[k]);
    const report::Profile profile =
        report::centreline_profile(run.geometry, run.particles, run.final, everything(run));
    if (k == 0) chart.curves.push_back({"valley", profile.x, profile.valley_z});
    Curve curve{gradation_names[k], {}, {}};
    for (std::size_t i = 0; i < profile.x.size(); ++i) {
      if (std::isnan(profile.surface_z[i])) continue;
      curve.x.push_back(profile.x[i]);
      curve.y.push_back(profile.surface_z[i]);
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
