// The paper's claims checked against the groups' metrics (docs/design.md "Metrics and the paper's claims").
//
// Each claim is one or more stated comparisons of metrics across the groups present:
//   - per group: a condition every group must meet (C1, C2, C3);
//   - along coarseness: for each start-up angle, the groups ordered mainly fine < even < mainly coarse must
//     show a strictly monotonic metric (C4, C7-C11);
//   - along the start-up angle: for each gradation, the larger angle must give the larger metric (C5, C6).
// A comparison counts where the paper makes it: a claim stated only of the 60 deg tests (its figures of
// section 3.3 and its own simulation, section 4.2) and in no conclusion counts at 60 deg (C8's width, C10);
// its 50 deg comparison is shown and marked as not counted.
// Groups may pool several runs (seeds, pool_replicates): a comparison then reads the means, and two means
// that Welch's two-sided t-test at 5% cannot tell apart (t(0.975, df) sqrt(sd1^2 / n1 + sd2^2 / n2), sd the
// sample standard deviations over the seeds; a group of one seed beside groups with seeds takes the spread
// pooled over those), or that differ by no more than the metric's resolution (Metric::resolution: a grid
// cell, an event's check interval), are too close to tell apart. Each comparison also says in how many
// seeds it holds (replicates paired in seed order). A comparison with missing groups or NaN values is not
// tested. A claim disagrees when any tested comparison fails, is undecided when none fails but one is too
// close to tell, agrees when every tested comparison holds (its figures are shown either way), and is not
// tested when none could run.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "debrislab/sim/gradation_name.hpp"

namespace debrislab::report {

/// The paper's three gradations, one vocabulary with the scenes' (debrislab/sim/gradation_name.hpp).
using sim::Gradation;

/// For readers: the paper's words ("mainly coarse"), "unknown gradation" for a run without one.
std::string gradation_text(std::optional<Gradation> gradation);
/// For data files: the scenes' word ("coarse"), "" for a run without one.
std::string gradation_word(std::optional<Gradation> gradation);

/// One test group's metric values (metric id -> value) and what identifies it.
struct GroupMetrics {
  std::string label;  ///< e.g. "group 2"
  int group = 0;      ///< the paper's group number (0: none)
  double start_angle_deg = 0.0;
  std::optional<Gradation> gradation;  ///< none: a run that does not say
  /// The scene's parameters that define the experiment (the run file's parameters but those a run measures:
  /// settling, release point, wall time): runs pool only when these are equal too.
  std::map<std::string, double> setup;
  int replicates = 1;  ///< runs pooled into this group: the same group, start-up angle, gradation and setup
  std::map<std::string, double> values;       ///< metric id -> value; with replicates, their mean
  std::map<std::string, double> resolutions;  ///< metric id -> Metric::resolution
  /// metric id -> each replicate's value, in seed order (absent: the one value in `values`)
  std::map<std::string, std::vector<double>> samples;
  /// The value of metric `id` (the replicates' mean), NaN if absent.
  double value(const std::string& id) const;
  /// Each replicate's value of metric `id`: `samples`, else the one value, else none.
  std::vector<double> sample_values(const std::string& id) const;
  /// The resolution of metric `id`, 0 if absent.
  double resolution(const std::string& id) const;
};

/// The sample standard deviation of metric `metric_id` over the group's replicates with a value (0 for fewer
/// than two): the seeds' scatter the claims' test of means starts from.
double sample_spread(const GroupMetrics& g, const std::string& metric_id);

/// A metric of a group as the claims show it: the mean, with the sample standard deviation when the group
/// pools several seeds ("0.345", "0.345 +/- 0.012", "1.81 +/- 0 (1 of 3 seeds)" when some had none), "n/a".
std::string pooled_figure(const GroupMetrics& g, const std::string& metric_id);

enum class Verdict { agrees, disagrees, undecided, not_tested };
std::string verdict_name(Verdict verdict);  ///< "agrees", "disagrees", "undecided", "not tested"

/// One step of a comparison along coarseness or the start-up angle: from one group's mean to the next's.
struct ComparisonStep {
  int from_group = 0;  ///< the groups' test-group numbers (GroupMetrics::group)
  int to_group = 0;
  double from_mean = 0.0;
  double to_mean = 0.0;
  /// Welch's two-sided p of the difference; NaN without a spread to test with (single runs) or without a
  /// value of either group.
  double p_value = std::numeric_limits<double>::quiet_NaN();
  Verdict verdict = Verdict::not_tested;
};

/// One comparison of a claim: its line of figures with the outcome, and for a comparison across groups the
/// steps it is made of (none for a condition each group must meet, C1-C3).
struct Comparison {
  Verdict verdict = Verdict::not_tested;
  std::string line;
  bool counted = true;  ///< false: shown beside the claim's comparisons, not part of its verdict
  std::vector<std::string> metric_ids;  ///< what it compares
  std::vector<ComparisonStep> steps;
};

/// One row of the claims table.
struct ClaimResult {
  std::string id;                       ///< C1 ... C11
  std::string claim;                    ///< the paper's statement
  std::string section;                  ///< where the paper makes it
  std::string test;                     ///< the stated comparison
  std::vector<Comparison> comparisons;  ///< the measured figures, one comparison a line, with its outcome
  std::vector<std::string> metric_ids;  ///< the metrics its comparisons read, in order, each once
  /// What is known of why the lab can differ from the paper here, and which parameter or metric moves it
  /// (shown in the report's "Where the lab and the paper differ" when the claim does not agree).
  std::string difference;
  /// Whether the paper's own simulation (section 4.2: PFC, the three gradations at 60 deg) was shown to
  /// reproduce the claim, and `paper_model` says where, or why it was not.
  bool paper_model_reproduced = false;
  std::string paper_model;
  Verdict verdict = Verdict::not_tested;

  /// The comparisons' lines, in order ("no group present can test it" when there is none).
  std::vector<std::string> evidence() const;
};

/// Pools runs of one group (the same group number, start-up angle and gradation: replicates that differ by
/// seed) into one GroupMetrics: each metric's mean over the replicates where it is finite, and its samples.
/// `seeds` orders the replicates; groups keep the order of their first run.
std::vector<GroupMetrics> pool_replicates(const std::vector<GroupMetrics>& runs,
                                          const std::vector<std::uint64_t>& seeds);

/// Checks every claim C1-C11 on the groups present.
std::vector<ClaimResult> check_claims(const std::vector<GroupMetrics>& groups);

}  // namespace debrislab::report
