#include "debrislab/report/claims.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <utility>

namespace debrislab::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Paper section 3.1: "at t = 0.8 s ... the front edge of the debris is at the moment of entering the valley;
// during the period from t = 0.8 s to t = 2.0 s, the debris accumulates". "About" is taken as +-25%.
constexpr double kPaperEnterTime = 0.8;
constexpr double kPaperCompleteTime = 2.0;
constexpr double kTimeTolerance = 0.25;
// C3: the first deposit lies within a quarter chute width (0.125 m) of the chute centre and then widens by
// 20%.
constexpr double kCentredOffset = 0.125;
constexpr double kSpreadRatio = 1.2;
// The start-up angle of the paper's comparisons of the gradations (Fig. 7 and 8, section 3.3) and of its own
// simulation (section 4.2): the claims it states of those tests alone, and in no conclusion, count there.
constexpr double kPaperGradationAngle = 60.0;
// Two means of seeds differ when Welch's t-test tells them apart at this two-sided level.
constexpr double kSignificance = 0.05;

// A metric as the comparisons read it: its id, the mean and spread of its values over a group's replicates.
struct Measure {
  std::string id;
  /// The seed-to-seed spread pooled over the groups of the report with two or more seeds of this metric
  /// (pooled_measure), stood in for that of a group with one: 0 when no group has seeds to pool.
  double pooled_spread = 0.0;
  int pooled_degrees = 0;  ///< its degrees of freedom, sum (n - 1)

  /// Each replicate's value (NaN where the run had none).
  std::vector<double> samples(const GroupMetrics& g) const { return g.sample_values(id); }
  /// The mean over the replicates with a value; NaN when none has one.
  double value(const GroupMetrics& g) const {
    double sum = 0.0;
    int n = 0;
    for (const double x : samples(g)) {
      if (std::isnan(x)) continue;
      sum += x;
      ++n;
    }
    return n > 0 ? sum / n : kNaN;
  }
  /// The sample standard deviation over the replicates with a value (0 for fewer than two).
  double spread(const GroupMetrics& g) const {
    const double mean = value(g);
    double squares = 0.0;
    int n = 0;
    bool equal = true;  // replicates on one grid step: their mean's rounding is no spread
    double first = kNaN;
    for (const double x : samples(g)) {
      if (std::isnan(x)) continue;
      if (std::isnan(first)) first = x;
      equal = equal && x == first;
      squares += (x - mean) * (x - mean);
      ++n;
    }
    return n > 1 && !equal ? std::sqrt(squares / (n - 1)) : 0.0;
  }
  /// How many replicates have a value.
  int valued(const GroupMetrics& g) const {
    const std::vector<double> v = samples(g);
    return static_cast<int>(std::count_if(v.begin(), v.end(), [](double x) { return !std::isnan(x); }));
  }
  /// Whether the group's spread is the pooled one: it has one value where other groups have seeds.
  bool borrows_spread(const GroupMetrics& g) const { return pooled_spread > 0.0 && valued(g) < 2; }
  /// The variance of the group's mean and its degrees of freedom, for Welch's test: sd^2 / n and n - 1 over
  /// the seeds with a value, the pooled spread's for a group of one beside groups with seeds, 0 for a single
  /// run.
  std::pair<double, int> mean_variance(const GroupMetrics& g) const {
    if (borrows_spread(g)) return {pooled_spread * pooled_spread, pooled_degrees};
    const int n = valued(g);
    if (n < 2) return {0.0, 0};
    const double s = spread(g);
    return {s * s / n, n - 1};
  }
  double resolution(const GroupMetrics& g) const { return g.resolution(id); }
};

Measure metric(const std::string& id) {
  return {id};
}

/// `id` with the spread pooled over the groups with two or more values of it,
/// sqrt(sum (n_k - 1) s_k^2 / sum (n_k - 1)): the seed-to-seed scatter the report measured, for the groups of
/// one seed beside them, whose own spread is unknown rather than zero.
Measure pooled_measure(const std::vector<GroupMetrics>& groups, const std::string& id) {
  Measure measure{id};
  double squares = 0.0;
  int degrees = 0;
  for (const GroupMetrics& g : groups) {
    const int n = measure.valued(g);
    if (n < 2) continue;
    squares += (n - 1) * measure.spread(g) * measure.spread(g);
    degrees += n - 1;
  }
  measure.pooled_spread = degrees > 0 ? std::sqrt(squares / degrees) : 0.0;
  measure.pooled_degrees = degrees;
  return measure;
}

std::string figure(double value) {
  return std::isnan(value) ? "n/a" : fmt::format("{:.4g}", value);
}

/// The mean, with its spread when the group pools several seeds: "0.345" or "0.345 +/- 0.012", and how many
/// seeds had a value when some had none ("1.81 +/- 0 (1 of 3 seeds)"). A single value beside groups with
/// seeds shows the pooled spread its comparisons allow for: "0.297 (1 seed; +/- 0.0021 pooled)".
std::string figure(const GroupMetrics& g, const Measure& measure) {
  const double v = measure.value(g);
  if (std::isnan(v)) return figure(v);
  const std::size_t seeds = measure.samples(g).size();
  const int valued = measure.valued(g);
  std::string text = figure(v);
  if (g.replicates >= 2 && !measure.borrows_spread(g)) text += fmt::format(" +/- {:.2g}", measure.spread(g));
  if (measure.borrows_spread(g)) {
    text += g.replicates >= 2 ? fmt::format(" ({} of {} seeds; ", valued, seeds) : std::string(" (1 seed; ");
    text += fmt::format("+/- {:.2g} pooled)", measure.pooled_spread);
  } else if (g.replicates >= 2 && static_cast<std::size_t>(valued) < seeds) {
    text += fmt::format(" ({} of {} seeds)", valued, seeds);
  }
  return text;
}

std::string group_name(const GroupMetrics& g) {
  std::string name = g.label.empty() ? fmt::format("group {}", g.group) : g.label;
  std::string text = fmt::format("{} ({:g} deg, {}", name, g.start_angle_deg, gradation_text(g.gradation));
  if (g.replicates > 1) text += fmt::format(", {} seeds", g.replicates);
  return text + ")";
}

// The verdict of several comparisons: disagrees when any fails, else undecided when any is too close to
// tell, else agrees when any holds; comparisons that could not run count only when none could.
Verdict worst(const std::vector<Verdict>& verdicts) {
  for (const Verdict v : {Verdict::disagrees, Verdict::undecided, Verdict::agrees}) {
    if (std::find(verdicts.begin(), verdicts.end(), v) != verdicts.end()) return v;
  }
  return Verdict::not_tested;
}

// The verdict of a comparison's steps, as of several comparisons.
Verdict worst(const std::vector<ComparisonStep>& steps) {
  std::vector<Verdict> verdicts;
  for (const ComparisonStep& s : steps) verdicts.push_back(s.verdict);
  return worst(verdicts);
}

std::string mark(Verdict verdict) {
  switch (verdict) {
    case Verdict::agrees:
      return "holds";
    case Verdict::disagrees:
      return "FAILS";
    case Verdict::undecided:
      return "too close to tell";
    case Verdict::not_tested:
      break;
  }
  return "not tested";
}

// Welch's comparison of two groups' means: the standard error of their difference, sqrt(v1 + v2) (v: a mean's
// variance, sd^2 / n), and its degrees of freedom by Welch-Satterthwaite. A group of one seed beside groups
// with seeds brings the pooled spread and its degrees of freedom (one run cannot show its own); single runs
// alone have none: a standard error of 0.
struct Welch {
  double standard_error = 0.0;
  double degrees = 0.0;

  Welch(const GroupMetrics& first, const GroupMetrics& second, const Measure& measure) {
    const auto [v1, df1] = measure.mean_variance(first);
    const auto [v2, df2] = measure.mean_variance(second);
    const double variance = v1 + v2;
    if (!(variance > 0.0)) return;
    double denominator = 0.0;
    if (v1 > 0.0) denominator += v1 * v1 / df1;
    if (v2 > 0.0) denominator += v2 * v2 / df2;
    standard_error = std::sqrt(variance);
    degrees = variance * variance / denominator;
  }

  /// The largest difference of the means that the two-sided test at kSignificance cannot tell from the seeds'
  /// scatter: t(1 - kSignificance / 2, df) times the standard error. It shrinks as seeds are added, as the
  /// means' uncertainty does.
  double indistinct_difference() const {
    if (standard_error == 0.0) return 0.0;
    const boost::math::students_t t(degrees);
    return boost::math::quantile(boost::math::complement(t, kSignificance / 2.0)) * standard_error;
  }
  /// The two-sided p value of a difference of the means; NaN without a standard error or a difference (a
  /// group without a value).
  double p_value(double difference) const {
    if (standard_error == 0.0 || !std::isfinite(difference)) return kNaN;
    const boost::math::students_t t(degrees);
    return 2.0 * boost::math::cdf(boost::math::complement(t, std::abs(difference) / standard_error));
  }
};

// The step from `first` to `second` of a metric that should rise (or fall), with its means and Welch's p: it
// holds, fails, or is too close to tell when the means differ by no more than the resolution or than Welch's
// indistinct difference; not tested when a group has no value.
ComparisonStep compared(const GroupMetrics& first, const GroupMetrics& second, const Measure& measure,
                        bool rising) {
  ComparisonStep s;
  s.from_group = first.group;
  s.to_group = second.group;
  s.from_mean = measure.value(first);
  s.to_mean = measure.value(second);
  const Welch welch(first, second, measure);
  const double difference = s.to_mean - s.from_mean;
  s.p_value = welch.p_value(difference);
  const double resolution = std::max(measure.resolution(first), measure.resolution(second));
  if (std::isnan(difference)) {
    s.verdict = Verdict::not_tested;
  } else if (std::abs(difference) <= std::max(resolution * (1.0 + 1.0e-9), welch.indistinct_difference())) {
    // Values on a grid of steps differ by whole steps up to rounding: one step counts as within the
    // resolution.
    s.verdict = Verdict::undecided;
  } else {
    s.verdict = (rising ? difference > 0.0 : difference < 0.0) ? Verdict::agrees : Verdict::disagrees;
  }
  return s;
}

// The two-sided p value of Welch's test for each of `steps`: "; p = 0.21, 0.003", or "" when a step has no
// spread to test with (single runs).
std::string p_note(const std::vector<ComparisonStep>& steps) {
  std::vector<std::string> values;
  for (const ComparisonStep& s : steps) {
    if (std::isnan(s.p_value)) return "";
    values.push_back(fmt::format("{:.2g}", s.p_value));
  }
  return values.empty() ? "" : fmt::format("; p = {}", fmt::join(values, ", "));
}

// In how many seeds every step of `members` holds, replicates paired in seed order: "; holds in 2 of 3
// seeds", or "" when the groups are single runs.
std::string seeds_note(const std::vector<const GroupMetrics*>& members, const Measure& measure, bool rising) {
  std::size_t seeds = std::numeric_limits<std::size_t>::max();
  bool pooled = false;
  std::vector<std::vector<double>> samples;  // per member, in seed order
  for (const GroupMetrics* g : members) {
    samples.push_back(measure.samples(*g));
    seeds = std::min(seeds, samples.back().size());
    pooled = pooled || g->replicates > 1;
  }
  if (!pooled || members.size() < 2 || seeds == 0) return "";
  int holding = 0;
  for (std::size_t s = 0; s < seeds; ++s) {
    bool holds = true;
    for (std::size_t k = 1; k < members.size(); ++k) {
      const double before = samples[k - 1][s], after = samples[k][s];
      holds = holds && (rising ? after > before : after < before);
    }
    holding += holds ? 1 : 0;
  }
  return fmt::format("; holds in {} of {} seeds", holding, seeds);
}

// The largest resolution of `measure` over `members`, as a note for the line of figures ("" when none).
std::string resolution_note(const std::vector<const GroupMetrics*>& members, const Measure& measure) {
  double resolution = 0.0;
  for (const GroupMetrics* g : members) resolution = std::max(resolution, measure.resolution(*g));
  return resolution > 0.0 ? fmt::format(", resolution {}", figure(resolution)) : "";
}

// Every group must satisfy `condition` on the means of `values`; with several seeds the line also says in
// how many seeds the condition holds.
std::vector<Comparison> per_group(const std::vector<GroupMetrics>& groups, const std::string& what,
                                  const std::vector<std::pair<std::string, Measure>>& values,
                                  const std::function<bool(const std::vector<double>&)>& condition,
                                  const std::function<bool(const GroupMetrics&)>& applies = nullptr) {
  std::vector<Comparison> outcomes;
  for (const GroupMetrics& g : groups) {
    if (applies && !applies(g)) continue;
    std::vector<double> v;
    std::string line = group_name(g) + ": ";
    bool complete = true;
    std::size_t seeds = std::numeric_limits<std::size_t>::max();
    for (std::size_t k = 0; k < values.size(); ++k) {
      v.push_back(values[k].second.value(g));
      complete = complete && !std::isnan(v.back());
      seeds = std::min(seeds, values[k].second.samples(g).size());
      line += fmt::format("{}{} = {}", k == 0 ? "" : ", ", values[k].first, figure(g, values[k].second));
    }
    Comparison o;
    o.verdict = !complete ? Verdict::not_tested : condition(v) ? Verdict::agrees : Verdict::disagrees;
    for (const auto& [name, measure] : values) o.metric_ids.push_back(measure.id);
    std::string note;
    if (g.replicates > 1 && seeds > 0 && seeds != std::numeric_limits<std::size_t>::max()) {
      int holding = 0;
      for (std::size_t s = 0; s < seeds; ++s) {
        std::vector<double> one;
        for (const auto& [name, measure] : values) one.push_back(measure.samples(g)[s]);
        holding += condition(one) ? 1 : 0;
      }
      note = fmt::format("; holds in {} of {} seeds", holding, seeds);
    }
    o.line = line + " (" + what + ": " + mark(o.verdict) + note + ")";
    outcomes.push_back(o);
  }
  return outcomes;
}

// For each start-up angle, the groups ordered by coarseness must show `name` rising (or falling) at every
// step. With `counted_angle`, the other angles' comparisons are shown and not counted: the paper makes the
// claim at that angle only.
std::vector<Comparison> along_coarseness(const std::vector<GroupMetrics>& groups, const std::string& name,
                                         const Measure& measure, bool rising,
                                         std::optional<double> counted_angle = std::nullopt) {
  std::map<long, std::vector<const GroupMetrics*>> by_angle;
  for (const GroupMetrics& g : groups) {
    if (!g.gradation) continue;
    by_angle[std::lround(g.start_angle_deg * 1000.0)].push_back(&g);
  }
  std::vector<Comparison> outcomes;
  for (auto& [angle, members] : by_angle) {
    std::stable_sort(members.begin(), members.end(), [](const GroupMetrics* a, const GroupMetrics* b) {
      return a->gradation < b->gradation;  // both set: runs without one were left out
    });
    Comparison o;
    o.metric_ids = {measure.id};
    o.line =
        fmt::format("{:g} deg, {} {} with coarseness:", angle / 1000.0, name, rising ? "rising" : "falling");
    bool complete = members.size() >= 2;
    for (std::size_t k = 0; k < members.size(); ++k) {
      const double v = measure.value(*members[k]);
      o.line += fmt::format(" {} {}", gradation_text(members[k]->gradation), figure(*members[k], measure));
      if (std::isnan(v)) complete = false;
      if (k == 0) continue;
      if (members[k]->gradation == members[k - 1]->gradation) complete = false;  // two runs of one gradation
      o.steps.push_back(compared(*members[k - 1], *members[k], measure, rising));
    }
    o.verdict = complete ? worst(o.steps) : Verdict::not_tested;
    o.counted = !counted_angle || std::lround(*counted_angle * 1000.0) == angle;
    const std::string not_counted =
        o.counted ? "" : fmt::format("; not counted: the paper compares it at {:g} deg only", *counted_angle);
    o.line += resolution_note(members, measure) + " (" + mark(o.verdict) + p_note(o.steps) +
              seeds_note(members, measure, rising) + not_counted + ")";
    outcomes.push_back(o);
  }
  return outcomes;
}

// For each gradation, the group with the larger start-up angle must have the larger `name`.
std::vector<Comparison> along_angle(const std::vector<GroupMetrics>& groups, const std::string& name,
                                    const Measure& measure) {
  std::map<int, std::vector<const GroupMetrics*>> by_gradation;
  for (const GroupMetrics& g : groups) {
    if (g.gradation) by_gradation[static_cast<int>(*g.gradation)].push_back(&g);
  }
  std::vector<Comparison> outcomes;
  for (auto& [gradation, members] : by_gradation) {
    if (members.size() < 2) continue;
    std::stable_sort(members.begin(), members.end(), [](const GroupMetrics* a, const GroupMetrics* b) {
      return a->start_angle_deg < b->start_angle_deg;
    });
    Comparison o;
    o.metric_ids = {measure.id};
    o.line = fmt::format(
        "{}, {} rising with the start-up angle:", gradation_text(static_cast<Gradation>(gradation)), name);
    bool complete = true;
    for (std::size_t k = 0; k < members.size(); ++k) {
      const double v = measure.value(*members[k]);
      o.line += fmt::format(" {:g} deg {}", members[k]->start_angle_deg, figure(*members[k], measure));
      if (std::isnan(v)) complete = false;
      if (k == 0) continue;
      if (members[k]->start_angle_deg == members[k - 1]->start_angle_deg) complete = false;
      o.steps.push_back(compared(*members[k - 1], *members[k], measure, true));
    }
    o.verdict = complete ? worst(o.steps) : Verdict::not_tested;
    o.line += resolution_note(members, measure) + " (" + mark(o.verdict) + p_note(o.steps) +
              seeds_note(members, measure, true) + ")";
    outcomes.push_back(o);
  }
  return outcomes;
}

// `outcomes` shown beside a claim's comparisons and not counted in its verdict, saying why.
std::vector<Comparison> shown_beside(std::vector<Comparison> outcomes, const std::string& why) {
  for (Comparison& o : outcomes) {
    o.counted = false;
    if (!o.line.empty() && o.line.back() == ')') o.line.insert(o.line.size() - 1, "; not counted: " + why);
  }
  return outcomes;
}

// What is known of why the lab can differ from the paper on claim `id`, from the calibration
// (scenes/CALIBRATION.md, "Where the lab and the paper differ"): shown with a claim that does not agree.
std::string difference_of(const std::string& id) {
  static const std::map<std::string, std::string> known = {
      {"C1",
       "Sorting comes from kinetic sieving in the flow and from the coarse grains' inertia at the bank. "
       "Spheres with one rolling-resistance coefficient for every size lose energy at the same rate per "
       "unit mass whatever their size (5/7 mur g), so the lab has no size-dependent friction that would "
       "hold the fines back; a rolling resistance growing as grains get smaller, or shape, would."},
      {"C2",
       "The timeline is the calibration's target for group 2 at full scale (scenes/CALIBRATION.md); at a "
       "reduced scale the largest spheres are few and the times move by a few hundredths of a second."},
      {"C3",
       "The early deposit is read when the valley holds 10% of its final mass; a first surge that lands off "
       "the chute's axis, or a deposit that is already as wide as the chute when first read, fails the "
       "test although the plan view shows a deposit round the axis."},
      {"C4",
       "In the lab's full-scale ensemble (scenes/CALIBRATION.md: five seeds of every group) completion "
       "falls with coarseness in every seed at both angles "
       "(60 deg: 2.392, 2.096, 1.956 s; 50 deg: 2.427, 2.179, 2.010 s; every step with p < 1e-5), and "
       "the entering time does not: the three gradations' fronts enter within 7 ms of each other at each "
       "angle (60 deg: 0.742, 0.747, 0.740 s; 50 deg: 0.770, 0.770, 0.768 s; p = 0.2-1). The front is "
       "the first 1% of the mass past the outlet: in every gradation it is the largest spheres, which "
       "sorting brings forward, so its time moves less than the bulk's. The bulk arrives in the paper's "
       "order: half the mass has passed the outlet at 1.303, 1.246, 1.209 s (60 deg) and 1.382, 1.321, "
       "1.262 s (50 deg) from the fine to the coarse material, in every seed and every step with p < "
       "0.001 (shown above, not counted); at scale 2 a quarter of it as well, the first 1%, 5% and 10% "
       "not. What moved the front is the rolling resistance, which brakes the grains on the chute in "
       "dashpot mode 0 (they roll there rather than slide): graded by material as Table 3 grades "
       "friction, it brought the coarse front 0.019 s earlier at 60 deg (scale 2). So the model orders "
       "the flows as the paper does, and what it leaves undecided is the time of their first grains, the "
       "front edge the paper reads off its photographs."},
      {"C5",
       "The start-up angle changes the speed at the knee only over the 0.1 m between the gate and the knee "
       "(the bin sits at the top of the 0.6 m start-up zone); on the 2 m sliding zone the flows of both "
       "angles tend to the same speed, and the larger angle's gain is partly lost at its sharper knee (20 "
       "against 10 deg of change of slope). In the lab's full-scale ensemble (scenes/CALIBRATION.md: five "
       "seeds of every group) the outlet distances of the two angles lie within 2-4 mm of each other at "
       "every gradation, the 50 deg deposit the farther: fine 0.2963 / 0.2926 m at 50 / 60 deg (in every "
       "seed, p = 9e-5), even 0.3108 / 0.3091 m (in every seed, p = 0.1), coarse 0.3233 / 0.3213 m (p = "
       "0.24). Neither 0.6 m of free start-up slope below the bin, nor "
       "Coulomb friction alone on the chute (dashpot mode 3 there), nor a gate lifted at 0.5 or 1.0 m/s "
       "separated them the paper's way (scenes/CALIBRATION.md): the model's start-up angle does not move "
       "the deposit out. It does bring the flow sooner: half the mass passes the outlet 0.08, 0.08 and "
       "0.05 s sooner at 60 deg than at 50 deg (fine, even, coarse; 1.303 against 1.382 s for the fine "
       "material), as the paper's 'the larger the angle, the faster the initial velocity' (3.2) has it; "
       "the deposits still land in the same place, the steeper start's a few millimetres nearer."},
      {"C6",
       "In the lab's full-scale ensemble (scenes/CALIBRATION.md: five seeds of every group) the fine "
       "material's coarse share of the middle third is larger at 60 deg in every seed (0.410 against "
       "0.393, p = 0.0004), as the paper has it; the even and coarse "
       "materials' shares differ within the seeds' scatter (even 0.707 / 0.703, coarse 0.908 / 0.911 at "
       "50 / 60 deg; p = 0.44 and 0.21), and the reach up the opposite bank lies within one 0.02 m cell "
       "of the grid at every gradation (0.23-0.26 m). The start-up angle acts only over the 0.1 m between "
       "the gate and the knee: the larger one brings the flow sooner and the deposit no farther (C5)."},
      {"C7",
       "The centroid moves by centimetres between gradations; at a reduced scale a few large spheres at the "
       "opposite bank move it as much as the gradation does."},
      {"C8",
       "The comparison reads 'flatter' as a lower maximum thickness: in the lab's full-scale ensemble "
       "(scenes/CALIBRATION.md: five seeds of every group) it orders nothing (60 deg: 0.312, 0.308, "
       "0.318 m; 50 deg: 0.312, 0.322, 0.311 m). The paper's 'no longer smooth' contour is read as the "
       "outline's roughness (1 - hull perimeter / perimeter): it rises from the even to the coarse "
       "material at both angles (60 deg: 0.047 to 0.060, p = 0.003; 50 deg: 0.049 to 0.061, p = 0.056), "
       "as the paper has it, while the fine and the even outlines differ within the scatter (60 deg: "
       "0.050 against 0.047, p = 0.29; 50 deg: 0.046 against 0.049, p = 0.3). The outline irregularity "
       "(1 - plan area / hull area, how concave the outline is; shown, not counted) falls with coarseness "
       "at both angles (60 deg: 0.345, 0.321, 0.301, its first step with p = 0.044): the coarse outline "
       "is drawn round fewer, larger discs. The profile roughness rises with coarseness at both angles "
       "(60 deg: 0.0093, 0.0114, 0.0142 m; 50 deg: 0.0103, 0.0140, 0.0150 m; from the fine to the even "
       "material at 50 deg with p = 0.03), as the "
       "paper has it; at scale 2 the fine groups doubled it (spheres twice the size stand twice as high "
       "out of the profile). The widths compare only seeds whose outline closes before the end walls "
       "(single spheres along the V join some outlines to an end wall); they differ by less than their "
       "spread. The paper says 'flat and narrow' of the plan contour (section 3.3, Fig. 7a), which a "
       "thickness does not measure; without the paper's figures the reading is kept and marked here. "
       "'Narrow' is said of Fig. 7a's 60 deg tests alone (conclusion 3 has 'more flat and uneven'), so "
       "the width counts at 60 deg."},
      {"C9",
       "The fine-zone area counts grid cells more than half fine by mass; at a reduced scale the fine class "
       "(d <= 10 mm x scale) is a small share of the coarse gradation's mass, so its zone is a few cells."},
      {"C10",
       "The heights are the mean surface of the centre-line profile over each side of the trench (the "
       "highest point, read before, was set by single large spheres near the crests and ordered no "
       "gradation). The paper states the claim of its 60 deg tests (Fig. 8) and of its own simulation "
       "(section 4.2, Fig. 12, 60 deg) and in no conclusion, so it counts at 60 deg and the 50 deg "
       "comparison is shown beside it. In the lab's calibration ensemble (scenes/CALIBRATION.md: five seeds "
       "a group, the fine groups at scale 2) the inner side falls with coarseness at both angles in every "
       "seed (60 deg: 0.344, 0.316, 0.301 m; 50 deg: 0.338, 0.313, 0.296 m) and the outer side rises at 60 "
       "deg beyond the spread (0.270, 0.292, 0.306 m); at 50 deg it rises in 4 of 5 seeds (0.283, 0.297, "
       "0.311 m), from the fine to the even material by 0.014 m against a spread of 0.015 m. The trend is "
       "the paper's climbing: the coarser the fill, the more of the deposit lies on the opposite bank (C7, "
       "C11)."},
      {"C11",
       "The profile angle is the slope of a least-squares line through the centre-line profile across the "
       "trench, positive rising towards the opposite bank. In the lab's calibration ensemble "
       "(scenes/CALIBRATION.md) it rises with coarseness beyond the seeds' spread at both angles (60 deg: "
       "-14.7, -4.5, +1.2 deg; 50 deg: -11.0, -2.9, +3.2 deg): the fine and even deposits stand highest on "
       "the landslide bank's side, the coarse ones climb the opposite bank. A few large spheres in the "
       "profile's 0.1 m band move one run's angle by 2-3 deg."},
  };
  const auto found = known.find(id);
  return found == known.end() ? std::string() : found->second;
}

// What the paper's own simulation showed of claim `id`. Section 4.2 ran the three gradations at 60 deg in
// PFC with Tables 2 and 3, compared the movement of group 2 with the photographs (Fig. 11 against Fig. 3)
// and the deposits with the 60 deg tests (Fig. 12 against Fig. 7 and 8): what it names is reproduced.
std::pair<bool, std::string> paper_model_of(const std::string& id) {
  static const std::map<std::string, std::pair<bool, std::string>> known = {
      {"C1",
       {true,
        "Reproduced: 'large particles gather in advance on the opposite side of the valley, while small "
        "particles lag behind on the side of the landslide bank' (4.2, Fig. 12)."}},
      {"C2",
       {true,
        "Reproduced as a sequence: group 2's simulated movement at t = 0.3-2.0 s (Fig. 11) 'in good "
        "agreement' with the photographs at the same times (Fig. 3)."}},
      {"C3",
       {false,
        "Not compared: section 4.2 compares the flow's shape on the chute and the final deposits, not where "
        "the deposit starts."}},
      {"C4", {false, "Not compared: the paper's simulation gives no times per gradation."}},
      {"C5", {false, "Not simulated: the paper's simulation ran the 60 deg start-up zone only (4.2)."}},
      {"C6", {false, "Not simulated: the paper's simulation ran the 60 deg start-up zone only (4.2)."}},
      {"C7",
       {true,
        "Reproduced: with more coarse particles 'the debris gradually moves towards the opposite bank of the "
        "valley' (4.2, Fig. 12)."}},
      {"C8",
       {false,
        "Not compared: section 4.2 compares the deposits' surface angle, length, size distribution and "
        "contour heights, not their width or unevenness."}},
      {"C9",
       {true,
        "Reproduced: the size distribution 'a high coincidence' with Fig. 7 (b)-(d), small particles behind "
        "on the landslide bank, 'the shape and location of the boundary between large and small particles' "
        "consistent (4.2, Fig. 12)."}},
      {"C10",
       {true,
        "Reproduced: 'the contour lines of the accumulation area on the side of the landslide bank gradually "
        "decrease, while the contour lines on the opposite side of valley gradually increase' (4.2, Fig. "
        "12)."}},
      {"C11",
       {true,
        "Reproduced: with more coarse particles 'the angle of the accumulation area ... gradually increases' "
        "(4.2, Fig. 12's side views)."}},
  };
  const auto found = known.find(id);
  return found == known.end() ? std::pair<bool, std::string>{false, ""} : found->second;
}

ClaimResult make(const std::string& id, const std::string& claim, const std::string& section,
                 const std::string& test, const std::vector<std::vector<Comparison>>& parts) {
  ClaimResult result;
  result.id = id;
  result.claim = claim;
  result.section = section;
  result.test = test;
  result.difference = difference_of(id);
  std::tie(result.paper_model_reproduced, result.paper_model) = paper_model_of(id);
  for (const auto& part : parts)
    result.comparisons.insert(result.comparisons.end(), part.begin(), part.end());
  std::vector<Verdict> verdicts;
  for (const Comparison& o : result.comparisons) {
    if (o.counted) verdicts.push_back(o.verdict);
    for (const std::string& metric_id : o.metric_ids) {
      if (std::find(result.metric_ids.begin(), result.metric_ids.end(), metric_id) == result.metric_ids.end())
        result.metric_ids.push_back(metric_id);
    }
  }
  result.verdict = worst(verdicts);
  return result;
}

}  // namespace

std::vector<std::string> ClaimResult::evidence() const {
  std::vector<std::string> lines;
  for (const Comparison& c : comparisons) lines.push_back(c.line);
  if (lines.empty()) lines.push_back("no group present can test it");
  return lines;
}

std::string gradation_text(std::optional<Gradation> gradation) {
  return gradation ? std::string(sim::gradation_title(*gradation)) : "unknown gradation";
}

std::string gradation_word(std::optional<Gradation> gradation) {
  return gradation ? std::string(sim::gradation_name(*gradation)) : "";
}

std::string verdict_name(Verdict verdict) {
  switch (verdict) {
    case Verdict::agrees:
      return "agrees";
    case Verdict::disagrees:
      return "disagrees";
    case Verdict::undecided:
      return "undecided";
    case Verdict::not_tested:
      break;
  }
  return "not tested";
}

double sample_spread(const GroupMetrics& g, const std::string& metric_id) {
  return metric(metric_id).spread(g);
}

std::string pooled_figure(const GroupMetrics& g, const std::string& metric_id) {
  return figure(g, metric(metric_id));
}

double GroupMetrics::value(const std::string& id) const {
  const auto found = values.find(id);
  return found == values.end() ? kNaN : found->second;
}

std::vector<double> GroupMetrics::sample_values(const std::string& id) const {
  if (const auto found = samples.find(id); found != samples.end()) return found->second;
  if (const auto found = values.find(id); found != values.end()) return {found->second};
  return {};
}

std::vector<GroupMetrics> pool_replicates(const std::vector<GroupMetrics>& runs,
                                          const std::vector<std::uint64_t>& seeds) {
  // Runs of one group in seed order; the groups in the order of their first run.
  std::vector<std::size_t> order(runs.size());
  for (std::size_t k = 0; k < runs.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return a < seeds.size() && b < seeds.size() ? seeds[a] < seeds[b] : a < b;
  });
  const auto same_group = [](const GroupMetrics& a, const GroupMetrics& b) {
    return a.group == b.group && a.start_angle_deg == b.start_angle_deg && a.gradation == b.gradation &&
           a.setup == b.setup && (a.group > 0 || a.label == b.label);
  };
  std::vector<GroupMetrics> pooled;
  std::vector<std::vector<const GroupMetrics*>> members;
  for (const GroupMetrics& run : runs) {
    const auto found =
        std::find_if(pooled.begin(), pooled.end(), [&](const GroupMetrics& g) { return same_group(g, run); });
    if (found == pooled.end()) {
      pooled.push_back(run);
      members.emplace_back();
    }
  }
  for (const std::size_t k : order) {
    for (std::size_t p = 0; p < pooled.size(); ++p) {
      if (same_group(pooled[p], runs[k])) members[p].push_back(&runs[k]);
    }
  }
  // Groups that share a label but not their setup (points of a sweep) are told apart by what differs.
  for (std::size_t p = 0; p < pooled.size(); ++p) {
    std::string differs;
    for (std::size_t q = 0; q < pooled.size(); ++q) {
      if (q == p || pooled[q].label != pooled[p].label) continue;
      for (const auto& [key, value] : pooled[p].setup) {
        const auto other = pooled[q].setup.find(key);
        if ((other == pooled[q].setup.end() || other->second != value) &&
            differs.find(key + " ") == std::string::npos) {
          differs += fmt::format("{}{} {:g}", differs.empty() ? "" : ", ", key, value);
        }
      }
    }
    if (!differs.empty()) pooled[p].label += " [" + differs + "]";
  }
  for (std::size_t p = 0; p < pooled.size(); ++p) {
    GroupMetrics& g = pooled[p];
    g.replicates = static_cast<int>(members[p].size());
    if (g.replicates < 2) continue;
    g.values.clear();
    g.samples.clear();
    for (const GroupMetrics* run : members[p]) {
      for (const auto& [id, value] : run->values) g.samples[id];  // every id any replicate has
      for (const auto& [id, resolution] : run->resolutions)
        g.resolutions[id] = std::max(g.resolutions[id], resolution);
    }
    for (auto& [id, values] : g.samples) {
      for (const GroupMetrics* run : members[p]) values.push_back(run->value(id));
      g.values[id] = Measure{id}.value(g);
    }
  }
  return pooled;
}

double GroupMetrics::resolution(const std::string& id) const {
  const auto found = resolutions.find(id);
  return found == resolutions.end() ? 0.0 : found->second;
}

std::vector<ClaimResult> check_claims(const std::vector<GroupMetrics>& groups) {
  // Every comparison reads its metric with the spread pooled over this report's groups.
  const auto metric = [&groups](const std::string& id) { return pooled_measure(groups, id); };
  const auto greater_than_one = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return x > 1.0; });
  };
  std::vector<ClaimResult> claims;
  claims.push_back(make("C1",
                        "Sorting: coarse particles at the front and the surface of the deposit, fine ones at "
                        "the back and the bottom",
                        "3.1, concl. 1",
                        "every group: front/back and surface/bottom mean-diameter ratios > 1",
                        {per_group(groups, "both > 1",
                                   {{"front/back", metric("front_back_diameter_ratio")},
                                    {"surface/bottom", metric("surface_bottom_diameter_ratio")}},
                                   greater_than_one)}));
  claims.push_back(make(
      "C2",
      "The front enters the valley at about 0.8 s and accumulation is complete at about 2.0 s (even, 60 deg)",
      "3.1", "60 deg even group: entering time within 25% of 0.8 s and completion within 25% of 2.0 s",
      {per_group(
          groups, "within 25%",
          {{"entering s", metric("time_enter_valley_s")},
           {"complete s", metric("time_accumulation_complete_s")}},
          [](const std::vector<double>& v) {
            return std::abs(v[0] - kPaperEnterTime) <= kTimeTolerance * kPaperEnterTime &&
                   std::abs(v[1] - kPaperCompleteTime) <= kTimeTolerance * kPaperCompleteTime;
          },
          [](const GroupMetrics& g) {
            return g.gradation == Gradation::even && std::abs(g.start_angle_deg - 60.0) < 0.5;
          })}));
  claims.push_back(make(
      "C3", "The deposit starts in the middle of the groove and spreads to both sides", "3.1",
      "every group: early deposit within 0.125 m of the chute centre, width then grows by >= 20%",
      {per_group(
          groups, "centred and spreading",
          {{"early offset m", metric("early_centre_offset_m")}, {"spreading ratio", metric("spread_ratio")}},
          [](const std::vector<double>& v) { return v[0] <= kCentredOffset && v[1] >= kSpreadRatio; })}));
  claims.push_back(
      make("C4",
           "The more coarse particles, the shorter the times of entering the valley and of completing "
           "accumulation",
           "3.1, Fig. 5",
           "per start-up angle: both times fall from mainly fine to even to mainly coarse (the time half the "
           "mass has passed the outlet shown, not counted)",
           {along_coarseness(groups, "entering time", metric("time_enter_valley_s"), false),
            along_coarseness(groups, "completion time", metric("time_accumulation_complete_s"), false),
            shown_beside(along_coarseness(groups, "half the mass past the outlet",
                                          metric("time_half_past_outlet_s"), false),
                         "the paper times the front edge, not the bulk")}));
  claims.push_back(
      make("C5",
           "A larger start-up angle puts the deposit farther from the chute outlet, nearer the opposite bank",
           "3.2, concl. 2", "per gradation: centroid distance from the outlet larger at the larger angle",
           {along_angle(groups, "outlet distance", metric("outlet_distance_m"))}));
  claims.push_back(
      make("C6",
           "With a larger start-up angle coarse particles overturn at the opposite bank and also lie in the "
           "middle",
           "3.2, concl. 2",
           "per gradation: coarse share of the middle third and reach up the opposite bank larger at the "
           "larger angle",
           {along_angle(groups, "coarse share of the middle third", metric("coarse_share_middle_third")),
            along_angle(groups, "opposite-bank reach", metric("opposite_bank_reach_m"))}));
  claims.push_back(make("C7",
                        "The more coarse particles, the farther the deposit moves, towards the opposite bank",
                        "3.3, concl. 3", "per start-up angle: deposit centroid x rises with coarseness",
                        {along_coarseness(groups, "centroid x", metric("centroid_x_m"), true)}));
  claims.push_back(make(
      "C8",
      "The more coarse particles, the flatter, narrower and more uneven the deposit's outline and surface",
      "3.3, concl. 3",
      "per start-up angle, with coarseness: maximum thickness falls, outline roughness and profile "
      "roughness rise; the width falls at 60 deg ('narrow' is said of Fig. 7a's 60 deg tests alone; 50 deg "
      "shown, not counted); the outline irregularity shown, not counted",
      {along_coarseness(groups, "maximum thickness", metric("max_thickness_m"), false),
       along_coarseness(groups, "width", metric("deposit_width_m"), false, kPaperGradationAngle),
       along_coarseness(groups, "outline roughness", metric("outline_roughness"), true),
       along_coarseness(groups, "profile roughness", metric("profile_roughness_m"), true),
       shown_beside(along_coarseness(groups, "outline irregularity", metric("outline_irregularity"), true),
                    "it measures how concave the outline is, not how smooth its edge is")}));
  claims.push_back(
      make("C9",
           "The more coarse particles, the smaller the fine-particle zone, shrinking to the middle of the "
           "rear edge",
           "3.3, concl. 3", "per start-up angle: fine-zone area falls with coarseness",
           {along_coarseness(groups, "fine-zone area", metric("fine_zone_area_m2"), false)}));
  claims.push_back(make(
      "C10",
      "The more coarse particles, the lower the inner (landslide-bank) height and the higher the outer one",
      "3.3, Fig. 8, 4.2",
      "at 60 deg (Fig. 8 and the paper's simulation; 50 deg shown, not counted), with coarseness: inner-bank "
      "height falls, outer-bank height rises",
      {along_coarseness(groups, "inner-bank height", metric("inner_bank_height_m"), false,
                        kPaperGradationAngle),
       along_coarseness(groups, "outer-bank height", metric("outer_bank_height_m"), true,
                        kPaperGradationAngle)}));
  // The paper's angle is the profile's rise towards the opposite bank ("climbing", 3.3; "the angle of the
  // accumulation area tending to the bank of the landslide gradually increases", 4.2): the signed angle,
  // not its size (a profile tilting ever more towards the landslide bank would be the opposite trend).
  claims.push_back(make("C11", "The more coarse particles, the steeper the deposit profile",
                        "3.3, 4.2, concl. 3",
                        "per start-up angle: the profile angle (rising towards the opposite bank) rises with "
                        "coarseness",
                        {along_coarseness(groups, "profile angle deg", metric("profile_angle_deg"), true)}));
  return claims;
}

}  // namespace debrislab::report
