// The HTML report: one index.html with its CSS inline and every image in images/, so the folder works from
// disk with no network. A small inline script lists any image that failed to load at the top of the page.
#include <fmt/format.h>

#include <filesystem>
#include <sstream>

#include "debrislab/report/document.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"

namespace debrislab::report {

namespace {

namespace fs = std::filesystem;

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; color: #222; }
h1 { font-size: 1.8em; margin-bottom: 0.2em; }
p.subtitle { color: #555; margin-top: 0; }
nav ol { columns: 2; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
caption { text-align: left; font-weight: bold; padding: 0.3em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
td.agrees { background: #dff0d8; } td.disagrees { background: #f2dede; } td.undecided { background: #fcf8e3; } td.not-tested { background: #f5f5f5; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.9em; color: #444; }
#image-status { color: #a00; font-weight: bold; }
)";

// Runs after every image has loaded or failed: failures are listed on the page (and read back by the tests).
constexpr const char* kImageCheck = R"(
window.addEventListener('load', function () {
  var images = document.getElementsByTagName('img');
  var broken = [];
  for (var i = 0; i < images.length; ++i) {
    if (!images[i].complete || images[i].naturalWidth === 0) broken.push(images[i].getAttribute('src'));
  }
  var status = document.getElementById('image-status');
  status.setAttribute('data-images', String(images.length));
  status.setAttribute('data-broken', String(broken.length));
  if (broken.length > 0) status.textContent = 'Images that failed to load: ' + broken.join(', ');
});
)";

std::string cell_class(const std::string& text) {
  if (text == "agrees") return " class=\"agrees\"";
  if (text == "disagrees") return " class=\"disagrees\"";
  if (text == "undecided") return " class=\"undecided\"";
  if (text == "not tested") return " class=\"not-tested\"";
  return "";
}

class HtmlWriter {
 public:
  explicit HtmlWriter(const fs::path& directory) : directory_(directory) {
    fs::create_directories(directory_ / "images");
  }

  std::string copy_image(const std::string& source) {
    if (!fs::is_regular_file(source)) {
      throw InputError("report figure '" + source +
                       "': file not found; expected an image written by the renderer");
    }
    const std::string name = fmt::format("{:03d}-{}", image_count_++, fs::path(source).filename().string());
    fs::copy_file(source, directory_ / "images" / name, fs::copy_options::overwrite_existing);
    return "images/" + name;
  }

  void block(std::ostream& out, const Paragraph& p) { out << "<p>" << escape(p.text) << "</p>\n"; }

  void block(std::ostream& out, const Table& t) {
    out << "<table>\n";
    if (!t.caption.empty()) out << "<caption>" << escape(t.caption) << "</caption>\n";
    out << "<thead><tr>";
    for (const auto& h : t.header) out << "<th>" << escape(h) << "</th>";
    out << "</tr></thead>\n<tbody>\n";
    for (const auto& row : t.rows) {
      out << "<tr>";
      for (const auto& c : row) {
        // Cells may hold several lines (the claims' evidence): keep them as lines.
        std::string html = escape(c);
        for (std::size_t at = html.find('\n'); at != std::string::npos; at = html.find('\n', at)) {
          html.replace(at, 1, "<br>");
        }
        out << "<td" << cell_class(c) << ">" << html << "</td>";
      }
      out << "</tr>\n";
    }
    out << "</tbody></table>\n";
  }

  void block(std::ostream& out, const Figure& f) {
    const std::string src = copy_image(f.png_path);
    out << "<figure><img src=\"" << escape(src) << "\" alt=\"" << escape(f.caption) << "\"><figcaption>"
        << escape(f.caption);
    if (!f.vector_path.empty()) {
      out << " (<a href=\"" << escape(copy_image(f.vector_path)) << "\">vector</a>)";
    }
    out << "</figcaption></figure>\n";
  }

  void block(std::ostream& out, const Animation& a) {
    const std::string src = copy_image(a.animation_path);
    out << "<figure class=\"animation\"><img src=\"" << escape(src) << "\" alt=\"" << escape(a.caption)
        << "\"><figcaption>" << escape(a.caption) << fmt::format(" ({} frames)", a.frame_paths.size())
        << "</figcaption></figure>\n";
  }

 private:
  fs::path directory_;
  int image_count_ = 0;
};

}  // namespace

std::string write_html(const Document& document, const std::string& directory) {
  HtmlWriter writer(directory);
  std::ostringstream body;
  body << "<h1>" << escape(document.title) << "</h1>\n";
  if (!document.subtitle.empty()) body << "<p class=\"subtitle\">" << escape(document.subtitle) << "</p>\n";
  body << "<p id=\"image-status\"></p>\n<nav><ol>\n";
  for (std::size_t s = 0; s < document.sections.size(); ++s) {
    if (document.sections[s].level == 1) {
      body << fmt::format("<li><a href=\"#s{}\">{}</a></li>\n", s, escape(document.sections[s].heading));
    }
  }
  body << "</ol></nav>\n";
  for (std::size_t s = 0; s < document.sections.size(); ++s) {
    const Section& section = document.sections[s];
    const int tag = section.level <= 1 ? 2 : 3;
    body << fmt::format("<section><h{0} id=\"s{1}\">{2}</h{0}>\n", tag, s, escape(section.heading));
    for (const Block& b : section.blocks) std::visit([&](const auto& item) { writer.block(body, item); }, b);
    body << "</section>\n";
  }
  const fs::path index = fs::path(directory) / "index.html";
  std::ostringstream out;
  out << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << escape(document.title) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n"
      << body.str() << "<script>" << kImageCheck << "</script>\n</body>\n</html>\n";
  write_output_file(index.string(), out.str(), "report");
  return index.string();
}

}  // namespace debrislab::report
