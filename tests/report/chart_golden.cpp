// One golden-image test of a chart: draws one of the report's charts (report/charts.hpp) of a small
// deterministic input and compares its PNG with golden/<name>.png (tests/render/README.md gives the
// protocol). Registered per image by debrislab_golden_test() in tests/CMakeLists.txt.
//
//   chart_golden --chart thickness|outlines|profiles|gradation|timing|spread --golden PATH --output DIR
//   [--threshold T]
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "debrislab/render/synthetic.hpp"
#include "debrislab/report/charts.hpp"
#include "debrislab/report/metrics.hpp"
#include "debrislab/sim/error.hpp"
#include "support/golden_main.hpp"

namespace {

using namespace debrislab;
using render::FlumeGeometry;

constexpr int kWidth = 800;
constexpr int kHeight = 400;

/// Three synthetic deposits standing in for three gradations: shifted towards the opposite bank in turn.
std::vector<render::ParticleSet> three_deposits(const FlumeGeometry& lab) {
  std::vector<render::ParticleSet> deposits;
  for (int k = 0; k < 3; ++k) {
    render::ParticleSet set = render::synthetic::valley_deposit(lab, 400, 0.008, 0.06, 11 + k, 2.0);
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
report::RunInput as_report_run(const FlumeGeometry& lab, const render::ParticleSet& deposit) {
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

/// A smooth mound with a lobe towards the opposite bank, on the report's grid over the valley.
report::ThicknessGrid mound_thickness(const FlumeGeometry& lab, double cell) {
  report::ThicknessGrid grid;
  grid.x0 = -lab.crest_half_width;
  grid.y0 = 0.0;
  grid.cell = cell;
  grid.nx = static_cast<int>(std::lround(2.0 * lab.crest_half_width / cell));
  grid.ny = static_cast<int>(std::lround(lab.valley_length / cell));
  grid.thickness.assign(static_cast<std::size_t>(grid.nx) * grid.ny, std::nan(""));
  for (int iy = 0; iy < grid.ny; ++iy) {
    for (int ix = 0; ix < grid.nx; ++ix) {
      const double x = grid.x_centre(ix);
      const double y = grid.y_centre(iy) - lab.chute_centre_y;
      const double main = 0.12 * std::exp(-std::pow((x - 0.02) / 0.16, 2) - std::pow(y / 0.35, 2));
      const double lobe = 0.05 * std::exp(-std::pow((x - 0.2) / 0.07, 2) - std::pow((y - 0.15) / 0.2, 2));
      const double h = main + lobe - 0.01;
      if (h > 0.0) grid.thickness[static_cast<std::size_t>(iy) * grid.nx + ix] = h;
    }
  }
  return grid;
}

report::Figure draw(const std::string& chart, const std::string& stem) {
  const FlumeGeometry lab = render::synthetic::paper_flume();
  if (chart == "thickness") {
    return report::draw_thickness_map(mound_thickness(lab, 0.01), report::LabGeometry::with_flume(lab),
                                      "Deposit thickness", stem, kWidth, kHeight);
  }
  if (chart == "outlines" || chart == "profiles") {
    report::LineChart outlines{
        "Deposit outlines in plan", "along the outlet edge (m)", "from the outlet (m)", {}, {}, false, true};
    report::LineChart profiles{
        "Side profiles on the chute centre line", "x (m)", "z (m)", {}, {}, false, true};
    const auto deposits = three_deposits(lab);
    for (std::size_t k = 0; k < deposits.size(); ++k) {
      const report::RunInput run = as_report_run(lab, deposits[k]);
      const report::PlanOutline outline =
          report::plan_outline(run.particles, run.final, everything(run), 0.08);
      if (const auto* outer = outline.outer_loop()) {
        report::Series curve{gradation_names[k], {}, {}, true};
        for (const auto& p : *outer) {
          curve.x.push_back(p[1] - lab.chute_centre_y);
          curve.y.push_back(p[0] - lab.outlet[0]);
        }
        outlines.series.push_back(curve);
      }
      const report::Profile profile =
          report::centreline_profile(run.geometry, run.particles, run.final, everything(run));
      if (k == 0) profiles.guides.push_back({"valley", profile.x, profile.valley_z});
      profiles.series.push_back({gradation_names[k], profile.x, profile.surface_z});
    }
    return report::draw_line_chart(chart == "outlines" ? outlines : profiles, stem, kWidth, kHeight);
  }
  if (chart == "gradation") {
    // Three target curves: mass passing P(d) = s^n with s the log position of d in [4, 60] mm.
    report::LineChart curves{"Gradation curves", "d (mm)", "mass passing (%)", {}, {}, true, false};
    for (const double n : {0.5, 1.0, 2.0}) {
      report::Series target{fmt::format("P = s^{:g}", n), {}, {}};
      for (int i = 0; i <= 40; ++i) {
        target.x.push_back(4.0 * std::pow(15.0, i / 40.0));
        target.y.push_back(100.0 * std::pow(i / 40.0, n));
      }
      curves.series.push_back(target);
    }
    return report::draw_line_chart(curves, stem, kWidth, kHeight);
  }
  if (chart == "timing") {
    const report::BarChart bars{"Times of entering the valley and completing accumulation",
                                "t (s)",
                                {"mainly fine", "even", "mainly coarse"},
                                {"entering the valley", "accumulation complete"},
                                {{0.86, 0.80, 0.72}, {2.25, 2.0, 1.8}}};
    return report::draw_bar_chart(bars, stem, kWidth, kHeight);
  }
  if (chart == "spread") {
    // Six groups of three seeds: a metric rising with coarseness, the 60 deg groups higher and one 50 deg
    // group (even) without a value in its second seed.
    std::vector<report::GroupMetrics> groups;
    const report::Gradation gradations[] = {report::Gradation::fine, report::Gradation::even,
                                            report::Gradation::coarse};
    for (const double angle : {50.0, 60.0}) {
      for (int c = 0; c < 3; ++c) {
        report::GroupMetrics g;
        g.start_angle_deg = angle;
        g.gradation = gradations[c];
        g.replicates = 3;
        std::vector<double> seeds;
        for (int s = 0; s < 3; ++s)
          seeds.push_back(0.30 + 0.01 * c + 0.004 * (angle - 50.0) / 10 + 0.003 * (s - 1));
        if (angle == 50.0 && c == 1) seeds[1] = std::nan("");
        g.samples["centroid_x_m"] = seeds;
        double sum = 0.0;
        int n = 0;
        for (const double v : seeds) {
          if (std::isfinite(v)) sum += v, ++n;
        }
        g.values["centroid_x_m"] = sum / n;
        groups.push_back(g);
      }
    }
    return report::draw_group_spread_chart(groups, "centroid_x_m", "C7: centroid x over the seeds",
                                           "centroid x (m)", stem, kWidth, kHeight);
  }
  throw InputError(fmt::format(
      "golden chart {}: unknown (thickness, outlines, profiles, gradation, timing, spread)", chart));
}

}  // namespace

int main(int argc, char** argv) {
  return debrislab::test::golden_main(
      argc, argv, "chart_golden", {{"--chart", ""}}, [](const std::map<std::string, std::string>& options) {
        const std::string stem =
            (std::filesystem::path(options.at("--output")) / (options.at("--chart") + "-chart")).string();
        return render::read_png(draw(options.at("--chart"), stem).png_path);
      });
}
