#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "debrislab/report/charts.hpp"
#include "debrislab/report/report.hpp"
#include "debrislab/sim/run_file.hpp"
#include "debrislab/sim/run_parameters.hpp"

namespace debrislab::report {

namespace {

namespace fs = std::filesystem;

std::string number(double value) {
  return std::isnan(value) ? "n/a" : fmt::format("{:.4g}", value);
}

// A lab run's scale, 1 when it does not say.
double scale_of(const RunReport& run) {
  const auto scale = run.parameters.find("scale");
  return scale == run.parameters.end() ? 1.0 : scale->second;
}

// A run section's heading: the run's title (or its group, start-up angle and gradation), then for a lab run
// its seed and any reduced scale, so that the seeds of an ensemble have headings of their own.
std::string run_title(const RunReport& run) {
  const GroupMetrics& g = run.identity;
  const auto label = run.labels.find("title");
  std::string title = g.group > 0 ? fmt::format("Group {}", g.group) : g.label;
  if (g.group > 0 && label != run.labels.end()) {
    // A lab scene's title names its group already: "Group 2: even gradation, 60 deg start-up zone".
    title = label->second.rfind(title, 0) == 0 ? label->second : title + ": " + label->second;
  } else {
    if (g.start_angle_deg > 0.0) title += fmt::format(" ({:g} deg start-up", g.start_angle_deg);
    if (g.gradation) title += ", " + gradation_text(g.gradation);
    if (g.start_angle_deg > 0.0) title += ")";
  }
  if (g.group > 0) {
    title += fmt::format(", seed {}", run.provenance.seed);
    if (scale_of(run) != 1.0) title += fmt::format(", scale {:g}", scale_of(run));
  }
  return title;
}

// A group's short name: "G2" (a generic run: its label).
std::string column_name(const GroupMetrics& g) {
  return g.group > 0 ? fmt::format("G{}", g.group) : g.label;
}

// Each run's short name in the tables: its group's ("G2") when the report has one run of the group, with
// its seed when it has several ("G2 s3"), and its scale too when seeds repeat at several scales ("G1 s1
// x2"); a name still shared gets the run's place in the report ("#7").
class RunNames {
 public:
  explicit RunNames(const std::vector<RunReport>& runs) : runs_(runs) {
    const auto add = [&](const std::function<std::string(const RunReport&)>& suffix) {
      std::map<std::string, int> count;
      for (const std::string& name : names_) ++count[name];
      for (std::size_t k = 0; k < runs.size(); ++k) {
        if (count[names_[k]] > 1) names_[k] += suffix(runs[k]);
      }
    };
    for (const RunReport& run : runs) names_.push_back(column_name(run.identity));
    add([](const RunReport& run) { return fmt::format(" s{}", run.provenance.seed); });
    add([](const RunReport& run) { return fmt::format(" x{:g}", scale_of(run)); });
    std::size_t place = 0;
    add([&place](const RunReport&) { return fmt::format(" #{}", ++place); });
  }
  /// The name of `run`, an element of the runs the names were made for.
  const std::string& operator()(const RunReport& run) const {
    return names_.at(static_cast<std::size_t>(&run - runs_.data()));
  }

 private:
  const std::vector<RunReport>& runs_;
  std::vector<std::string> names_;
};

// The names of the runs whose provenance field `note` is not empty, joined by ", ".
std::string runs_noted(const std::vector<RunReport>& runs, const RunNames& name_of,
                       std::string RunProvenance::*note) {
  std::string names;
  for (const RunReport& run : runs) {
    if (!(run.provenance.*note).empty()) names += (names.empty() ? "" : ", ") + name_of(run);
  }
  return names;
}

// "03-top-view.png" -> "top view".
std::string caption_from_file(const fs::path& path) {
  std::string stem = path.stem().string();
  std::size_t start = 0;
  while (start < stem.size() && (std::isdigit(static_cast<unsigned char>(stem[start])) != 0)) ++start;
  if (start < stem.size() && (stem[start] == '-' || stem[start] == '_')) ++start;
  stem = stem.substr(start);
  std::replace(stem.begin(), stem.end(), '_', ' ');
  std::replace(stem.begin(), stem.end(), '-', ' ');
  return stem;
}

std::vector<fs::path> pngs_in(const fs::path& directory) {
  std::vector<fs::path> files;
  if (!fs::is_directory(directory)) return files;
  for (const auto& entry : fs::directory_iterator(directory)) {
    if (entry.is_regular_file() && entry.path().extension() == ".png") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The renderer's caption in "<stem>.txt" beside the figure, else one made of the file name.
std::string caption_of(const fs::path& png) {
  fs::path text = png;
  text.replace_extension(".txt");
  std::ifstream in(text);
  std::string caption;
  if (in && std::getline(in, caption) && !caption.empty()) return caption;
  return caption_from_file(png);
}

Figure figure_for(const fs::path& png) {
  Figure f{caption_of(png), png.string(), "", nullptr};
  for (const char* extension : {".pdf", ".svg"}) {
    fs::path vector = png;
    vector.replace_extension(extension);
    if (fs::is_regular_file(vector)) {
      f.vector_path = vector.string();
      break;
    }
  }
  return f;
}

// The scene parameters by what they describe (run_parameters.hpp); the flume's derived points go to the
// appendix, parameters this version does not know under "unknown".
std::string_view topic_name(const std::string& key) {
  using runfile::ParameterTopic;
  const auto meaning = runfile::parameter_meaning(key);
  if (!meaning) return "unknown";
  switch (meaning->topic) {
    case ParameterTopic::flume:
      return "flume";
    case ParameterTopic::valley:
      return "valley";
    case ParameterTopic::bin:
      return "bin";
    case ParameterTopic::derived_point:
      return "derived points";
    case ParameterTopic::material:
      return "material and friction";
    case ParameterTopic::rest:
      return "rest criterion";
    case ParameterTopic::measured:
      return "measured by the run";
    case ParameterTopic::report:
      return "report settings";
  }
  return "unknown";
}

std::string with_unit(const std::string& key) {
  const auto meaning = runfile::parameter_meaning(key);
  return meaning && meaning->unit != "1" ? fmt::format("{} [{}]", key, meaning->unit) : key;
}

// What a reader looks for first: per group, the times, where the deposit lies and how it sorted, over seeds.
Section summary_section(const ReportInput& input, const std::vector<ClaimResult>& claims) {
  Section summary{"Summary", 1, {}};
  const std::vector<GroupMetrics> groups = group_metrics(input);
  int tally[4] = {0, 0, 0, 0};
  for (const ClaimResult& c : claims) ++tally[static_cast<int>(c.verdict)];
  summary.blocks.push_back(Paragraph{fmt::format(
      "{} run{} of {} group{}. Of the paper's {} claims, {} agree{}, {} disagree{}, {} {} undecided (too "
      "close to tell: within the seeds' scatter or the metrics' resolution) and {} could not be tested with "
      "these groups; the claims table and "
      "\"Where the lab and the paper differ\" follow.",
      input.runs.size(), input.runs.size() == 1 ? "" : "s", groups.size(), groups.size() == 1 ? "" : "s",
      claims.size(), tally[0], tally[0] == 1 ? "s" : "", tally[1], tally[1] == 1 ? "s" : "", tally[2],
      tally[2] == 1 ? "is" : "are", tally[3])});
  {
    // The paper's own simulation (section 4.2) was shown to reproduce some claims only: the others are the
    // experiment's alone, which no model of the paper's was compared with.
    std::string reproduced;
    int agree = 0, count = 0;
    for (const ClaimResult& c : claims) {
      if (!c.paper_model_reproduced) continue;
      reproduced += (reproduced.empty() ? "" : ", ") + c.id;
      ++count;
      if (c.verdict == Verdict::agrees) ++agree;
    }
    if (count > 0) {
      summary.blocks.push_back(Paragraph{fmt::format(
          "The paper's own simulation (section 4.2: PFC with its Tables 2 and 3, the three gradations at 60 "
          "deg) was shown to reproduce {} of the claims ({}); the lab agrees with {} of those. The others "
          "are the experiment's alone, which the paper did not compare its simulation with (the claims "
          "table's column \"paper's simulation\", and \"Where the lab and the paper differ\").",
          count, reproduced, agree)});
    }
  }
  // Two tables of a few columns each, so that they read on paper too.
  using Columns = std::vector<std::pair<std::string, std::string>>;
  const auto results = [&](const std::string& caption, const Columns& columns) {
    Table table{caption + " (mean +/- sample standard deviation over the seeds)",
                {"group", "start-up", "gradation", "seeds"},
                {}};
    for (const auto& [id, heading] : columns) table.header.push_back(heading);
    for (const GroupMetrics& g : groups) {
      std::vector<std::string> row = {
          g.group > 0 ? fmt::format("{}", g.group) : g.label,
          g.start_angle_deg > 0.0 ? fmt::format("{:g} deg", g.start_angle_deg) : "",
          gradation_text(g.gradation), std::to_string(g.replicates)};
      for (const auto& [id, heading] : columns) row.push_back(pooled_figure(g, id));
      table.rows.push_back(row);
    }
    summary.blocks.push_back(table);
  };
  results("When and where", {{"time_enter_valley_s", "front enters s"},
                             {"time_accumulation_complete_s", "complete s"},
                             {"trench_mass_share", "in the trench"},
                             {"outlet_distance_m", "centroid from outlet m"},
                             {"centroid_x_m", "centroid x m"}});
  results("Shape and sorting", {{"opposite_bank_reach_m", "reach up opposite bank m"},
                                {"max_thickness_m", "max thickness m"},
                                {"front_back_diameter_ratio", "front/back diameter"},
                                {"surface_bottom_diameter_ratio", "surface/bottom diameter"}});
  Table verdicts{"The paper's claims", {"id", "claim", "verdict"}, {}};
  for (const ClaimResult& c : claims) verdicts.rows.push_back({c.id, c.claim, verdict_name(c.verdict)});
  summary.blocks.push_back(verdicts);
  return summary;
}

}  // namespace

std::vector<GroupMetrics> group_metrics(const ReportInput& input) {
  std::vector<GroupMetrics> runs;
  std::vector<std::uint64_t> seeds;
  for (const RunReport& run : input.runs) {
    GroupMetrics g = run.identity;
    // What a run measures rather than what its scene sets is left out of the setup that pooling compares.
    for (const auto& [key, value] : run.parameters) {
      const auto meaning = runfile::parameter_meaning(key);
      if (!meaning || meaning->topic != runfile::ParameterTopic::measured) g.setup[key] = value;
    }
    for (const Metric& m : run.metrics.metrics) {
      g.values[m.id] = m.value;
      g.resolutions[m.id] = m.resolution;
    }
    runs.push_back(g);
    seeds.push_back(run.provenance.seed);
  }
  return pool_replicates(runs, seeds);
}

RunFigures collect_figures(const std::string& figures_directory, const std::string& run_name) {
  RunFigures figures;
  if (figures_directory.empty()) return figures;
  const fs::path run_directory = fs::path(figures_directory) / run_name;
  for (const fs::path& png : pngs_in(run_directory)) figures.figures.push_back(figure_for(png));
  if (const fs::path model = run_directory / "deposit.gltf"; fs::is_regular_file(model)) {
    figures.deposit_model = Model{caption_of(model), model.string()};
  }
  for (const fs::path& png : pngs_in(run_directory / "highspeed")) {
    // The renderer's animation of the frames (*.apng.png) sits beside them.
    if (png.stem().string().ends_with(".apng")) {
      figures.highspeed_animation = png.string();
    } else {
      figures.highspeed_frames.push_back(png.string());
    }
  }
  return figures;
}

std::vector<Figure> collect_comparison_figures(const std::string& figures_directory) {
  std::vector<Figure> figures;
  if (figures_directory.empty()) return figures;
  for (const fs::path& png : pngs_in(figures_directory)) figures.push_back(figure_for(png));
  return figures;
}

Document build_document(const ReportInput& input, const std::vector<ClaimResult>& claims) {
  const RunNames name_of(input.runs);
  Document doc;
  doc.title = input.title;
  doc.subtitle =
      fmt::format("{} run{}; metrics defined in the table \"Metric definitions\"; thickness is vertical",
                  input.runs.size(), input.runs.size() == 1 ? "" : "s");

  doc.sections.push_back(summary_section(input, claims));
  // Then the claims and what differs; the comparison across groups, each run, provenance and definitions
  // after them (pushed below in that order).

  Section provenance{"Provenance", 1, {}};
  // Two tables of a few columns each, so that no heading is squeezed to a letter a line on paper.
  Table runs{"Runs", {"run", "run file", "scene", "seed", "status"}, {}};
  Table details{"How each run was made",
                {"run", "code version", "scene SHA-256", "threads", "time step s", "simulated s",
                 "wall time s", "lost particles"},
                {}};
  for (const RunReport& run : input.runs) {
    const RunProvenance& p = run.provenance;
    runs.rows.push_back({name_of(run), fs::path(p.run_path).filename().string(), p.scene_path,
                         std::to_string(p.seed),
                         !p.incomplete.empty()    ? "INCOMPLETE: " + p.incomplete
                         : !p.not_at_rest.empty() ? "complete, NOT AT REST: " + p.not_at_rest
                                                  : "complete"});
    details.rows.push_back(
        {name_of(run),
         p.resumed_by.empty() ? p.code_version : p.code_version + ", resumed by " + p.resumed_by,
         p.scene_hash.substr(0, 16), std::to_string(p.thread_count), fmt::format("{:.3g}", p.time_step),
         fmt::format("{:.3g}", p.simulated_time),
         p.wall_time >= 0.0 ? fmt::format("{:.1f}", p.wall_time) : "n/a",
         p.lost_count == 0 ? std::string("none")
                           : fmt::format("{} ({:.3g} kg, {:.2g}% of the mass)", p.lost_count, p.lost_mass,
                                         100.0 * p.lost_mass / p.total_mass)});
  }
  provenance.blocks.push_back(runs);
  provenance.blocks.push_back(details);
  // The files the scenes read (gradation curves, meshes): which contents each run was made of, one row a
  // file and its contents, with the runs that read them.
  Table inputs{
      "Files the scenes read besides their text, as the runs recorded them", {"file", "SHA-256", "runs"}, {}};
  const bool recorded = std::any_of(input.runs.begin(), input.runs.end(), [](const RunReport& run) {
    return run.provenance.input_files.has_value();
  });
  std::map<std::pair<std::string, std::string>, std::string> readers;  // (path, digest) -> the runs
  std::string unrecorded;
  const auto add_run = [](std::string& list, const std::string& name) {
    list += (list.empty() ? "" : ", ") + name;
  };
  for (const RunReport& run : input.runs) {
    if (!recorded) break;  // run files of an earlier version only: no table
    if (!run.provenance.input_files) {
      add_run(unrecorded, name_of(run));
      continue;
    }
    for (const runfile::InputFile& file : runfile::parse_input_file_lines(*run.provenance.input_files)) {
      add_run(readers[{file.path, file.sha256.substr(0, 16)}], name_of(run));
    }
  }
  for (const auto& [file, runs] : readers) inputs.rows.push_back({file.first, file.second, runs});
  if (!unrecorded.empty())
    inputs.rows.push_back({"not recorded (run files of an earlier version)", "", unrecorded});
  if (!inputs.rows.empty()) provenance.blocks.push_back(inputs);

  std::vector<Section> run_sections;
  for (const RunReport& run : input.runs) {
    Section section{run_title(run) + (run.provenance.incomplete.empty() ? "" : " [INCOMPLETE RUN]"), 1, {}};
    if (!run.provenance.incomplete.empty()) {
      section.blocks.push_back(
          Paragraph{fmt::format("This run is incomplete: {}. Its figures and metrics are those of its last "
                                "frame (t = {:.4g} s), not "
                                "of a finished deposit.",
                                run.provenance.incomplete, run.provenance.simulated_time)});
    }
    if (!run.provenance.not_at_rest.empty()) {
      section.blocks.push_back(Paragraph{"This run is not at rest at its end: " + run.provenance.not_at_rest +
                                         ". Its metrics are those of that frame."});
    }
    if (run.provenance.lost_count > 0) {
      section.blocks.push_back(Paragraph{fmt::format(
          "{} particle{} ({:.3g} kg, {:.2g}% of the mass) left the domain and {} deleted (the run file's "
          "series "
          "\"lost\" says when and where); the metrics and figures below are over the other particles.",
          run.provenance.lost_count, run.provenance.lost_count == 1 ? "" : "s", run.provenance.lost_mass,
          100.0 * run.provenance.lost_mass / run.provenance.total_mass,
          run.provenance.lost_count == 1 ? "was" : "were")});
    }
    // An incomplete run's figures and tables say so in their captions: a figure may be shown on its own.
    const std::string mark =
        run.provenance.incomplete.empty() ? "" : " [INCOMPLETE RUN: " + run.provenance.incomplete + "]";
    for (Figure f : run.figures.figures) {
      f.caption += mark;
      section.blocks.push_back(f);
    }
    if (!run.figures.highspeed_animation.empty() && !run.figures.highspeed_frames.empty()) {
      section.blocks.push_back(Animation{"High-speed view (179 frames per second), slowed down" + mark,
                                         run.figures.highspeed_animation, run.figures.highspeed_frames});
    }
    if (run.figures.deposit_model) {
      Model model = *run.figures.deposit_model;
      model.caption += mark;
      section.blocks.push_back(model);
    }
    if (run.figures.figures.empty() && run.figures.highspeed_frames.empty()) {
      section.blocks.push_back(Paragraph{"No rendered figures were found for this run."});
    }
    Table metrics{"Deposit metrics" + mark, {"metric", "value", "unit"}, {}};
    for (const Metric& m : run.metrics.metrics) metrics.rows.push_back({m.name, number(m.value), m.unit});
    section.blocks.push_back(metrics);
    if (!run.parameters.empty() || !run.labels.empty()) {
      Table parameters{"Scene parameters", {"topic", "parameter", "value"}, {}};
      for (const auto& [key, value] : run.labels) parameters.rows.push_back({"labels", key, value});
      for (const std::string_view topic :
           {"flume", "valley", "bin", "material and friction", "rest criterion", "measured by the run",
            "report settings", "unknown"}) {
        for (const auto& [key, value] : run.parameters) {
          if (topic_name(key) == topic)
            parameters.rows.push_back({std::string(topic), with_unit(key), fmt::format("{:g}", value)});
        }
      }
      section.blocks.push_back(parameters);
    }
    run_sections.push_back(section);
  }

  Section across{"Across groups", 1, {}};
  for (const Figure& f : input.comparison_figures) across.blocks.push_back(f);
  // One column a run; one a group when a group pools several seeds (each run's values are in its section,
  // metrics.csv and metrics.json).
  const std::vector<GroupMetrics> groups = group_metrics(input);
  const bool pooled =
      std::any_of(groups.begin(), groups.end(), [](const GroupMetrics& g) { return g.replicates > 1; });
  Table every{
      pooled ? "Every metric, over each group's seeds (mean +/- sample standard deviation)" : "Every metric",
      {"metric", "unit"},
      {}};
  if (pooled) {
    for (const GroupMetrics& g : groups) {
      every.header.push_back(
          fmt::format("{} ({} seed{})", column_name(g), g.replicates, g.replicates == 1 ? "" : "s"));
    }
  } else {
    for (const RunReport& run : input.runs) every.header.push_back(name_of(run));
  }
  for (const Metric& definition : metric_definitions()) {
    std::vector<std::string> row = {definition.name, definition.unit};
    if (pooled) {
      for (const GroupMetrics& g : groups) row.push_back(pooled_figure(g, definition.id));
    } else {
      for (const RunReport& run : input.runs) row.push_back(number(run.metrics.value(definition.id)));
    }
    every.rows.push_back(row);
  }
  across.blocks.push_back(every);

  Section claims_section{"The paper's claims, checked", 1, {}};
  claims_section.blocks.push_back(
      Paragraph{"Each claim of the paper is a stated comparison of metrics over the groups present. Two "
                "values that differ by no more than their metric's resolution (one cell of the thickness "
                "grid, the interval at which the run looked for an event) are too close to tell apart. A "
                "claim disagrees when any comparison that could run fails, is undecided when none fails but "
                "one is too close to tell, agrees when every one holds, and is not tested when the groups "
                "it needs are missing."});
  Table table{
      "Claims", {"id", "claim", "section", "comparison", "measured", "paper's simulation", "verdict"}, {}};
  for (const ClaimResult& c : claims) {
    std::string evidence;
    for (const auto& line : c.evidence()) evidence += (evidence.empty() ? "" : "\n") + line;
    // The table has the paper_model's verdict ("Reproduced", "Not compared"), the section below its words.
    table.rows.push_back({c.id, c.claim, c.section, c.test, evidence,
                          c.paper_model.substr(0, c.paper_model.find(':')), verdict_name(c.verdict)});
  }
  claims_section.blocks.push_back(table);
  {
    // What the verdicts rest on: how many seeds each group pooled, and at which scale.
    std::map<std::string, std::vector<std::string>> seeds_of;
    std::map<std::string, std::set<std::string>> scales_of;
    std::vector<std::string> group_order;
    for (const RunReport& run : input.runs) {
      const std::string name = column_name(run.identity);
      if (!seeds_of.count(name)) group_order.push_back(name);
      seeds_of[name].push_back(std::to_string(run.provenance.seed));
      if (const auto scale = run.parameters.find("scale"); scale != run.parameters.end()) {
        scales_of[name].insert(fmt::format("{:g}", scale->second));
      }
    }
    std::string basis;
    for (const std::string& name : group_order) {
      std::string list;
      for (const std::string& s : seeds_of[name]) list += (list.empty() ? "" : ", ") + s;
      std::string scales;
      for (const std::string& s : scales_of[name]) scales += (scales.empty() ? "" : " and ") + s;
      basis += fmt::format("{}{}: {} seed{} ({}){}", basis.empty() ? "" : "; ", name, seeds_of[name].size(),
                           seeds_of[name].size() == 1 ? "" : "s", list,
                           scales.empty() ? "" : fmt::format(", scale {}", scales));
    }
    if (const std::string incomplete = runs_noted(input.runs, name_of, &RunProvenance::incomplete);
        !incomplete.empty()) {
      claims_section.blocks.push_back(Paragraph{"INCOMPLETE RUNS are among these verdicts (" + incomplete +
                                                "): their last frames are not finished deposits, so the "
                                                "verdicts that use them are not the lab's."});
    }
    if (const std::string moving = runs_noted(input.runs, name_of, &RunProvenance::not_at_rest);
        !moving.empty()) {
      claims_section.blocks.push_back(Paragraph{
          "RUNS NOT AT REST are among these verdicts (" + moving +
          "): each reached its duration before its debris came to rest, so its last frame may not be its "
          "final deposit."});
    }
    claims_section.blocks.push_back(Paragraph{fmt::format(
        "The verdicts rest on {} run{}: {} (the scale multiplies every diameter; 1 is the paper's). Runs of "
        "one group that differ only by seed are pooled: a comparison reads their means, shown as mean +/- "
        "sample standard deviation, is too close to tell when Welch's two-sided t-test at 5% cannot tell "
        "the means apart (a group of one seed beside groups with seeds takes their pooled spread), and "
        "says in how many seeds it holds.",
        input.runs.size(), input.runs.size() == 1 ? "" : "s", basis)});
  }
  doc.sections.push_back(claims_section);

  // Every claim that does not agree, with its figures and what is known of why.
  Section differ{"Where the lab and the paper differ", 1, {}};
  const bool all_agree = std::all_of(claims.begin(), claims.end(),
                                     [](const ClaimResult& c) { return c.verdict == Verdict::agrees; });
  differ.blocks.push_back(
      Paragraph{all_agree ? "Every claim agrees."
                          : "Each claim that does not agree: what was measured, a chart of each "
                            "quantity it compares over the groups (every seed a dot, the mean "
                            "with one standard deviation either side), what the paper's own "
                            "simulation showed of it, and what is known of why the lab differs "
                            "there and what would move it."});
  doc.sections.push_back(differ);
  for (const ClaimResult& c : claims) {
    if (c.verdict == Verdict::agrees) continue;
    Section part{fmt::format("{}: {} ({})", c.id, c.claim, verdict_name(c.verdict)), 2, {}};
    std::string evidence;
    for (const auto& line : c.evidence()) evidence += (evidence.empty() ? "" : "\n") + line;
    part.blocks.push_back(Paragraph{"Measured: " + evidence});
    if (const auto charts = input.claim_figures.find(c.id); charts != input.claim_figures.end()) {
      for (const Figure& f : charts->second) part.blocks.push_back(f);
    }
    if (!c.paper_model.empty()) part.blocks.push_back(Paragraph{"The paper's simulation: " + c.paper_model});
    if (!c.difference.empty()) part.blocks.push_back(Paragraph{c.difference});
    doc.sections.push_back(std::move(part));
  }

  doc.sections.push_back(across);
  for (Section& section : run_sections) doc.sections.push_back(std::move(section));
  doc.sections.push_back(provenance);

  Section glossary{"Metric definitions", 1, {}};
  Table definitions{"", {"id", "unit", "definition"}, {}};
  for (const Metric& m : metric_definitions()) definitions.rows.push_back({m.id, m.unit, m.definition});
  glossary.blocks.push_back(definitions);
  doc.sections.push_back(glossary);

  Section appendix{"Appendix: the flume's derived points", 1, {}};
  appendix.blocks.push_back(Paragraph{
      "Points of the flume the lab derived from its scene and stored in each run file (lab frame: x towards "
      "the "
      "opposite bank, y along the valley, z up; origin at the left end of the valley's bottom line)."});
  for (const RunReport& run : input.runs) {
    Table points{run_title(run), {"parameter", "value"}, {}};
    for (const auto& [key, value] : run.parameters) {
      if (topic_name(key) == "derived points")
        points.rows.push_back({with_unit(key), fmt::format("{:g}", value)});
    }
    if (!points.rows.empty()) appendix.blocks.push_back(points);
  }
  doc.sections.push_back(appendix);
  return doc;
}

ReportFiles write_report(const ReportInput& input, const std::string& directory) {
  fs::create_directories(directory);
  ReportInput with_charts = input;
  add_report_charts(with_charts, directory);
  const std::vector<GroupMetrics> groups = group_metrics(input);
  const std::vector<ClaimResult> claims = check_claims(groups);
  add_claim_charts(with_charts, groups, claims, directory);
  const Document doc = build_document(with_charts, claims);
  ReportFiles files;
  files.html_index = write_html(doc, directory);
  files.pdf = (fs::path(directory) / "report.pdf").string();
  files.pdf_pages = write_pdf(doc, files.pdf);
  files.metrics_json = (fs::path(directory) / "metrics.json").string();
  write_metrics_json(input, claims, files.metrics_json);
  files.metrics_csv = (fs::path(directory) / "metrics.csv").string();
  write_metrics_csv(input, files.metrics_csv);
  return files;
}

}  // namespace debrislab::report
