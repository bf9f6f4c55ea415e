// The claims table on synthetic group metric sets whose verdicts are known.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>

#include "debrislab/report/claims.hpp"

using namespace debrislab::report;

namespace {

// Six groups of the paper's Table 1 whose metrics follow every claim: `c` = coarseness 0, 1, 2, `a` = 1 at 60
// deg.
std::vector<GroupMetrics> agreeing_groups() {
  std::vector<GroupMetrics> groups;
  const Gradation gradations[] = {Gradation::fine, Gradation::even, Gradation::coarse};
  for (int number = 1; number <= 6; ++number) {
    GroupMetrics g;
    g.group = number;
    g.label = "group " + std::to_string(number);
    g.start_angle_deg = number <= 3 ? 60.0 : 50.0;
    g.gradation = gradations[(number - 1) % 3];
    const double c = (number - 1) % 3;
    const double a = number <= 3 ? 1.0 : 0.0;
    g.values = {
        {"front_back_diameter_ratio", 1.5},
        {"surface_bottom_diameter_ratio", 1.3},
        {"time_enter_valley_s", 0.9 - 0.05 * c - 0.05 * a},
        {"time_accumulation_complete_s", 2.1 - 0.1 * c - 0.1 * a},
        {"time_half_past_outlet_s", 1.3 - 0.1 * c - 0.05 * a},
        {"early_centre_offset_m", 0.02},
        {"spread_ratio", 2.0},
        {"outlet_distance_m", 0.3 + 0.02 * c + 0.03 * a},
        {"coarse_share_middle_third", 0.3 + 0.1 * a},
        {"opposite_bank_reach_m", 0.15 + 0.02 * a},
        {"centroid_x_m", -0.02 + 0.02 * c + 0.03 * a},
        {"max_thickness_m", 0.2 - 0.01 * c},
        {"deposit_width_m", 0.9 - 0.05 * c},
        {"outline_irregularity", 0.05 + 0.02 * c},
        {"outline_roughness", 0.03 + 0.01 * c},
        {"profile_roughness_m", 0.005 + 0.002 * c},
        {"fine_zone_area_m2", 0.2 - 0.05 * c},
        {"inner_bank_height_m", 0.2 - 0.02 * c},
        {"outer_bank_height_m", 0.1 + 0.03 * c},
        {"profile_angle_deg", 5.0 + 4.0 * c},
    };
    groups.push_back(g);
  }
  return groups;
}

const ClaimResult& find(const std::vector<ClaimResult>& claims, const std::string& id) {
  for (const auto& c : claims) {
    if (c.id == id) return c;
  }
  FAIL("claim " << id << " missing");
  throw;
}

/// The agreeing groups with `seed_count` seeds each, pooled: every run is changed by `vary(run, seed)` (seed
/// 0, 1, ...), which leaves it out by returning false.
std::vector<GroupMetrics> seeded_groups(int seed_count, const std::function<bool(GroupMetrics&, int)>& vary) {
  std::vector<GroupMetrics> runs;
  std::vector<std::uint64_t> seeds;
  for (int seed = 0; seed < seed_count; ++seed) {
    for (GroupMetrics g : agreeing_groups()) {
      if (!vary(g, seed)) continue;
      runs.push_back(g);
      seeds.push_back(static_cast<std::uint64_t>(seed + 1));
    }
  }
  return pool_replicates(runs, seeds);
}

}  // namespace

TEST_CASE("claims: every claim agrees on a consistent set of six groups", "[report][claims]") {
  const auto claims = check_claims(agreeing_groups());
  REQUIRE(claims.size() == 11);
  for (const auto& c : claims) {
    INFO(c.id << ": " << c.evidence().front());
    CHECK(c.verdict == Verdict::agrees);
    CHECK_FALSE(c.test.empty());
  }
  // C7's evidence carries the figures of both angle series.
  const auto& c7 = find(claims, "C7");
  REQUIRE(c7.evidence().size() == 2);
  CHECK(c7.evidence()[0].find("50 deg") == 0);
  CHECK(c7.evidence()[0].find("mainly fine -0.02") != std::string::npos);   // 50 deg: -0.02 + 0.02 c
  CHECK(c7.evidence()[1].find("mainly coarse 0.05") != std::string::npos);  // 60 deg: -0.02 + 0.04 + 0.03
}

TEST_CASE("claims: a contradicting run is shown as disagreeing with its figures", "[report][claims]") {
  auto groups = agreeing_groups();
  groups[5].values["centroid_x_m"] = -0.05;                 // group 6 (coarse, 50 deg) stops short of group 5
  groups[1].values["time_enter_valley_s"] = 1.3;            // group 2 enters late: C2 and C4 (60 deg) fail
  groups[0].values["surface_bottom_diameter_ratio"] = 0.8;  // group 1 inversely graded in height
  const auto claims = check_claims(groups);
  const auto& c7 = find(claims, "C7");
  CHECK(c7.verdict == Verdict::disagrees);
  CHECK(c7.evidence()[0].find("FAILS") != std::string::npos);  // the 50 deg series
  CHECK(c7.evidence()[0].find("-0.05") != std::string::npos);
  CHECK(c7.evidence()[1].find("holds") != std::string::npos);
  CHECK(find(claims, "C2").verdict == Verdict::disagrees);
  CHECK(find(claims, "C4").verdict == Verdict::disagrees);
  CHECK(find(claims, "C1").verdict == Verdict::disagrees);
  CHECK(find(claims, "C11").verdict == Verdict::agrees);  // untouched claims keep agreeing
}

TEST_CASE("claims: the profile angle is read with its sign, rising towards the opposite bank",
          "[report][claims]") {
  auto groups = agreeing_groups();
  // Profiles falling towards the opposite bank ever less with coarseness: a rise, the paper's trend.
  for (std::size_t k = 0; k < groups.size(); ++k)
    groups[k].values["profile_angle_deg"] = -9.0 + 2.0 * (k % 3);
  CHECK(find(check_claims(groups), "C11").verdict == Verdict::agrees);
  // Ever steeper towards the landslide bank: a larger angle in size, but the opposite of the paper's trend.
  for (std::size_t k = 0; k < groups.size(); ++k)
    groups[k].values["profile_angle_deg"] = -5.0 - 2.0 * (k % 3);
  CHECK(find(check_claims(groups), "C11").verdict == Verdict::disagrees);
}

TEST_CASE(
    "claims: a claim the paper makes of its 60 deg tests alone counts at 60 deg, the 50 deg series shown",
    "[report][claims]") {
  auto groups = agreeing_groups();
  // The 50 deg outer stacking height falls with coarseness, against C10, and so does the 50 deg width rise.
  for (std::size_t k = 3; k < 6; ++k) {
    groups[k].values["outer_bank_height_m"] = 0.3 - 0.03 * static_cast<double>(k - 3);
    groups[k].values["deposit_width_m"] = 0.8 + 0.05 * static_cast<double>(k - 3);
  }
  auto claims = check_claims(groups);
  const auto& c10 = find(claims, "C10");
  CHECK(c10.verdict == Verdict::agrees);
  REQUIRE(c10.evidence().size() == 4);  // inner and outer height at each angle, every series shown
  CHECK_THAT(c10.evidence()[2], Catch::StartsWith("50 deg, outer-bank height") && Catch::Contains("FAILS") &&
                                    Catch::Contains("not counted: the paper compares it at 60 deg only"));
  CHECK_THAT(c10.evidence()[3], Catch::StartsWith("60 deg") && !Catch::Contains("not counted"));
  CHECK(find(claims, "C8").verdict == Verdict::agrees);  // the width counts at 60 deg; thickness at both
  // The same failure at 60 deg counts.
  for (std::size_t k = 0; k < 3; ++k)
    groups[k].values["outer_bank_height_m"] = 0.3 - 0.03 * static_cast<double>(k);
  CHECK(find(check_claims(groups), "C10").verdict == Verdict::disagrees);
  // A claim stated in the paper's conclusions counts at both angles: C8's thickness at 50 deg.
  groups = agreeing_groups();
  groups[5].values["max_thickness_m"] = 0.5;
  CHECK(find(check_claims(groups), "C8").verdict == Verdict::disagrees);
}

TEST_CASE("claims: C8's 'no longer smooth' is the outline's roughness, its irregularity shown beside it",
          "[report][claims]") {
  // The irregularity (how concave) falls with coarseness at both angles: shown, and the claim still agrees.
  auto groups = agreeing_groups();
  for (std::size_t k = 0; k < groups.size(); ++k)
    groups[k].values["outline_irregularity"] = 0.3 - 0.02 * static_cast<double>(k % 3);
  const ClaimResult c8 = find(check_claims(groups), "C8");
  CHECK(c8.verdict == Verdict::agrees);
  int irregularity_lines = 0;
  for (const Comparison& c : c8.comparisons) {
    if (c.line.find("outline irregularity") == std::string::npos) continue;
    ++irregularity_lines;
    CHECK_FALSE(c.counted);
    CHECK(c.verdict == Verdict::disagrees);
    CHECK_THAT(c.line, Catch::Contains("not counted: it measures how concave the outline is"));
  }
  CHECK(irregularity_lines == 2);
  // The roughness falling from the even to the coarse material at 60 deg counts.
  groups[2].values["outline_roughness"] = 0.02;
  CHECK(find(check_claims(groups), "C8").verdict == Verdict::disagrees);
}

TEST_CASE("claims: each says whether the paper's own simulation reproduced it", "[report][claims]") {
  const auto claims = check_claims(agreeing_groups());
  int reproduced = 0;
  for (const auto& c : claims) {
    INFO(c.id);
    CHECK_THAT(c.paper_model, Catch::StartsWith(c.paper_model_reproduced ? "Reproduced" : "Not "));
    reproduced += c.paper_model_reproduced ? 1 : 0;
  }
  // Section 4.2 ran the 60 deg start-up zone alone and compared the deposits' angle, length, sorting and
  // contour heights: C1, C2, C7, C9, C10, C11.
  CHECK(reproduced == 6);
  CHECK_FALSE(find(claims, "C5").paper_model_reproduced);
  CHECK_THAT(find(claims, "C5").paper_model, Catch::Contains("60 deg start-up zone only"));
  CHECK(find(claims, "C10").paper_model_reproduced);
}

TEST_CASE("claims: groups missing or values missing leave claims not tested", "[report][claims]") {
  const auto all = agreeing_groups();
  // Only the 60 deg groups: no angle pairs (C5, C6 not tested), the gradation series still testable.
  const std::vector<GroupMetrics> sixty(all.begin(), all.begin() + 3);
  const auto claims = check_claims(sixty);
  CHECK(find(claims, "C5").verdict == Verdict::not_tested);
  CHECK(find(claims, "C6").verdict == Verdict::not_tested);
  CHECK(find(claims, "C7").verdict == Verdict::agrees);
  CHECK(find(claims, "C2").verdict == Verdict::agrees);
  // Group 5 alone (even, 50 deg): C2 needs the 60 deg even group; one group makes no series.
  const auto lonely = check_claims({all[4]});
  CHECK(find(lonely, "C2").verdict == Verdict::not_tested);
  CHECK(find(lonely, "C7").verdict == Verdict::not_tested);
  CHECK(find(lonely, "C1").verdict == Verdict::agrees);
  // Pair 2 vs 5 without the needed metric: not tested, not agreeing.
  auto pair = std::vector<GroupMetrics>{all[1], all[4]};
  pair[0].values.erase("outlet_distance_m");
  CHECK(find(check_claims(pair), "C5").verdict == Verdict::not_tested);
  pair[0].values["outlet_distance_m"] = 0.1;  // the 60 deg deposit nearer the outlet than the 50 deg one
  CHECK(find(check_claims(pair), "C5").verdict == Verdict::disagrees);
  CHECK(check_claims({}).size() == 11);
}

TEST_CASE("gradation names parse in the scene files' spellings", "[report][claims]") {
  CHECK(debrislab::sim::parse_gradation_name("mainly_fine") == Gradation::fine);
  CHECK(debrislab::sim::parse_gradation_name("Mainly coarse") == Gradation::coarse);
  CHECK(debrislab::sim::parse_gradation_name("coarse") == Gradation::coarse);
  CHECK(debrislab::sim::parse_gradation_name("even") == Gradation::even);
  CHECK_FALSE(debrislab::sim::parse_gradation_name("gravel").has_value());
  CHECK(gradation_word(Gradation::coarse) == "coarse");         // data files: the scenes' word
  CHECK(gradation_text(Gradation::coarse) == "mainly coarse");  // text: the paper's
  CHECK(gradation_text(std::nullopt) == "unknown gradation");
  CHECK(verdict_name(Verdict::not_tested) == "not tested");
}

TEST_CASE("claims: values within their metric's resolution are too close to tell", "[report][claims]") {
  auto groups = agreeing_groups();
  // The reach up the opposite bank moves in steps of one grid cell up the bank: 0.02 m here. The 60 deg runs
  // reach 0.17 m, the 50 deg ones 0.15 m: one step apart, so too close to tell.
  for (GroupMetrics& g : groups) g.resolutions["opposite_bank_reach_m"] = 0.02;
  auto claims = check_claims(groups);
  const auto& c6 = find(claims, "C6");
  CHECK(c6.verdict == Verdict::undecided);
  REQUIRE(c6.evidence().size() == 6);
  CHECK(c6.evidence()[3].find("resolution 0.02 (too close to tell)") != std::string::npos);
  CHECK(c6.evidence()[0].find("(holds)") != std::string::npos);  // the coarse share has no resolution
  CHECK(verdict_name(c6.verdict) == "undecided");
  // A failure beyond the resolution still disagrees, whatever else is too close.
  groups[0].values["opposite_bank_reach_m"] = 0.10;  // group 1 (60 deg) 0.05 m below group 4
  CHECK(find(check_claims(groups), "C6").verdict == Verdict::disagrees);
  // One step of the grid, whatever the rounding of the two values, is still too close to tell.
  groups = agreeing_groups();
  for (GroupMetrics& g : groups) g.resolutions["opposite_bank_reach_m"] = 0.02;
  groups[0].values["opposite_bank_reach_m"] = 0.18999999999999992;  // group 1 (60 deg) one step below group 4
  groups[3].values["opposite_bank_reach_m"] = 0.20999999999999994;  // (these differ by 0.020000000000000018)
  CHECK(find(check_claims(groups), "C6").verdict == Verdict::undecided);
  // With a finer resolution the 0.02 m step counts again.
  groups = agreeing_groups();
  for (GroupMetrics& g : groups) g.resolutions["opposite_bank_reach_m"] = 0.005;
  CHECK(find(check_claims(groups), "C6").verdict == Verdict::agrees);
  // Equal values without a resolution show no rise either: too close to tell, not a failure.
  groups = agreeing_groups();
  for (GroupMetrics& g : groups) g.values["max_thickness_m"] = 0.2;
  CHECK(find(check_claims(groups), "C8").verdict == Verdict::undecided);
  // The resolution of either run counts (a run read from frames is coarser than one with the event).
  groups = agreeing_groups();
  groups[2].resolutions["time_accumulation_complete_s"] = 0.2;  // group 3, 0.1 s before group 2
  claims = check_claims(groups);
  CHECK(find(claims, "C4").verdict == Verdict::undecided);
}

TEST_CASE("claims: seeds of one group are pooled, and a difference within their spread is too close to tell",
          "[report][claims]") {
  // Three seeds of each of the six groups, each seed the agreeing set shifted by a small noise.
  const double noise[] = {-1.0, 0.0, 1.0};
  const std::vector<GroupMetrics> pooled = seeded_groups(3, [&](GroupMetrics& g, int seed) {
    for (auto& [id, value] : g.values) value += 1e-4 * noise[seed];
    return true;
  });
  REQUIRE(pooled.size() == 6);
  CHECK(pooled[0].replicates == 3);
  CHECK(pooled[0].sample_values("centroid_x_m").size() == 3);
  CHECK(pooled[0].value("centroid_x_m") == Approx(0.01).margin(1e-12));  // group 1: -0.02 + 0.03 at 60 deg
  auto claims = check_claims(pooled);
  for (const auto& c : claims) CHECK(c.verdict == Verdict::agrees);
  CHECK_THAT(find(claims, "C7").evidence().front(),
             Catch::Contains("+/-") && Catch::Contains("holds in 3 of 3 seeds"));

  // Seeds that scatter by more than the steps of C7 make it too close to tell.
  claims = check_claims(seeded_groups(3, [&](GroupMetrics& g, int seed) {
    for (auto& [id, value] : g.values) value += 1e-4 * noise[seed];
    g.values["centroid_x_m"] += 0.1 * noise[seed];
    return true;
  }));
  CHECK(find(claims, "C7").verdict == Verdict::undecided);
  // A claim that does not agree says what is known of why.
  CHECK_FALSE(find(claims, "C7").difference.empty());
}

TEST_CASE(
    "claims: two means of seeds differ when Welch's t-test at 5% tells them apart, which more seeds "
    "sharpen",
    "[report][claims]") {
  // `seed_count` seeds of each group whose outlet distances scatter with a sample sd of 0.01 m; the even
  // material's 60 deg mean lies `step` beyond its 50 deg one (group 5 at 0.30 m).
  const auto even = [](int seed_count, double step) {
    const auto vary = [&](GroupMetrics& g, int seed) {
      // Three seeds: -1, 0, +1 times 0.01; an even count: +-a alternating, a set for a sample sd of 0.01.
      const double noise =
          seed_count == 3 ? 0.01 * (seed - 1)
                          : (seed % 2 == 0 ? 1.0 : -1.0) * 0.01 * std::sqrt((seed_count - 1.0) / seed_count);
      double& d = g.values["outlet_distance_m"];
      if (g.group == 5) d = 0.30;
      if (g.group == 2) d = 0.30 + step;
      d += noise;
      return true;
    };
    const std::vector<ClaimResult> claims = check_claims(seeded_groups(seed_count, vary));
    for (const Comparison& c : find(claims, "C5").comparisons) {
      if (c.line.rfind("even", 0) == 0) return c;
    }
    FAIL("no comparison of the even material");
    throw;
  };
  const auto even_line = [&](int seed_count, double step) { return even(seed_count, step).line; };
  // Three seeds a group: t(0.975, 4) sqrt(2 / 3) 0.01 m = 0.02267 m.
  CHECK_THAT(even_line(3, 0.0220), Catch::Contains("too close to tell; p = 0.054"));
  CHECK_THAT(even_line(3, 0.0235), Catch::Contains("(holds; p = 0.045"));
  // Twelve seeds of the same scatter: t(0.975, 22) sqrt(2 / 12) 0.01 m = 0.00847 m.
  CHECK_THAT(even_line(12, 0.0080), Catch::Contains("too close to tell"));
  CHECK_THAT(even_line(12, 0.0090), Catch::Contains("(holds"));
  // The comparison's step as numbers, for metrics.json: from group 5 (50 deg) to group 2 (60 deg).
  const Comparison c = even(3, 0.0220);
  REQUIRE(c.steps.size() == 1);
  CHECK(c.steps[0].from_group == 5);
  CHECK(c.steps[0].to_group == 2);
  CHECK(c.steps[0].to_mean - c.steps[0].from_mean == Approx(0.0220));
  CHECK(c.steps[0].p_value == Approx(0.054).margin(0.0005));
  CHECK(c.steps[0].verdict == Verdict::undecided);
  CHECK(c.counted);
}

TEST_CASE(
    "claims: groups of one seed beside groups with seeds are compared with the spread pooled over "
    "those",
    "[report][claims]") {
  // The fine groups (1 and 4) one seed each, the others three seeds whose outlet distances scatter by 0.01 m.
  const double noise[] = {-1.0, 0.0, 1.0};
  const std::vector<GroupMetrics> pooled = seeded_groups(3, [&](GroupMetrics& g, int seed) {
    if (g.gradation == Gradation::fine && seed > 0) return false;
    g.values["outlet_distance_m"] += 0.01 * noise[seed];
    if (g.group == 1) g.values["outlet_distance_m"] = 0.305;  // 5 mm beyond group 4's 0.300 m
    if (g.group == 4) g.values["outlet_distance_m"] = 0.300;
    return true;
  });
  REQUIRE(pooled.size() == 6);
  // The 5 mm the fine groups differ by lie within the others' scatter: too close to tell.
  const std::vector<ClaimResult> claims = check_claims(pooled);
  const ClaimResult& c5 = find(claims, "C5");
  CHECK(c5.verdict == Verdict::undecided);
  const std::string fine_line = c5.evidence().front();
  INFO(fine_line);
  CHECK_THAT(fine_line,
             Catch::Contains("0.305 (1 seed; +/- 0.01 pooled)") && Catch::Contains("too close to tell"));
  // A group of one seed without a value beside them: its comparison is not tested, and has no p.
  const std::vector<GroupMetrics> missing = seeded_groups(3, [&](GroupMetrics& g, int seed) {
    if (g.gradation == Gradation::fine && seed > 0) return false;
    g.values["outlet_distance_m"] += 0.01 * noise[seed];
    if (g.group == 1) g.values["outlet_distance_m"] = std::nan("");
    return true;
  });
  const std::vector<ClaimResult> without = check_claims(missing);
  const Comparison& fine_comparison = find(without, "C5").comparisons.front();
  CHECK(fine_comparison.verdict == Verdict::not_tested);
  REQUIRE(fine_comparison.steps.size() == 1);
  CHECK(fine_comparison.steps[0].verdict == Verdict::not_tested);
  CHECK(std::isnan(fine_comparison.steps[0].p_value));
  // Single runs alone have no spread to pool: the same 5 mm decide.
  std::vector<GroupMetrics> single;
  for (const GroupMetrics& g : pooled) {
    if (g.gradation == Gradation::fine) single.push_back(g);
  }
  CHECK(find(check_claims(single), "C5").verdict == Verdict::agrees);
}

TEST_CASE("claims: seeds with one value have no spread, whatever their mean rounds to", "[report][claims]") {
  // Five seeds on one 0.02 m grid step: the mean of 0.23 five times is 0.22999999999999998.
  std::vector<GroupMetrics> runs;
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    GroupMetrics g = agreeing_groups().front();
    g.values["opposite_bank_reach_m"] = 0.23;
    runs.push_back(g);
    seeds.push_back(seed);
  }
  const std::vector<GroupMetrics> pooled = pool_replicates(runs, seeds);
  REQUIRE(pooled.size() == 1);
  CHECK(sample_spread(pooled.front(), "opposite_bank_reach_m") == 0.0);
  CHECK(pooled_figure(pooled.front(), "opposite_bank_reach_m") == "0.23 +/- 0");
  runs.back().values["opposite_bank_reach_m"] = 0.25;
  CHECK(sample_spread(pool_replicates(runs, seeds).front(), "opposite_bank_reach_m") ==
        Approx(0.02 / std::sqrt(5.0)).epsilon(1e-9));
}

TEST_CASE("claims: C4 shows when half the mass has passed the outlet and does not count it",
          "[report][claims]") {
  std::vector<GroupMetrics> groups = agreeing_groups();
  const ClaimResult agreeing = find(check_claims(groups), "C4");
  REQUIRE(agreeing.evidence().size() == 6);  // entering, completion, half the mass; at each angle
  CHECK_THAT(agreeing.evidence()[4],
             Catch::Contains("half the mass past the outlet") &&
                 Catch::Contains("(holds; not counted: the paper times the front edge"));
  // The bulk arriving later with coarseness is shown as failing, and C4 still agrees on the front's times.
  for (GroupMetrics& g : groups)
    g.values["time_half_past_outlet_s"] = 1.0 + 0.1 * static_cast<int>(*g.gradation);
  const ClaimResult bulk_later = find(check_claims(groups), "C4");
  CHECK_THAT(bulk_later.evidence()[4], Catch::Contains("FAILS; not counted"));
  CHECK(bulk_later.verdict == Verdict::agrees);
}
