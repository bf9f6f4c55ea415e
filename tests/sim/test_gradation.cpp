// Gradation curves from scenes/gradations and the seeded diameter sampler: the paper's counts (section 4.1)
// and the realised mass curve.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/gradation.hpp"
#include "debrislab/sim/lab.hpp"

using namespace debrislab;
using namespace debrislab::sim;

namespace {

/// The paper's solid volume: 65% of the 0.5 x 0.4 x 0.3 m bin.
constexpr double paper_solid = 0.65 * 0.5 * 0.4 * 0.3;

GradationCurve curve_for(Gradation gradation) {
  LabScene lab;
  lab.gradation = gradation;
  return load_gradation(lab);
}

double total_volume(const std::vector<double>& diameters) {
  return std::accumulate(diameters.begin(), diameters.end(), 0.0,
                         [](double sum, double d) { return sum + std::numbers::pi / 6.0 * d * d * d; });
}

}  // namespace

TEST_CASE("gradation curves span 4 to 60 mm, from 0 to 100 percent passing", "[gradation]") {
  for (const Gradation gradation : {Gradation::fine, Gradation::even, Gradation::coarse}) {
    const GradationCurve curve = curve_for(gradation);
    INFO(curve.source_path);
    CHECK(curve.name == gradation_name(gradation));
    CHECK(curve.diameters.front() == Approx(gradation_min_diameter).epsilon(1e-12));
    CHECK(curve.diameters.back() == Approx(gradation_max_diameter).epsilon(1e-12));
    CHECK(passing_at(curve, 0.003) == 0.0);
    CHECK(passing_at(curve, 0.061) == 1.0);
    CHECK(std::is_sorted(curve.passing.begin(), curve.passing.end()));
  }
  // The fine curve passes more than the even, which passes more than the coarse, at every row inside.
  const auto fine = curve_for(Gradation::fine);
  const auto even = curve_for(Gradation::even);
  const auto coarse = curve_for(Gradation::coarse);
  for (const double d : {0.005, 0.01, 0.02, 0.03, 0.05}) {
    CHECK(passing_at(fine, d) > passing_at(even, d));
    CHECK(passing_at(even, d) > passing_at(coarse, d));
  }
}

TEST_CASE("passing is linear in ln(d) between rows", "[gradation]") {
  const GradationCurve curve =
      parse_gradation("diameter_mm,passing_percent\n4,0\n16,50\n64,100\n", "inline.csv");
  CHECK(passing_at(curve, 0.008) == Approx(0.25).margin(1e-12));
  CHECK(passing_at(curve, 0.032) == Approx(0.75).margin(1e-12));
  CHECK(curve.segment_count() == 2);
  CHECK(size_class(curve, 0.005, 1.0) == 0);
  CHECK(size_class(curve, 0.020, 1.0) == 1);
  CHECK(size_class(curve, 0.010, 0.5) == 1);  // 10 mm at scale 0.5 is a 20 mm sieve class
}

TEST_CASE("bad gradation files name the file, line and value", "[gradation]") {
  CHECK_THROWS_WITH(parse_gradation("d,p\n4,0\n60,100\n", "bad.csv"), Catch::Contains("bad.csv:1"));
  CHECK_THROWS_WITH(parse_gradation("diameter_mm,passing_percent\n4,0\n3,100\n", "bad.csv"),
                    Catch::Contains("bad.csv:3") && Catch::Contains("diameter_mm"));
  CHECK_THROWS_WITH(parse_gradation("diameter_mm,passing_percent\n4,0\n10,60\n60,50\n", "bad.csv"),
                    Catch::Contains("passing_percent = 50"));
  CHECK_THROWS_WITH(parse_gradation("diameter_mm,passing_percent\n4,10\n60,100\n", "bad.csv"),
                    Catch::Contains("expected 0 at the first row"));
  CHECK_THROWS_WITH(parse_gradation("diameter_mm,passing_percent\n4,x\n60,100\n", "bad.csv"),
                    Catch::Contains("'x'"));
  CHECK_THROWS_AS(read_gradation_file("/nonexistent/curve.csv"), InputError);
}

TEST_CASE("the curves' expected counts are within 10% of the paper's", "[gradation]") {
  for (const Gradation gradation : {Gradation::fine, Gradation::even, Gradation::coarse}) {
    const double expected = expected_particle_count(curve_for(gradation), paper_solid, 1.0);
    INFO(gradation_name(gradation) << ": expected " << expected << ", paper "
                                   << paper_particle_count(gradation));
    CHECK(std::abs(expected / paper_particle_count(gradation) - 1.0) <= 0.10);
    // Diameters halved: eight times as many particles.
    CHECK(expected_particle_count(curve_for(gradation), paper_solid, 0.5) ==
          Approx(8.0 * expected).epsilon(1e-9));
  }
}

TEST_CASE("sampled diameters follow the curve and give the paper's counts at full scale", "[gradation]") {
  for (const Gradation gradation : {Gradation::fine, Gradation::even, Gradation::coarse}) {
    const GradationCurve curve = curve_for(gradation);
    for (const std::uint64_t seed : {1u, 17u, 99u}) {
      const std::vector<double> diameters = sample_diameters(curve, paper_solid, 1.0, seed);
      const double count = static_cast<double>(diameters.size());
      const double gap = largest_curve_gap(curve, diameters, 1.0);
      INFO(gradation_name(gradation) << " seed " << seed << ": " << diameters.size()
                                     << " particles, largest gap " << gap);
      CHECK(std::abs(count / paper_particle_count(gradation) - 1.0) <= 0.10);
      CHECK(count == Approx(expected_particle_count(curve, paper_solid, 1.0)).epsilon(0.03));
      CHECK(gap <= 0.03);
      // Every segment stops within one particle of its share: the total is within one 60 mm sphere.
      CHECK(std::abs(total_volume(diameters) - paper_solid) <= std::numbers::pi / 6.0 * std::pow(0.06, 3));
      const auto [smallest, largest] = std::minmax_element(diameters.begin(), diameters.end());
      CHECK(*smallest >= gradation_min_diameter);
      CHECK(*largest <= gradation_max_diameter);
    }
  }
}

TEST_CASE("the sampler is deterministic for a seed and scales every diameter", "[gradation]") {
  const GradationCurve curve = curve_for(Gradation::coarse);
  const double solid = 0.2 * paper_solid;
  const auto first = sample_diameters(curve, solid, 1.0, 5);
  CHECK(first == sample_diameters(curve, solid, 1.0, 5));
  CHECK(first != sample_diameters(curve, solid, 1.0, 6));

  const auto scaled = sample_diameters(curve, solid, 2.0, 5);
  const auto [smallest, largest] = std::minmax_element(scaled.begin(), scaled.end());
  CHECK(*smallest >= 2.0 * gradation_min_diameter);
  CHECK(*largest <= 2.0 * gradation_max_diameter);
  CHECK(static_cast<double>(scaled.size()) ==
        Approx(expected_particle_count(curve, solid, 2.0)).epsilon(0.15));
  // Few large spheres here: between the rows the curve is coarse, but at every row each segment has stopped
  // within half of its largest sphere of its share, which adds up to less than one sphere of the largest
  // size.
  const double one_largest = std::numbers::pi / 6.0 * std::pow(2.0 * gradation_max_diameter, 3) / solid;
  for (std::size_t row = 0; row < curve.diameters.size(); ++row) {
    CHECK(std::abs(realised_passing(scaled, 2.0 * curve.diameters[row]) - curve.passing[row]) <= one_largest);
  }
  for (const double d : scaled) {
    const int size = size_class(curve, d, 2.0);
    REQUIRE(size >= 0);
    CHECK(d >= 2.0 * curve.diameters[static_cast<std::size_t>(size)] * (1 - 1e-12));
    CHECK(d <= 2.0 * curve.diameters[static_cast<std::size_t>(size) + 1] * (1 + 1e-12));
  }
  CHECK_THROWS_AS(sample_diameters(curve, 0.0, 1.0, 5), InputError);
}
