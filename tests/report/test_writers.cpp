// The HTML folder (opened in headless Chromium), the PDF (read back with poppler) and the animated PNG.
#include <cairo.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "debrislab/render/renderer.hpp"
#include "debrislab/render/synthetic.hpp"
#include "debrislab/report/document.hpp"
#include "debrislab/sim/error.hpp"
#include "scratch.hpp"

using namespace debrislab::report;
using debrislab::report::testing::count_pixels;
using debrislab::report::testing::scratch;
namespace fs = std::filesystem;

namespace {

// A test image: a grey frame with a coloured disc whose position follows `phase`.
std::string make_png(const fs::path& path, int width, int height, double phase,
                     cairo_format_t format = CAIRO_FORMAT_RGB24) {
  cairo_surface_t* surface = cairo_image_surface_create(format, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 0.9, 0.9, 0.95);
  cairo_paint(cr);
  cairo_set_source_rgb(cr, 0.8, 0.2 + 0.6 * phase, 0.1);
  cairo_arc(cr, width * (0.2 + 0.6 * phase), height / 2.0, height / 4.0, 0, 6.2832);
  cairo_fill(cr);
  cairo_destroy(cr);
  cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_destroy(surface);
  return path.string();
}

std::string run(const std::string& command) {
  std::string output;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  pclose(pipe);
  return output;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

Document sample_document(const fs::path& dir) {
  Document doc;
  doc.title = "Debris deposit report";
  doc.subtitle = "synthetic runs for the writer tests";
  Section summary{"Summary", 1, {}};
  summary.blocks.push_back(Paragraph{"Deposits of two synthetic runs & their metrics <checked>."});
  std::string long_text;
  for (int k = 0; k < 150; ++k)
    long_text += "Sentence " + std::to_string(k) + " of a paragraph that runs over a page break. ";
  summary.blocks.push_back(Paragraph{long_text + "End of the long paragraph."});
  Table metrics{"Deposit metrics", {"metric", "unit", "run A", "run B"}, {}};
  for (int k = 0; k < 120; ++k) {  // long enough to break across pages
    metrics.rows.push_back({"metric number " + std::to_string(k), "m", std::to_string(0.1234 + k), "42.5"});
  }
  summary.blocks.push_back(metrics);
  doc.sections.push_back(summary);
  Section figures{"Figures of run A", 2, {}};
  figures.blocks.push_back(
      Figure{"Top view of the deposit", make_png(dir / "top.png", 640, 360, 0.5), "", nullptr});
  std::vector<std::string> frames;
  for (int k = 0; k < 5; ++k) {
    frames.push_back(make_png(dir / ("hs" + std::to_string(k) + ".png"), 320, 180, k / 4.0));
  }
  // The renderer's animation of the frames (any PNG shows in a page; its frames are the PDF's strip).
  figures.blocks.push_back(
      Animation{"High-speed view", make_png(dir / "highspeed.apng.png", 320, 180, 0.0), frames});
  doc.sections.push_back(figures);
  Section claims{"Claims", 1, {}};
  claims.blocks.push_back(Table{"Claims", {"id", "verdict"}, {{"C1", "agrees"}, {"C7", "disagrees"}}});
  doc.sections.push_back(claims);
  return doc;
}

const char* kChromium =
    "timeout 90 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
    "--disable-component-update --disable-sync --no-first-run --enable-logging=stderr --v=0 ";

}  // namespace

TEST_CASE("PDF: A4 pages, headings, metric values and repeated table headers", "[report][writers]") {
  const fs::path dir = scratch("pdf");
  const Document doc = sample_document(dir);
  const fs::path pdf = dir / "report.pdf";
  const int pages = write_pdf(doc, pdf.string());
  const std::string info = run("pdfinfo '" + pdf.string() + "'");
  INFO(info);
  std::smatch found;
  REQUIRE(std::regex_search(info, found, std::regex(R"(Pages:\s+(\d+))")));
  CHECK(std::stoi(found[1]) == pages);
  CHECK(pages >= 3);  // 120 table rows do not fit on one page
  CHECK(info.find("595.276 x 841.89 pts (A4)") != std::string::npos);
  CHECK(std::regex_search(info, std::regex(R"(Title:\s+Debris deposit report)")));
  const std::string text = run("pdftotext -layout '" + pdf.string() + "' -");
  for (const char* expected : {"Debris deposit report", "Summary", "Figures of run A", "Claims",
                               "Deposit metrics", "metric number 119", "119.123400", "42.5", "disagrees",
                               "High-speed view", "Deposits of two synthetic runs & their metrics <checked>.",
                               "Sentence 149 of", "the long paragraph."}) {
    INFO(expected);
    CHECK(text.find(expected) != std::string::npos);
  }
  // The table header comes back on each page the table continues on.
  CHECK(count(text, "run A") >= 2);
  // Three embedded images for the animation strip plus the figure.
  const std::string images = run("pdfimages -list '" + pdf.string() + "'");
  CHECK(count(images, " image ") + count(images, " smask ") >= 4);
  CHECK_THROWS_AS(
      write_pdf(Document{"x", "", {{"s", 1, {Figure{"gone", (dir / "none.png").string(), "", nullptr}}}}},
                (dir / "bad.pdf").string()),
      debrislab::InputError);
}

TEST_CASE("HTML: offline folder, every image loads in headless Chromium, no errors, not blank",
          "[report][writers][chromium]") {
  const fs::path dir = scratch("html");
  const fs::path out = dir / "report";
  const std::string index = write_html(sample_document(dir), out.string());
  CHECK(fs::is_regular_file(out / "images" / "000-top.png"));
  CHECK(fs::is_regular_file(out / "images" / "001-highspeed.apng.png"));
  const std::string html = slurp(index);
  CHECK(html.find("&amp; their metrics &lt;checked&gt;") != std::string::npos);
  CHECK(html.find("http") == std::string::npos);  // nothing fetched from a network
  CHECK(html.find("class=\"disagrees\"") != std::string::npos);

  const std::string profile = (dir / "chromium-profile").string();
  const std::string url = "file://" + fs::absolute(index).string();
  const std::string dom =
      run(std::string(kChromium) + "--user-data-dir=" + profile + " --virtual-time-budget=5000 --dump-dom '" +
          url + "' 2>" + (dir / "dom.log").string());
  INFO(dom.substr(0, 400));
  CHECK(dom.find("data-images=\"2\"") != std::string::npos);
  CHECK(dom.find("data-broken=\"0\"") != std::string::npos);
  const std::string log = slurp(dir / "dom.log");
  INFO(log);
  CHECK(log.find("Uncaught") == std::string::npos);
  CHECK(log.find("Failed to load resource") == std::string::npos);

  const fs::path shot = dir / "screenshot.png";
  run(std::string(kChromium) + "--user-data-dir=" + profile +
      "-shot --window-size=1000,1400 --screenshot=" + shot.string() + " '" + url + "' 2>/dev/null");
  const long not_white =
      count_pixels(shot, [](int r, int g, int b) { return r < 240 || g < 240 || b < 240; });
  // Text, table rules and the test figure: a blank page would have none.
  CHECK(not_white > 1000L * 1400 / 50);  // the window's size

  // The check can fail: remove one image and the page reports it.
  fs::remove(out / "images" / "000-top.png");
  const std::string broken = run(std::string(kChromium) + "--user-data-dir=" + profile +
                                 "-broken --virtual-time-budget=5000 --dump-dom '" + url + "' 2>/dev/null");
  CHECK(broken.find("data-broken=\"1\"") != std::string::npos);
  CHECK(broken.find("Images that failed to load: images/000-top.png") != std::string::npos);
}

TEST_CASE("HTML: a deposit model turns in its viewer offline in headless Chromium, with no errors",
          "[report][writers][chromium]") {
  const fs::path dir = scratch("model");
  // A mound of spheres in the paper's flume, written by the renderer as the figure set writes it.
  const debrislab::render::FlumeGeometry lab = debrislab::render::synthetic::paper_flume();
  const debrislab::render::ParticleSet deposit =
      debrislab::render::synthetic::valley_deposit(lab, 300, 0.008, 0.06, 5, 2.0);
  debrislab::render::Renderer renderer;
  const fs::path gltf = dir / "deposit.gltf";
  const debrislab::render::ModelContents contents =
      renderer.write_model(deposit, debrislab::render::synthetic::lab_flume(lab, false),
                           debrislab::render::SceneStyle{}, 200, gltf.string());
  CHECK(contents.spheres == 200);  // the cap keeps the largest 200 of 300
  CHECK(contents.spheres_available == 300);
  const std::string model = slurp(gltf);
  CHECK(model.find("\"count\" : 2400") != std::string::npos);  // 12 vertices a sphere
  CHECK(model.find("data:application/octet-stream;base64,") != std::string::npos);

  Document doc{"Model", "", {{"Run A", 1, {Model{"The deposit in 3-D", gltf.string()}}}}};
  const fs::path out = dir / "report";
  const std::string index = write_html(doc, out.string());
  const std::string html = slurp(index);
  CHECK(html.find("<iframe src=\"images/000-deposit.html\"") != std::string::npos);
  CHECK(html.find("http") == std::string::npos);  // nothing fetched from a network
  for (const char* file : {"000-deposit.gltf", "000-deposit.js", "000-deposit.html", "js/three.min.js",
                           "js/GLTFLoader.js", "js/OrbitControls.js"}) {
    INFO(file);
    CHECK(fs::is_regular_file(out / "images" / file));
  }
  // WebGL in a headless browser: Chromium's software renderer (SwiftShader), no GPU.
  const std::string webgl = std::string(kChromium) + "--use-angle=swiftshader --enable-unsafe-swiftshader ";
  const std::string viewer = "file://" + fs::absolute(out / "images" / "000-deposit.html").string();
  const fs::path shot = dir / "viewer.png";
  const std::string profile = (dir / "chromium-profile").string();
  run(webgl + "--user-data-dir=" + profile +
      " --window-size=640,400 --virtual-time-budget=10000 --screenshot=" + shot.string() + " '" + viewer +
      "' 2>" + (dir / "viewer.log").string());
  const std::string log = slurp(dir / "viewer.log");
  INFO(log);
  CHECK(log.find("Uncaught") == std::string::npos);
  CHECK(log.find("debrislab model") == std::string::npos);
  CHECK(log.find("debrislab viewer") == std::string::npos);
  const std::string dom = run(webgl + "--user-data-dir=" + profile +
                              "-dom --virtual-time-budget=10000 --dump-dom '" + viewer + "' 2>/dev/null");
  CHECK(dom.find("<title>model shown</title>") != std::string::npos);
  const long coloured = count_pixels(shot, [](int r, int g, int b) {  // the deposit's viridis colours
    return std::max({r, g, b}) - std::min({r, g, b}) > 60;
  });
  CHECK(coloured > 640L * 400 / 100);  // the window's size

  // The check can fail: without its loader the viewer reports the error and shows nothing.
  fs::remove(out / "images" / "js" / "GLTFLoader.js");
  run(webgl + "--user-data-dir=" + profile + "-broken --virtual-time-budget=10000 --dump-dom '" + viewer +
      "' 2>" + (dir / "broken.log").string());
  CHECK(slurp(dir / "broken.log").find("debrislab viewer") != std::string::npos);
}
