// Metrics on synthetic deposits whose answers are known.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "debrislab/report/metrics.hpp"
#include "synthetic.hpp"

using namespace debrislab::report;
using debrislab::report::testing::add_particle;
using debrislab::report::testing::empty_run;
using debrislab::report::testing::fill_lattice;
using debrislab::report::testing::paper_geometry;
using debrislab::report::testing::paper_parameters;

namespace {
// The resolution compute_metrics gave metric `id`.
double resolution(const RunMetrics& m, const std::string& id) {
  for (const Metric& metric : m.metrics) {
    if (metric.id == id) return metric.resolution;
  }
  FAIL("metric " << id << " missing");
  return 0.0;
}
}  // namespace

TEST_CASE("lab geometry: the paper's valley and the release top", "[report][metrics]") {
  const LabGeometry g = paper_geometry();
  CHECK(g.crest_half_width() == Approx(0.32).epsilon(1e-12));
  CHECK(g.surface_z(0.0) == 0.0);
  CHECK(g.surface_z(-0.1) == Approx(0.1).epsilon(1e-12));
  CHECK(g.surface_z(0.5) == Approx(0.32).epsilon(1e-12));
  // Outlet (-0.32, 0.32) + 2.0 m at 40 deg + 0.6 m at 60 deg + 0.3 m normal to the 60 deg zone.
  CHECK(g.release_x() == Approx(-0.32 - 2.0 * std::cos(40 * M_PI / 180) - 0.3 + 0.3 * std::sin(M_PI / 3)));
  CHECK(g.release_z() == Approx(0.32 + 2.0 * std::sin(40 * M_PI / 180) + 0.6 * std::sin(M_PI / 3) + 0.15));
  // A run's parameters: the flume as the lab wrote it, and every threshold they name.
  auto steep = paper_parameters({{"scale", 2.0}, {"unknown", 1}});
  steep["valley_depth"] = 0.2;
  steep["crest_half_width"] = 0.2;
  steep["outlet_x"] = -0.2;
  steep["outlet_z"] = 0.2;
  const LabGeometry filled = LabGeometry::from_parameters(steep, "steep.h5");
  CHECK(filled.flume.valley_depth == 0.2);
  CHECK(filled.crest_half_width() == Approx(0.2));
  CHECK(filled.flume.outlet[0] == Approx(-0.2));
  CHECK(filled.flume.outlet[2] == Approx(0.2));
  CHECK(filled.coarse_min_diameter == Approx(0.040));
  CHECK(filled.outline_alpha_radius == Approx(0.08));  // lengths in grains follow the scale
  CHECK(filled.lacey_cell == Approx(0.08));
  CHECK(filled.grid_cell == Approx(0.02));  // a length in metres does not
  const LabGeometry thresholds = LabGeometry::from_parameters(
      paper_parameters(
          {{"scale", 2.0}, {"outline_alpha_radius", 0.05}, {"lacey_min_particles", 4}, {"grid_cell", 0.01}}),
      "thresholds.h5");
  CHECK(thresholds.outline_alpha_radius == Approx(0.05));  // given: as given
  CHECK(thresholds.lacey_min_particles == 4);
  CHECK(thresholds.grid_cell == Approx(0.01));
  // A run file without the flume's geometry is not read with the paper's in its place.
  auto partial = paper_parameters();
  partial.erase("outlet_z");
  CHECK_THROWS_WITH(LabGeometry::from_parameters(partial, "partial.h5"),
                    Catch::Contains("partial.h5") && Catch::Contains("'outlet_z'"));
}

TEST_CASE("every metric is defined once with a unit and a definition", "[report][metrics]") {
  const auto definitions = metric_definitions();
  REQUIRE(definitions.size() >= 30);
  for (std::size_t a = 0; a < definitions.size(); ++a) {
    CHECK_FALSE(definitions[a].unit.empty());
    CHECK(definitions[a].definition.size() > 10);
    for (std::size_t b = a + 1; b < definitions.size(); ++b) CHECK(definitions[a].id != definitions[b].id);
  }
  // compute_metrics fills only defined ids: an empty run must not throw and leaves values NaN.
  const RunMetrics metrics = compute_metrics(empty_run());
  CHECK(metrics.metrics.size() == definitions.size());
  CHECK(std::isnan(metrics.value("centroid_x_m")));
  CHECK(std::isnan(metrics.value("no_such_metric")));
}

TEST_CASE("deposit selection and mass shares", "[report][metrics]") {
  RunInput run = empty_run();
  add_particle(run, {0.0, 1.2, 0.01}, 0.01);    // deposit
  add_particle(run, {0.1, 1.3, 0.11}, 0.01);    // deposit
  add_particle(run, {-0.05, 1.2, 0.06}, 0.01);  // over the valley but moving
  run.final.velocity.back() = {0.3, 0.0, 0.0};
  add_particle(run, {-0.8, 1.25, 0.7}, 0.02);  // left on the slope (8x the mass of the others)
  add_particle(run, {0.6, 1.25, 0.33}, 0.01);  // beyond the opposite crest
  add_particle(run, {0.0, 2.6, 0.01}, 0.01);   // past the end wall: not over the valley
  const auto deposit = select_deposit(run.geometry, run.particles, run.final);
  CHECK(deposit == std::vector<std::size_t>{0, 1});
  const RunMetrics m = compute_metrics(run);
  // Masses in units of one small sphere: 1 + 1 + 1 + 8 + 1 + 1 = 13.
  CHECK(m.value("deposit_mass_share") == Approx(2.0 / 13.0).epsilon(1e-12));
  CHECK(m.value("slope_mass_share") == Approx(8.0 / 13.0).epsilon(1e-12));
  CHECK(m.value("beyond_mass_share") == Approx(1.0 / 13.0).epsilon(1e-12));
  CHECK(m.value("deposit_particle_count") == 2.0);
  CHECK(m.value("centroid_x_m") == Approx(0.05).epsilon(1e-12));
  CHECK(m.value("centroid_y_m") == Approx(1.25).epsilon(1e-12));
}

TEST_CASE("plan outline: a rectangle and an L of touching discs", "[report][metrics]") {
  // Discs r = 5 mm on a 10 mm square lattice covering x in [-0.1, 0.1], y in [1.0, 1.5]: footprint 0.2 x 0.5
  // m.
  const double r = 0.005;
  RunInput rect = empty_run();
  fill_lattice(rect, {-0.1, 1.0, 0.2}, {0.1, 1.5, 0.21}, 0.01, [&](const Vec3&) { return r; });
  REQUIRE(rect.final.position.size() == 20 * 50);
  const RunMetrics m = compute_metrics(rect);
  // Rim points at 0, 60, ... deg: the X extent is exact, the Y extent is short by r (1 - sin 60 deg) each
  // side.
  CHECK(m.value("deposit_length_m") == Approx(0.2).epsilon(1e-9));
  CHECK(m.value("deposit_width_m") == Approx(0.5 - 2 * r * (1 - std::sqrt(3.0) / 2)).epsilon(1e-9));
  CHECK(m.value("plan_area_m2") == Approx(0.1).epsilon(0.01));  // 1%: the rim polygon cuts the corners
  CHECK(m.value("outline_irregularity") == Approx(0.0).margin(0.01));
  CHECK(m.value("outline_roughness") == Approx(0.0).margin(0.01));
  REQUIRE(m.outline.loops.size() == 1);
  CHECK(m.outline.loops.front().size() > 100);

  // An L: the rectangle without its quarter x > 0, y > 1.25 (area 0.1 - 0.1 x 0.25 = 0.075).
  RunInput ell = empty_run();
  fill_lattice(ell, {-0.1, 1.0, 0.2}, {0.1, 1.5, 0.21}, 0.01,
               [&](const Vec3& c) { return c[0] > 0.0 && c[1] > 1.25 ? 0.0 : r; });
  const RunMetrics l = compute_metrics(ell);
  CHECK(l.value("plan_area_m2") == Approx(0.075).epsilon(0.015));  // 1.5%: the corners of the rim polygon
  // Convex hull: the rectangle minus a triangle 0.1 x 0.25 / 2 -> irregularity 1 - 0.075 / 0.0875 = 0.143.
  // 0.015: the rim hexagons move the corners of the hull and of the outline by up to r.
  CHECK(l.value("outline_irregularity") == Approx(1.0 - 0.075 / 0.0875).margin(0.015));
  // The L's boundary is the rectangle's, 1.4 m, its hull's cuts the notch's two edges, 0.1 + 0.25 m, by
  // their hypotenuse: roughness 1 - (1.4 - 0.35 + 0.269) / 1.4 = 0.058 for a sharp inner corner. The alpha
  // shape rounds that corner (no empty disc of radius alpha fits into it), which shortens the boundary.
  const double l_sharp = 1.0 - (1.4 - 0.35 + std::hypot(0.1, 0.25)) / 1.4;
  CHECK(l.value("outline_roughness") <= l_sharp + 0.002);
  CHECK(l.value("outline_roughness") >= 0.6 * l_sharp);

  // A comb: two notches 0.12 m wide (wider than the alpha disc) and 0.04 m deep in the rectangle's side,
  // x > 0.05 in y bands [1.08, 1.2) and [1.3, 1.42). Its hull is the rectangle's and its boundary 4 x 0.04
  // m longer (roughness 1 - 1.4 / 1.56 = 0.10 with sharp corners), its area 2 x 0.0048 m2 smaller
  // (irregularity 0.096): rougher than the L and less concave. The irregularity orders the two the other
  // way round.
  RunInput comb = empty_run();
  fill_lattice(comb, {-0.1, 1.0, 0.2}, {0.1, 1.5, 0.21}, 0.01, [&](const Vec3& c) {
    const bool notch = c[0] > 0.05 && ((c[1] > 1.075 && c[1] < 1.195) || (c[1] > 1.295 && c[1] < 1.415));
    return notch ? 0.0 : r;
  });
  const RunMetrics k = compute_metrics(comb);
  const double comb_sharp = 1.0 - 1.4 / 1.56;
  CHECK(k.value("outline_roughness") <= comb_sharp + 0.002);
  CHECK(k.value("outline_roughness") >= 0.6 * comb_sharp);
  CHECK(k.value("outline_irregularity") == Approx(0.096).margin(0.015));
  CHECK(k.value("outline_roughness") > l.value("outline_roughness") + 0.02);
  CHECK(k.value("outline_irregularity") < l.value("outline_irregularity") - 0.02);

  // Two separate patches: length and width come from the larger one; the area counts both.
  RunInput two = rect;
  fill_lattice(two, {0.2, 0.2, 0.3}, {0.26, 0.26, 0.31}, 0.01, [&](const Vec3&) { return r; });
  const RunMetrics t = compute_metrics(two);
  CHECK(t.value("deposit_length_m") == Approx(0.2).epsilon(1e-9));
  CHECK(t.value("plan_area_m2") == Approx(0.1 + 0.06 * 0.06).epsilon(0.01));
  CHECK(t.outline.loops.size() == 2);
}

namespace {
// A lattice filling the valley from its banks up to the plane z = top_intercept + top_slope x, along
// y in [1.0, 1.5]: spheres r = 5 mm, spacing 10 mm, each sphere wholly between the bank and the plane.
RunInput tilted_fill(double top_intercept, double top_slope) {
  RunInput run = empty_run();
  run.geometry.profile_step = 0.0025;  // finer than the lattice, so that samples fall on the spheres' tops
  const LabGeometry g = paper_geometry();
  const double r = 0.005;
  fill_lattice(run, {-0.32, 1.0, 0.0}, {0.32, 1.5, 0.32}, 0.01, [&](const Vec3& c) {
    const double bank_clearance = (c[2] - std::abs(c[0])) / std::sqrt(2.0);  // distance to the bank plane
    const double top = top_intercept + top_slope * c[0];
    return bank_clearance >= r && c[2] + r <= top && c[2] <= g.flume.valley_depth ? r : 0.0;
  });
  return run;
}
}  // namespace

TEST_CASE("thickness, profile angle and bank heights of a tilted fill", "[report][metrics]") {
  // Top plane z = 0.15 + 0.2 x: it meets the banks at x = -0.125 and x = 0.1875.
  const RunInput run = tilted_fill(0.15, 0.2);
  const RunMetrics m = compute_metrics(run);
  CHECK(m.value("profile_angle_deg") ==
        Approx(std::atan(0.2) * 180 / M_PI).margin(1.5));          // 1.5 deg: lattice steps
  CHECK(m.value("profile_roughness_m") < 0.005);                   // below one radius
  CHECK(m.value("max_thickness_m") == Approx(0.15).margin(0.01));  // 10 mm: one lattice step
  // Each side's stacking height is the mean of the plane over its span: 0.15 - 0.2 x 0.125 / 2 = 0.1375
  // over x in [-0.125, 0], 0.15 + 0.2 x 0.1875 / 2 = 0.16875 over [0, 0.1875]; the spheres' tops lie up
  // to one lattice step (10 mm) below the plane: margins of 10 mm.
  CHECK(m.value("inner_bank_height_m") == Approx(0.1375).margin(0.01));
  CHECK(m.value("outer_bank_height_m") == Approx(0.16875).margin(0.01));
  CHECK(m.value("outer_bank_height_m") > m.value("inner_bank_height_m"));
  // The reach: margin of 20 mm, one cell up the bank.
  CHECK(m.value("opposite_bank_reach_m") == Approx(0.1875).margin(0.02));
  CHECK(resolution(m, "opposite_bank_reach_m") == Approx(0.02));  // one 2 cm cell up the 45 deg bank
  CHECK(resolution(m, "max_thickness_m") == 0.0);
  // The outline's X extent is exact (rim points at 0 and 180 deg): the span of the spheres' x +- r.
  double min_x = 1.0, max_x = -1.0;
  for (std::size_t i = 0; i < run.final.position.size(); ++i) {
    min_x = std::min(min_x, run.final.position[i][0] - run.particles.radius[i]);
    max_x = std::max(max_x, run.final.position[i][0] + run.particles.radius[i]);
  }
  CHECK(m.value("deposit_length_m") == Approx(max_x - min_x).epsilon(1e-9));
  CHECK(m.value("deposit_length_m") == Approx(0.3125).margin(0.04));  // the wedge tips hold no whole sphere
  CHECK(m.value("deposit_width_m") == Approx(0.5).margin(0.01));
  CHECK(m.value("centroid_y_m") == Approx(1.25).margin(1e-9));
  // Thickness field: vertical, top of the debris above the bank, at the cell centre x = 0.01 about 0.15 +
  // 0.002 - 0.01.
  const ThicknessGrid& grid = m.thickness;
  CHECK(grid.nx == 32);
  CHECK(grid.ny == 125);
  const int ix = 16;  // centre x = 0.01
  const int iy = 62;  // centre y = 1.25
  CHECK(grid.x_centre(ix) == Approx(0.01));
  CHECK(grid.at(ix, iy) == Approx(0.152 - 0.01).margin(0.01));
  CHECK(std::isnan(grid.at(ix, 10)));  // y = 0.21: no debris

  // Falling towards the opposite bank: the angle changes sign.
  const RunMetrics falling = compute_metrics(tilted_fill(0.15, -0.2));
  CHECK(falling.value("profile_angle_deg") == Approx(-std::atan(0.2) * 180 / M_PI).margin(1.5));
  CHECK(falling.value("inner_bank_height_m") > falling.value("outer_bank_height_m"));
}

TEST_CASE("segregation: front/back and surface/bottom diameters", "[report][metrics]") {
  RunInput run = empty_run();
  run.geometry.fine_max_diameter = 0.008;
  run.geometry.coarse_min_diameter = 0.012;
  // A flat-topped fill, z <= 0.2: fine (8 mm) in the lower 30% of the local thickness, medium (10 mm)
  // between, coarse (12 mm) above 36%. Overlaps do not matter to the metrics.
  const LabGeometry g = paper_geometry();
  fill_lattice(run, {-0.2, 1.0, 0.0}, {0.2, 1.5, 0.2}, 0.01, [&](const Vec3& c) {
    const double height = c[2] - g.surface_z(c[0]);
    const double thickness = 0.206 - std::abs(c[0]);
    if (height < 0.005) return 0.0;
    if (height < 0.30 * thickness) return 0.004;
    if (height > 0.36 * thickness) return 0.006;
    return 0.005;
  });
  const RunMetrics m = compute_metrics(run);
  CHECK(m.value("mean_diameter_surface_mm") == Approx(12.0).epsilon(1e-12));
  CHECK(m.value("mean_diameter_bottom_mm") > 8.0);
  CHECK(m.value("mean_diameter_bottom_mm") < 9.0);
  CHECK(m.value("surface_bottom_diameter_ratio") > 1.3);
  CHECK(m.value("coarse_fine_separation_z") > 0.2);
  CHECK(m.value("coarse_fine_separation_x") == Approx(0.0).margin(0.01));  // symmetric in x

  // Fine at the back (x < -0.05), coarse at the front (x > 0.05), one layer on the banks.
  RunInput sorted = empty_run();
  sorted.geometry.fine_max_diameter = 0.008;
  sorted.geometry.coarse_min_diameter = 0.030;
  for (double x = -0.15; x <= -0.05; x += 0.01) {
    for (double y = 1.0; y <= 1.5; y += 0.01)
      add_particle(sorted, {x, y, -x + 0.004 * std::sqrt(2.0)}, 0.004);
  }
  for (double x = 0.065; x <= 0.15; x += 0.03) {
    for (double y = 1.0; y <= 1.5; y += 0.03) add_particle(sorted, {x, y, x + 0.015 * std::sqrt(2.0)}, 0.015);
  }
  const RunMetrics s = compute_metrics(sorted);
  CHECK(s.value("mean_diameter_front_mm") == Approx(30.0).epsilon(1e-12));
  CHECK(s.value("mean_diameter_back_mm") == Approx(8.0).epsilon(1e-12));
  CHECK(s.value("front_back_diameter_ratio") == Approx(3.75).epsilon(1e-12));
  CHECK(s.value("coarse_fine_separation_x") > 0.5);
  // Every cell of the back half holds only fine particles: the fine zone covers their footprint,
  // about 0.1 x 0.5 m plus the rims (cells of 2 cm: within 0.012 m2).
  CHECK(s.value("fine_zone_area_m2") == Approx(0.06).margin(0.012));
  CHECK(resolution(s, "fine_zone_area_m2") == Approx(0.02 * 0.02));  // one cell of the thickness grid
}

TEST_CASE("Lacey index: 0 when segregated by cells, 1 for a random mixture", "[report][metrics]") {
  auto lattice = [](const std::function<bool(const Vec3&)>& coarse) {
    RunInput run = empty_run();
    run.geometry.coarse_min_diameter = 0.02;
    // 4 x 4 x 2 cubes of 0.04 m, 64 particles each.
    fill_lattice(run, {0.0, 1.0, 0.2}, {0.16, 1.16, 0.28}, 0.01,
                 [&](const Vec3& c) { return coarse(c) ? 0.012 : 0.004; });
    return run;
  };
  const RunInput segregated = lattice([](const Vec3& c) { return c[0] < 0.08; });
  const auto all = [](const RunInput& run) {
    std::vector<std::size_t> every(run.final.position.size());
    for (std::size_t i = 0; i < every.size(); ++i) every[i] = i;
    return every;
  };
  CHECK(lacey_index(segregated.geometry, segregated.particles, segregated.final, all(segregated)) ==
        Approx(0.0).margin(1e-12));
  std::mt19937_64 random(7);
  const RunInput mixed = lattice([&](const Vec3&) { return (random() >> 63) != 0; });
  // Sampling noise of 32 cells of 64: the variance estimate has a relative spread of sqrt(2/31) = 0.25,
  // so M = 1 -+ 0.25 / 63 at one sigma; 0.015 is about three sigma.
  CHECK(lacey_index(mixed.geometry, mixed.particles, mixed.final, all(mixed)) == Approx(1.0).margin(0.015));
  const RunInput one_class = lattice([](const Vec3&) { return false; });
  CHECK(std::isnan(lacey_index(one_class.geometry, one_class.particles, one_class.final, all(one_class))));
}

TEST_CASE("timing from the frame history and from the run's events", "[report][metrics]") {
  RunInput run = empty_run();
  add_particle(run, {0.0, 1.25, 0.01}, 0.01);
  // Front from x = -2 at t = 0 to x = 0 at t = 1 (crosses the outlet x = -0.32 at t = 0.84); kinetic energy
  // peaks at t = 1 then decays as exp(-(t - 1) / 0.2): below 1% of the peak at t = 1 + 0.2 ln 100.
  for (int k = 0; k <= 300; ++k) {
    FrameSummary f;
    f.time = 0.01 * k;
    f.front_x = std::min(0.0, -2.0 + 2.0 * f.time);
    f.half_mass_x = -2.4 + 2.0 * f.time;  // the bulk 0.4 m behind the front: past the outlet at t = 1.04
    f.kinetic_energy = f.time <= 1.0 ? 100.0 * f.time : 100.0 * std::exp(-(f.time - 1.0) / 0.2);
    f.valley_mass = std::max(0.0, f.time - 0.84);
    f.valley_width = 0.1 + f.time;
    f.valley_centroid_y = 1.3;
    run.history.push_back(f);
  }
  const RunMetrics m = compute_metrics(run);
  CHECK(m.value("time_enter_valley_s") == Approx(0.84).margin(1e-9));
  CHECK(m.value("time_half_past_outlet_s") == Approx(1.04).margin(1e-9));
  CHECK(resolution(m, "time_half_past_outlet_s") == Approx(0.01));
  // Linear interpolation of an exponential between frames 0.01 s apart: within 1 ms.
  CHECK(m.value("time_accumulation_complete_s") == Approx(1.0 + 0.2 * std::log(100.0)).margin(0.001));
  CHECK(resolution(m, "time_enter_valley_s") == Approx(0.01));  // from frames 10 ms apart
  CHECK(resolution(m, "time_accumulation_complete_s") == Approx(0.01));
  // Early: the first frame holding 10% of the final valley mass 2.16 -> t = 1.06 (0.216 reached at 1.056).
  CHECK(m.value("spread_width_early_m") == Approx(0.1 + 1.06).margin(1e-9));
  CHECK(m.value("spread_width_final_m") == Approx(3.1).margin(1e-9));
  CHECK(m.value("early_centre_offset_m") == Approx(0.05).margin(1e-9));

  run.events = {{"front_at_outlet", 0.8}, {"accumulation_complete", 2.0}};
  CHECK(crossing_windows(run).size() == 1);  // the bulk only: the front is the run's event
  const RunMetrics e = compute_metrics(run);
  CHECK(e.value("time_enter_valley_s") == 0.8);
  CHECK(e.value("time_half_past_outlet_s") == Approx(1.04).margin(1e-9));  // the frames still tell it
  CHECK(e.value("time_accumulation_complete_s") == 2.0);
  CHECK(resolution(e, "time_enter_valley_s") == 0.0);             // the front is watched every step
  CHECK(resolution(e, "time_accumulation_complete_s") == 0.005);  // the rest every 5 ms
}

TEST_CASE("the high-speed frames time the crossings they cover at their own rate", "[report][metrics]") {
  // The bulk accelerates: half_mass_x = -1.32 + t^2 passes the outlet (x = -0.32) at t = 1. Between the
  // regular frames 0.1 s apart a straight line puts it at 0.99875 s; the high-speed frames, 0.005 s apart,
  // within 0.1 ms.
  RunInput run = empty_run();
  add_particle(run, {0.0, 1.25, 0.01}, 0.01);
  const auto frame_at = [](double t) {
    FrameSummary f;
    f.time = t;
    f.front_x = -1.0 + t * t;  // the front crosses the outlet at t = sqrt(0.68)
    f.half_mass_x = -1.32 + t * t;
    return f;
  };
  for (int k = 0; k <= 20; ++k) run.history.push_back(frame_at(0.1 * k + 0.05));
  const RunMetrics regular = compute_metrics(run);
  CHECK(regular.value("time_half_past_outlet_s") == Approx(1.0).margin(0.003));
  CHECK(regular.value("time_half_past_outlet_s") != Approx(1.0).margin(0.0005));
  CHECK(resolution(regular, "time_half_past_outlet_s") == Approx(0.1));

  // The windows are the regular intervals of the two crossings: the front's, as the run has no event.
  const std::vector<TimeWindow> windows = crossing_windows(run);
  REQUIRE(windows.size() == 2);
  CHECK(windows[0].from == Approx(0.95));
  CHECK(windows[0].to == Approx(1.05));
  CHECK(windows[1].from == Approx(0.75));
  CHECK(windows[1].to == Approx(0.85));
  for (const TimeWindow& w : windows) {
    for (double t = w.from; t <= w.to + 1e-12; t += 0.005) run.high_speed.push_back(frame_at(t));
  }
  std::sort(run.high_speed.begin(), run.high_speed.end(),
            [](const FrameSummary& a, const FrameSummary& b) { return a.time < b.time; });
  const RunMetrics fast = compute_metrics(run);
  CHECK(fast.value("time_half_past_outlet_s") == Approx(1.0).margin(1e-4));
  CHECK(resolution(fast, "time_half_past_outlet_s") == Approx(0.005));
  CHECK(fast.value("time_enter_valley_s") == Approx(std::sqrt(0.68)).margin(1e-4));
  CHECK(resolution(fast, "time_enter_valley_s") == Approx(0.005));
}

TEST_CASE("frame summary: the front is where the leading 1% of the mass begins, not a lone particle",
          "[report][metrics]") {
  ParticleConstants particles;
  ParticleState state;
  const auto add = [&](double x) {
    particles.radius.push_back(0.01);
    particles.density.push_back(2650.0);
    state.position.push_back({x, 1.25, 0.5});
    state.velocity.push_back({0.0, 0.0, 0.0});
  };
  for (int k = 0; k < 198; ++k) add(-1.0 + 0.001 * k);  // the bulk, up to x = -0.803
  add(0.5);                                             // one sphere far ahead: 0.5% of the mass
  CHECK(summarize_frame(paper_geometry(), particles, state).front_x == Approx(-0.803));
  // Half the mass of the 199 equal spheres lies beyond the 100th from the back, x = -0.901.
  CHECK(summarize_frame(paper_geometry(), particles, state).half_mass_x == Approx(-0.901));
  add(0.4);  // two ahead: exactly 1% of the mass lies beyond the bulk, which is still the front
  CHECK(summarize_frame(paper_geometry(), particles, state).front_x == Approx(-0.803));
  add(0.3);  // three ahead, 1.5%: the front is the last of them
  CHECK(summarize_frame(paper_geometry(), particles, state).front_x == Approx(0.3));
  LabGeometry lone = paper_geometry();
  lone.front_mass_share = 0.001;  // a share below one sphere: the front is the leading sphere
  CHECK(summarize_frame(lone, particles, state).front_x == Approx(0.5));
}

TEST_CASE("frame summary: front, kinetic energy, width in the valley", "[report][metrics]") {
  ParticleConstants particles;
  ParticleState state;
  state.time = 0.5;
  for (int k = 0; k < 100; ++k) {  // 100 equal spheres over the valley at y = 1.00, 1.01, ..., 1.99
    particles.radius.push_back(0.01);
    particles.density.push_back(2650.0);
    state.position.push_back({0.0, 1.0 + 0.01 * k, 0.02});
    state.velocity.push_back({1.0, 0.0, 0.0});
  }
  particles.radius.push_back(0.01);  // one on the slope, faster
  particles.density.push_back(2650.0);
  state.position.push_back({-1.0, 1.25, 1.0});
  state.velocity.push_back({0.0, 0.0, -2.0});
  const double m = particle_mass(particles, 0);
  const FrameSummary f = summarize_frame(paper_geometry(), particles, state);
  CHECK(f.time == 0.5);
  CHECK(f.front_x == 0.0);
  CHECK(f.kinetic_energy == Approx(100 * 0.5 * m + 0.5 * m * 4.0).epsilon(1e-12));
  CHECK(f.valley_mass == Approx(100 * m).epsilon(1e-12));
  CHECK(f.valley_centroid_y == Approx(1.495).epsilon(1e-12));
  CHECK(f.valley_width == Approx(1.94 - 1.04).epsilon(1e-9));  // 5% and 95% mass quantiles
}

TEST_CASE("Heim ratio from the release top to the toe and between centres of mass", "[report][metrics]") {
  RunInput run = empty_run();
  run.geometry.release_top_x = -2.0;
  run.geometry.release_top_z = 2.0;
  add_particle(run, {0.2, 1.25, 0.25}, 0.01);  // the toe
  add_particle(run, {-0.2, 1.25, 0.25}, 0.01);
  run.initial.position = {{-1.8, 1.25, 1.75}, {-1.6, 1.25, 1.85}};
  run.initial.velocity.assign(2, {0.0, 0.0, 0.0});
  const RunMetrics m = compute_metrics(run);
  CHECK(m.value("heim_ratio_toe") == Approx(1.75 / 2.2).epsilon(1e-12));
  CHECK(m.value("apparent_friction_toe_deg") == Approx(std::atan(1.75 / 2.2) * 180 / M_PI).epsilon(1e-12));
  // Release centroid (-1.7, 1.8), deposit centroid (0, 0.25): H = 1.55, L = 1.7.
  CHECK(m.value("heim_ratio_com") == Approx(1.55 / 1.7).epsilon(1e-12));
}

TEST_CASE("plan outline of a deposit large enough to be thinned inside", "[report][metrics]") {
  // 0.5 x 0.9 m of touching discs (r = 5 mm): cells more than 2 alpha (0.08 m) from the edge keep one point.
  const double r = 0.005;
  RunInput big = empty_run();
  fill_lattice(big, {-0.25, 0.8, 0.3}, {0.25, 1.7, 0.31}, 0.01, [&](const Vec3&) { return r; });
  const RunMetrics m = compute_metrics(big);
  CHECK(m.value("deposit_length_m") == Approx(0.5).epsilon(1e-9));
  CHECK(m.value("deposit_width_m") == Approx(0.9 - 2 * r * (1 - std::sqrt(3.0) / 2)).epsilon(1e-9));
  CHECK(m.value("plan_area_m2") == Approx(0.45).epsilon(0.01));  // 1%: the rim polygon cuts the corners
  CHECK(m.outline.loops.size() == 1);                            // no hole where the interior was thinned
}

TEST_CASE("trench and end-wall shares, and a width clipped by an end wall is not given",
          "[report][metrics]") {
  RunInput run = empty_run();
  add_particle(run, {0.0, 1.2, 0.01}, 0.01);   // deposit, middle of the valley
  add_particle(run, {0.0, 0.05, 0.01}, 0.01);  // deposit, 5 cm from the end wall at y = 0
  add_particle(run, {-0.8, 1.25, 0.7}, 0.01);  // left on the slope
  add_particle(run, {0.6, 1.25, 0.33}, 0.01);  // beyond the opposite crest
  const RunMetrics m = compute_metrics(run);
  // Of the three that left the chute, two lie between the crests.
  CHECK(m.value("trench_mass_share") == Approx(2.0 / 3.0).epsilon(1e-12));
  CHECK(m.value("end_wall_mass_share") == Approx(0.5).epsilon(1e-12));

  // A patch well inside the valley has its width; the same patch reaching y = 0.05 has none.
  const double r = 0.005;
  RunInput inside = empty_run();
  fill_lattice(inside, {-0.1, 1.0, 0.2}, {0.1, 1.5, 0.21}, 0.01, [&](const Vec3&) { return r; });
  const RunMetrics in = compute_metrics(inside);
  CHECK(in.value("outline_at_end_wall") == 0.0);
  CHECK(in.value("deposit_width_m") == Approx(0.5).margin(0.01));
  CHECK(in.value("end_wall_mass_share") == 0.0);
  RunInput clipped = empty_run();
  fill_lattice(clipped, {-0.1, 0.05, 0.2}, {0.1, 1.5, 0.21}, 0.01, [&](const Vec3&) { return r; });
  const RunMetrics cl = compute_metrics(clipped);
  CHECK(cl.value("outline_at_end_wall") == 1.0);
  CHECK(std::isnan(cl.value("deposit_width_m")));
  CHECK(cl.value("end_wall_mass_share") > 0.0);
}
