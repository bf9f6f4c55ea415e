// metrics.json and metrics.csv: the report's numbers for users' own tools.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "debrislab/report/report.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"

namespace debrislab::report {

namespace {

using nlohmann::json;

json value_or_null(double value) {
  return std::isnan(value) || std::isinf(value) ? json(nullptr) : json(value);
}

json array_or_null(const std::vector<double>& values) {
  json out = json::array();
  for (const double v : values) out.push_back(value_or_null(v));
  return out;
}

}  // namespace

void write_metrics_json(const ReportInput& input, const std::vector<ClaimResult>& claims,
                        const std::string& path) {
  json root;
  root["title"] = input.title;
  root["thickness"] = "vertical, top of the debris above the valley surface";
  json definitions = json::array();
  for (const Metric& m : metric_definitions()) {
    definitions.push_back({{"id", m.id}, {"name", m.name}, {"unit", m.unit}, {"definition", m.definition}});
  }
  root["definitions"] = definitions;
  json runs = json::array();
  for (const RunReport& run : input.runs) {
    json r;
    r["label"] = run.identity.label;
    r["group"] = run.identity.group;
    r["start_angle_deg"] = run.identity.start_angle_deg;
    r["gradation"] = gradation_word(run.identity.gradation);
    const RunProvenance& p = run.provenance;
    r["provenance"] = {{"run_path", p.run_path},
                       {"code_version", p.code_version},
                       {"resumed_by", p.resumed_by},
                       {"scene_path", p.scene_path},
                       {"scene_hash", p.scene_hash},
                       {"seed", p.seed},
                       {"thread_count", p.thread_count},
                       {"time_step", p.time_step},
                       {"simulated_time", p.simulated_time},
                       {"wall_time", value_or_null(p.wall_time >= 0.0 ? p.wall_time : NAN)},
                       {"at_rest", p.not_at_rest.empty()}};
    json metrics = json::object();
    for (const Metric& m : run.metrics.metrics)
      metrics[m.id] = {{"value", value_or_null(m.value)}, {"unit", m.unit}, {"resolution", m.resolution}};
    r["metrics"] = metrics;
    const Profile& profile = run.metrics.profile;
    r["profile"] = {{"x", profile.x},
                    {"surface_z", array_or_null(profile.surface_z)},
                    {"valley_z", profile.valley_z},
                    {"fit_intercept", value_or_null(profile.fit_intercept)},
                    {"fit_slope", value_or_null(profile.fit_slope)}};
    json loops = json::array();
    for (const auto& loop : run.metrics.outline.loops) loops.push_back(loop);
    r["outline"] = loops;
    const ThicknessGrid& grid = run.metrics.thickness;
    r["thickness_grid"] = {{"x0", grid.x0}, {"y0", grid.y0}, {"cell", grid.cell},
                           {"nx", grid.nx}, {"ny", grid.ny}, {"thickness", array_or_null(grid.thickness)}};
    runs.push_back(r);
  }
  root["runs"] = runs;
  json claim_rows = json::array();
  for (const ClaimResult& c : claims) {
    json comparisons = json::array();
    for (const Comparison& k : c.comparisons) {
      json steps = json::array();
      for (const ComparisonStep& s : k.steps) {
        steps.push_back({{"from_group", s.from_group},
                         {"to_group", s.to_group},
                         {"from_mean", value_or_null(s.from_mean)},
                         {"to_mean", value_or_null(s.to_mean)},
                         {"p_value", value_or_null(s.p_value)},
                         {"verdict", verdict_name(s.verdict)}});
      }
      comparisons.push_back({{"line", k.line},
                             {"metrics", k.metric_ids},
                             {"counted", k.counted},
                             {"verdict", verdict_name(k.verdict)},
                             {"steps", steps}});
    }
    claim_rows.push_back(
        {{"id", c.id},
         {"claim", c.claim},
         {"section", c.section},
         {"comparison", c.test},
         {"evidence", c.evidence()},
         {"comparisons", comparisons},
         {"metrics", c.metric_ids},
         {"paper_simulation", {{"reproduced", c.paper_model_reproduced}, {"text", c.paper_model}}},
         {"verdict", verdict_name(c.verdict)}});
  }
  root["claims"] = claim_rows;
  write_output_file(path, root.dump(1) + "\n", "metrics file");
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

void write_metrics_csv(const ReportInput& input, const std::string& path) {
  std::ostringstream out;
  out << "run,run_file,seed,group,start_angle_deg,gradation,metric,unit,value\n";
  for (const RunReport& run : input.runs) {
    for (const Metric& m : run.metrics.metrics) {
      out << csv_field(run.identity.label) << ',' << csv_field(run.provenance.run_path) << ','
          << run.provenance.seed << ',' << run.identity.group << ','
          << fmt::format("{:g}", run.identity.start_angle_deg) << ','
          << csv_field(gradation_word(run.identity.gradation)) << ',' << m.id << ',' << m.unit << ','
          << (std::isnan(m.value) ? "" : fmt::format("{:.17g}", m.value)) << '\n';
    }
  }
  write_output_file(path, out.str(), "metrics file");
}

}  // namespace debrislab::report
