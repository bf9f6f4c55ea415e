// The whole report from synthetic run files: reading through a reader, metrics.json/csv, HTML and PDF
// together.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "debrislab/report/report.hpp"
#include "debrislab/report/run_input.hpp"
#include "synthetic.hpp"

using namespace debrislab::report;
namespace fs = std::filesystem;
namespace runfile = debrislab::runfile;

namespace {

// A run file in memory: particles fall from the chute into the valley, a regular frame every 0.1 s and a
// high-speed one every 0.02 s.
class SyntheticReader {
 public:
  SyntheticReader(int group, const std::string& gradation, double start_angle, double shift) {
    header_.code_version = "test";
    header_.scene_path = "scenes/group" + std::to_string(group) + ".toml";
    header_.scene_hash = "0123456789abcdef0123456789abcdef";
    header_.seed = 42;
    header_.time_step = 1e-5;
    header_.thread_count = 2;
    header_.parameters = testing::paper_parameters({{"group", group},
                                                    {"start_angle_deg", start_angle},
                                                    {"wall_time_s", 12.5},
                                                    {"front_mass_share", 0.01},
                                                    {"scale", 1.0}});
    header_.labels = {{"gradation", gradation}};
    header_.input_files = std::string(64, 'a') + "  /lab/gradations/" + gradation + ".csv\n";
    for (double x = -0.1; x <= 0.1; x += 0.02) {
      for (double y = 1.0; y <= 1.5; y += 0.02) {
        particles_.radius.push_back(x + shift > 0.0 ? 0.012 : 0.004);
        particles_.density.push_back(2650.0);
        final_.push_back({x + shift, y, std::abs(x + shift) + 0.02});
      }
    }
  }
  const runfile::Header& header() const { return header_; }
  const runfile::Particles& particles() const { return particles_; }
  std::vector<double> frame_times(runfile::Stream stream) const {
    std::vector<double> times;
    for (std::size_t k = 0; k * spacing(stream) < 0.5 + 1e-9; ++k) times.push_back(k * spacing(stream));
    return times;
  }
  runfile::Frame frame(runfile::Stream stream, std::size_t index) const {
    runfile::Frame f;
    f.time = spacing(stream) * index;
    const double travel = 1.0 - std::min(1.0, 2.5 * f.time);  // at rest from t = 0.4 s on
    for (const auto& p : final_) {
      f.position.push_back({static_cast<float>(p[0] - 2.0 * travel), static_cast<float>(p[1]),
                            static_cast<float>(p[2] + 1.5 * travel)});
      f.velocity.push_back({travel > 0.0 ? 2.0f : 0.0f, 0.0f, 0.0f});
    }
    return f;
  }
  // A finished run: its events end with "end".
  std::map<std::string, double> events() const {
    std::map<std::string, double> events = {{"release", 0.0}, {"front_at_outlet", 0.2}, {"end", 1.0}};
    if (at_rest_) events["accumulation_complete"] = 0.4;
    return events;
  }
  /// As a run file written before the front was defined by its mass share.
  void drop_front_mass_share() { header_.parameters.erase("front_mass_share"); }
  /// As a run that reached its duration before its debris came to rest.
  void end_in_motion() { at_rest_ = false; }
  /// As if another version had continued the run (runfile::Writer::reopen).
  void resume_by(const std::string& entry) { header_.labels[runfile::resumed_by_label] = entry; }
  void set_seed(std::uint64_t seed) { header_.seed = seed; }
  void set_title(const std::string& title) { header_.labels["title"] = title; }

 private:
  static double spacing(runfile::Stream stream) { return stream == runfile::Stream::regular ? 0.1 : 0.02; }

  runfile::Header header_;
  runfile::Particles particles_;
  std::vector<Vec3> final_;
  bool at_rest_ = true;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("reading a run through a reader: history, events, identity, provenance", "[report][runfile]") {
  const SyntheticReader reader(2, "even", 60.0, 0.0);
  const RunInput input = read_run_input(reader, "/runs/group2.h5");
  CHECK(input.name == "group2");
  CHECK(input.history.size() == 6);
  CHECK(input.final.time == Approx(0.5));
  CHECK(input.initial.position[0][0] == Approx(-2.1).epsilon(1e-6));
  CHECK(input.history.front().valley_mass == 0.0);  // everything still on the chute at t = 0
  // The high-speed frames read are those between the two regular frames around the bulk's crossing.
  const std::vector<TimeWindow> windows = crossing_windows(input);
  REQUIRE(windows.size() == 1);
  CHECK(input.high_speed.size() == 6);
  for (const FrameSummary& f : input.high_speed) {
    CHECK(f.time >= windows[0].from - 1e-12);
    CHECK(f.time <= windows[0].to + 1e-12);
  }
  const RunReport report = read_run_report(reader, "/runs/group2.h5");
  CHECK(report.identity.group == 2);
  CHECK(report.identity.gradation == Gradation::even);
  CHECK(report.identity.start_angle_deg == 60.0);
  CHECK(report.provenance.wall_time == 12.5);
  CHECK(report.metrics.value("time_enter_valley_s") == 0.2);  // the run's event
  CHECK(report.metrics.value("deposit_mass_share") == Approx(1.0));
  CHECK(report.metrics.value("front_back_diameter_ratio") == Approx(3.0));

  // Without front_mass_share the run followed another front: its event is left out, the frames decide.
  SyntheticReader older = reader;
  older.drop_front_mass_share();
  const double from_frames = read_run_report(older, "/runs/group2.h5").metrics.value("time_enter_valley_s");
  CHECK(from_frames != 0.2);
  CHECK(from_frames > 0.0);
  CHECK(from_frames < 0.5);
}

/// A run that deleted one particle as lost: particle 0, whose frames would put it far from the flume.
class ReaderWithLoss : public SyntheticReader {
 public:
  using SyntheticReader::SyntheticReader;
  std::vector<runfile::LostRecord> lost_particles() const { return {{0, 0.05}}; }
  runfile::Frame frame(runfile::Stream stream, std::size_t index) const {
    runfile::Frame f = SyntheticReader::frame(stream, index);
    f.position[0] = {-30.0f, -30.0f, -30.0f};
    return f;
  }
};

TEST_CASE("particles a run deleted as lost are left out of the metrics and counted",
          "[report][runfile][lost]") {
  const SyntheticReader whole(2, "even", 60.0, 0.0);
  const ReaderWithLoss lossy(2, "even", 60.0, 0.0);
  const RunInput all = read_run_input(whole, "/runs/group2.h5");
  const RunInput input = read_run_input(lossy, "/runs/group2.h5");
  CHECK(all.lost_count == 0);
  CHECK(input.lost_count == 1);
  REQUIRE(input.particles.radius.size() + 1 == all.particles.radius.size());
  CHECK(input.final.position.size() == input.particles.radius.size());
  CHECK(input.final.position[0] == all.final.position[1]);  // the first kept particle is the second one
  CHECK(input.total_mass == Approx(all.total_mass));
  CHECK(input.lost_mass == Approx(4.0 / 3.0 * M_PI * std::pow(all.particles.radius[0], 3) * 2650.0));
  const RunReport report = read_run_report(lossy, "/runs/group2.h5");
  CHECK(report.provenance.lost_count == 1);
  // Particle 0 at (-30, -30, -30) m would count as left on the slope: left out, the deposit is all there is.
  CHECK(report.metrics.value("deposit_mass_share") == Approx(1.0));
}

TEST_CASE(
    "a lab run that reached its duration before coming to rest, continued by another version, is reported so",
    "[report][writers]") {
  SyntheticReader reader(2, "even", 60.0, 0.0);
  CHECK(read_run_report(reader, "/runs/group2.h5").provenance.not_at_rest.empty());
  CHECK(read_run_report(reader, "/runs/group2.h5").provenance.resumed_by.empty());
  reader.end_in_motion();
  reader.resume_by("0123abcd at t = 0.3 s");
  ReportInput input;
  input.title = "A run not at rest";
  input.runs.push_back(read_run_report(reader, "/runs/group2.h5"));
  CHECK(input.runs[0].provenance.not_at_rest.find("had not come to rest") != std::string::npos);
  CHECK(input.runs[0].provenance.incomplete.empty());  // it finished: the report takes it, marked
  const fs::path dir = fs::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "report" / "not_at_rest";
  fs::remove_all(dir);
  const ReportFiles files = write_report(input, dir.string());
  const auto json = nlohmann::json::parse(slurp(files.metrics_json));
  CHECK(json["runs"][0]["provenance"]["at_rest"] == false);
  CHECK(json["runs"][0]["provenance"]["resumed_by"] == "0123abcd at t = 0.3 s");
  const std::string html = slurp(files.html_index);
  CHECK(html.find("test, resumed by 0123abcd at t = 0.3 s") != std::string::npos);
  CHECK(html.find("NOT AT REST") != std::string::npos);
  CHECK(html.find("RUNS NOT AT REST are among these verdicts") != std::string::npos);
}

TEST_CASE("the seeds of a group have headings and table names of their own", "[report][writers]") {
  ReportInput input;
  input.title = "Two seeds";
  for (const std::uint64_t seed : {7, 8}) {
    SyntheticReader reader(2, "even", 60.0, 0.0);
    reader.set_seed(seed);
    reader.set_title("Group 2: even gradation, 60 deg start-up zone");
    input.runs.push_back(read_run_report(reader, fmt::format("/runs/group2_seed-{}.h5", seed)));
  }
  const fs::path dir = fs::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "report" / "seeds";
  fs::remove_all(dir);
  const std::string html = slurp(write_report(input, dir.string()).html_index);
  // The title names the group once; the seed follows.
  CHECK(html.find("Group 2: even gradation, 60 deg start-up zone, seed 7</h2>") != std::string::npos);
  CHECK(html.find("Group 2: even gradation, 60 deg start-up zone, seed 8</h2>") != std::string::npos);
  CHECK(html.find("<td>G2 s7</td>") != std::string::npos);
  CHECK(html.find("<td>G2 s8</td>") != std::string::npos);
  // Every metric over the group's two seeds, in one column.
  CHECK(html.find("Every metric, over each group's seeds (mean +/- sample standard deviation)") !=
        std::string::npos);
  CHECK(html.find("<th>G2 (2 seeds)</th>") != std::string::npos);
  CHECK(html.find("<th>G2 s7</th>") == std::string::npos);
  CHECK(html.find("The verdicts rest on 2 runs: G2: 2 seeds (7, 8), scale 1") != std::string::npos);
}

TEST_CASE("the report of three runs: HTML, PDF, metrics.json and metrics.csv agree", "[report][writers]") {
  ReportInput input;
  input.title = "Synthetic report";
  const struct {
    int group;
    const char* gradation;
    double shift;
  } groups[] = {{1, "mainly_fine", 0.0}, {2, "even", 0.02}, {3, "mainly_coarse", 0.04}};
  for (const auto& g : groups) {
    input.runs.push_back(read_run_report(SyntheticReader(g.group, g.gradation, 60.0, g.shift),
                                         "group" + std::to_string(g.group) + ".h5"));
  }
  const fs::path dir = fs::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "report" / "full";
  fs::remove_all(dir);
  const ReportFiles files = write_report(input, dir.string());
  CHECK(fs::is_regular_file(files.html_index));
  CHECK(files.pdf_pages >= 3);

  const auto json = nlohmann::json::parse(slurp(files.metrics_json));
  REQUIRE(json["runs"].size() == 3);
  const double centroid_3 = input.runs[2].metrics.value("centroid_x_m");
  CHECK(json["runs"][2]["metrics"]["centroid_x_m"]["value"].get<double>() == centroid_3);
  CHECK(json["runs"][2]["metrics"]["centroid_x_m"]["unit"] == "m");
  CHECK(json["claims"].size() == 11);
  // The deposits move towards the opposite bank with coarseness (shift 0, 0.02, 0.04): C7 agrees.
  CHECK(json["claims"][6]["id"] == "C7");
  CHECK(json["claims"][6]["verdict"] == "agrees");
  // Its comparison in numbers: the steps from group 1 to 2 to 3, single runs (no p).
  const auto& c7 = json["claims"][6]["comparisons"][0];
  CHECK(c7["verdict"] == "agrees");
  CHECK(c7["counted"] == true);
  REQUIRE(c7["steps"].size() == 2);
  CHECK(c7["steps"][0]["from_group"] == 1);
  CHECK(c7["steps"][1]["to_group"] == 3);
  CHECK(c7["steps"][1]["to_mean"].get<double>() == centroid_3);
  CHECK(c7["steps"][0]["p_value"].is_null());
  CHECK(c7["line"] == json["claims"][6]["evidence"][0]);
  CHECK(json["claims"][4]["verdict"] == "not tested");  // C5 needs the 50 deg groups
  // Whether the paper's own simulation reproduced a claim: C5 (50 deg never simulated) no, C10 yes.
  CHECK(json["claims"][4]["paper_simulation"]["reproduced"] == false);
  CHECK(json["claims"][9]["id"] == "C10");
  CHECK(json["claims"][9]["paper_simulation"]["reproduced"] == true);
  CHECK(json["runs"][0]["metrics"]["heim_ratio_com"]["value"].is_number());
  CHECK(json["runs"][0]["provenance"]["at_rest"] == true);

  const std::string csv = slurp(files.metrics_csv);
  CHECK(csv.rfind("run,run_file,seed,group,start_angle_deg,gradation,metric,unit,value\n", 0) == 0);
  char value[64];
  std::snprintf(value, sizeof value, "%.17g", centroid_3);
  // Data files name the gradation with the scenes' word ("coarse"), text with the paper's ("mainly coarse").
  CHECK(csv.find(std::string("group3,group3.h5,42,3,60,coarse,centroid_x_m,m,") + value + "\n") !=
        std::string::npos);

  std::string text;
  {
    FILE* pipe = popen(("pdftotext '" + files.pdf + "' -").c_str(), "r");
    REQUIRE(pipe != nullptr);
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) text += buffer;
    pclose(pipe);
  }
  // The report's own charts are drawn into the PDF as vectors: their axis labels are text on the page.
  CHECK(text.find("mass finer (%)") != std::string::npos);
  CHECK(text.find("along the chute outlet, y - chute centre (m)") != std::string::npos);
  for (const char* heading : {"Provenance", "Group 1", "Group 3", "Across groups",
                              "The paper's claims, checked", "Metric definitions", "C11"}) {
    INFO(heading);
    CHECK(text.find(heading) != std::string::npos);
  }
  const std::string html = slurp(files.html_index);
  // The summary says which claims the paper's own simulation reproduced; the claims table has the column.
  CHECK(html.find("was shown to reproduce 6 of the claims (C1, C2, C7, C9, C10, C11); the lab agrees with") !=
        std::string::npos);
  CHECK(html.find("<th>paper's simulation</th>") != std::string::npos);
  // Provenance: the files each run's scene read, as the run recorded them.
  CHECK(html.find("Files the scenes read besides their text") != std::string::npos);
  CHECK(html.find("<td>/lab/gradations/mainly_coarse.csv</td><td>aaaaaaaaaaaaaaaa</td><td>G3</td>") !=
        std::string::npos);
  // Each tested claim that does not agree has a chart of each quantity it compares in its part of "Where the
  // lab and the paper differ".
  int charted = 0;
  for (const auto& claim : json["claims"]) {
    if (claim["verdict"] != "undecided" && claim["verdict"] != "disagrees") continue;
    REQUIRE_FALSE(claim["metrics"].empty());
    for (const auto& metric : claim["metrics"]) {
      const std::string chart = "claim-" + claim["id"].get<std::string>() + "-" + metric.get<std::string>();
      INFO(chart);
      CHECK(fs::file_size(dir / "charts" / (chart + ".png")) > 5000);
      CHECK(html.find(chart + ".png\"") != std::string::npos);
      ++charted;
    }
  }
  CHECK(charted > 0);
  CHECK_FALSE(fs::exists(dir / "charts" / "claim-C7-centroid_x_m.png"));  // C7 agrees: no chart
  // The claims say what they rest on: each group's seeds and scale.
  CHECK(html.find("The verdicts rest on 3 runs: G1: 1 seed (42), scale 1; G2: 1 seed (42), scale 1;") !=
        std::string::npos);
  // The report's own charts: per run a thickness map and a profile, across runs four overlays (PNG and SVG).
  for (const char* chart :
       {"run00-thickness", "run02-profile", "outlines", "profiles", "timing", "gradations"}) {
    INFO(chart);
    CHECK(fs::file_size(dir / "charts" / (std::string(chart) + ".png")) > 5000);
    CHECK(slurp(dir / "charts" / (std::string(chart) + ".svg")).find("<svg") != std::string::npos);
    CHECK(html.find(std::string(chart) + ".png\"") != std::string::npos);
  }
  // Results first: the summary (per group, then the claims' verdicts), the claims, what differs; then the
  // comparison across groups, each run, provenance, definitions and the derived points last.
  CHECK(html.find("<h2 id=\"s0\">Summary</h2>") != std::string::npos);
  CHECK(html.find("<h2 id=\"s1\">The paper's claims, checked</h2>") != std::string::npos);
  const auto at = [&](const std::string& text) { return html.find(text); };
  CHECK(at("When and where") < at("The paper's claims, checked</h2>"));
  CHECK(at("Where the lab and the paper differ</h2>") < at("Group 2 (60 deg start-up, even), seed 42</h2>"));
  CHECK(at("Group 2 (60 deg start-up, even), seed 42</h2>") < at("Provenance</h2>"));
  CHECK(at("Provenance</h2>") < at("Appendix: the flume's derived points</h2>"));
  CHECK(at("outlet_x [m]") > at("Appendix: the flume's derived points</h2>"));
  CHECK(html.find("valley_depth [m]") != std::string::npos);
}
