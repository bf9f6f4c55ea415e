// The HTML report: one index.html with its CSS inline and every image in images/, so the folder works from
// disk with no network. A small inline script lists any image that failed to load at the top of the page.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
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
figure.model iframe { width: 100%; height: 34em; border: 1px solid #ddd; }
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

// The 3-D viewer page beside a model: three.js from the folder, the model from a script that sets it (a page
// opened from disk may not fetch a file beside it, a script it may load), framed on the deposit (the mesh
// with vertex colours), the lab's z up. Errors are shown on the page and logged to the console.
constexpr const char* kViewer = R"(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
html, body {{ margin: 0; height: 100%; overflow: hidden; background: #fff; font-family: "DejaVu Sans", sans-serif; }}
#status {{ position: absolute; left: 8px; top: 6px; font-size: 12px; color: #444; }}
</style>
</head>
<body>
<div id="status">Loading the model ...</div>
<script src="js/three.min.js"></script>
<script src="js/GLTFLoader.js"></script>
<script src="js/OrbitControls.js"></script>
<script src="{model_script}"></script>
<script>
(function () {{
  var status = document.getElementById('status');
  try {{
    var renderer = new THREE.WebGLRenderer({{antialias: true, preserveDrawingBuffer: true}});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight);
    document.body.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0xffffff);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x777777, 0.9));
    var sun = new THREE.DirectionalLight(0xffffff, 0.5);
    sun.position.set(-1, -2, 3);
    scene.add(sun);
    var camera = new THREE.PerspectiveCamera(30, window.innerWidth / window.innerHeight, 0.01, 100);
    camera.up.set(0, 0, 1);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    var draw = function () {{ renderer.render(scene, camera); }};
    controls.addEventListener('change', draw);
    window.addEventListener('resize', function () {{
      camera.aspect = window.innerWidth / window.innerHeight;
      camera.updateProjectionMatrix();
      renderer.setSize(window.innerWidth, window.innerHeight);
      draw();
    }});
    new THREE.GLTFLoader().parse(JSON.stringify(window.debrislabModel), '', function (gltf) {{
      var deposit = null;
      gltf.scene.traverse(function (node) {{
        if (!node.isMesh) return;
        node.geometry.computeVertexNormals();
        node.material.flatShading = false;
        if (node.material.opacity < 1) {{
          node.material.transparent = true;
          node.material.depthWrite = false;
          node.material.side = THREE.DoubleSide;
        }}
        node.material.needsUpdate = true;
        if (node.geometry.attributes.color !== undefined) deposit = node.geometry.attributes.position;
      }});
      scene.add(gltf.scene);
      // The camera looks at the deposit's bulk (the 2nd to 98th percentile of its vertices on each axis, so
      // a few spheres thrown far do not move it), from above the opposite bank towards the chute.
      var low = new THREE.Vector3(), high = new THREE.Vector3();
      if (deposit !== null && deposit.count > 0) {{
        for (var axis = 0; axis < 3; ++axis) {{
          var values = new Float32Array(deposit.count);
          for (var i = 0; i < deposit.count; ++i) values[i] = deposit.array[i * deposit.itemSize + axis];
          values.sort();
          low.setComponent(axis, values[Math.floor(0.02 * (values.length - 1))]);
          high.setComponent(axis, values[Math.ceil(0.98 * (values.length - 1))]);
        }}
      }} else {{
        var all = new THREE.Box3().setFromObject(gltf.scene);
        low.copy(all.min);
        high.copy(all.max);
      }}
      var centre = low.clone().add(high).multiplyScalar(0.5);
      var size = Math.max(high.clone().sub(low).length(), 0.1);
      controls.target.copy(centre);
      camera.position.set(centre.x + 2.0 * size, centre.y - 1.5 * size, centre.z + 1.9 * size);
      camera.near = size / 200;
      camera.far = size * 50;
      camera.updateProjectionMatrix();
      controls.update();
      draw();
      status.textContent = 'Drag to rotate, right-drag to pan, scroll to zoom';
      document.title = 'model shown';
    }}, function (error) {{
      console.error('debrislab model: ' + error);
      status.textContent = 'The model could not be read: ' + error;
    }});
  }} catch (error) {{
    console.error('debrislab viewer: ' + error);
    status.textContent = 'This browser cannot show the model (WebGL): ' + error;
  }}
}})();
</script>
</body>
</html>
)";

std::string read_text(const fs::path& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{} '{}': cannot be read", what, path.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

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

  // The model (copied, so a reader can take it to another viewer), the script that hands it to the viewer,
  // the viewer page, and three.js once for all models of the folder.
  void block(std::ostream& out, const Model& m) {
    const std::string gltf = copy_image(m.gltf_path);
    const std::string stem = fs::path(gltf).stem().string();
    write_output_file((directory_ / "images" / (stem + ".js")).string(),
                      "window.debrislabModel = " + read_text(m.gltf_path, "glTF model") + ";\n",
                      "model script");
    write_output_file(
        (directory_ / "images" / (stem + ".html")).string(),
        fmt::format(kViewer, fmt::arg("title", escape(m.caption)), fmt::arg("model_script", stem + ".js")),
        "model viewer");
    copy_three_js();
    const std::string viewer = "images/" + stem + ".html";
    out << "<figure class=\"model\"><iframe src=\"" << escape(viewer) << "\" title=\"" << escape(m.caption)
        << "\"></iframe><figcaption>" << escape(m.caption) << " (<a href=\"" << escape(viewer)
        << "\">the viewer on its own</a>, <a href=\"" << escape(gltf)
        << "\">glTF</a>)</figcaption></figure>\n";
  }

  void block(std::ostream& out, const Animation& a) {
    const std::string src = copy_image(a.animation_path);
    out << "<figure class=\"animation\"><img src=\"" << escape(src) << "\" alt=\"" << escape(a.caption)
        << "\"><figcaption>" << escape(a.caption) << fmt::format(" ({} frames)", a.frame_paths.size())
        << "</figcaption></figure>\n";
  }

 private:
  void copy_three_js() {
    if (three_js_copied_) return;
    const fs::path three = DEBRISLAB_THREE_JS_DIR;
    const fs::path js = directory_ / "images" / "js";
    fs::create_directories(js);
    for (const fs::path& file : {three / "three.min.js", three / "examples/js/loaders/GLTFLoader.js",
                                 three / "examples/js/controls/OrbitControls.js"}) {
      if (!fs::is_regular_file(file)) {
        throw InputError(
            fmt::format("the 3-D viewer needs '{}' (Debian package libjs-three: "
                        "tools/install-deps.sh installs it)",
                        file.string()));
      }
      fs::copy_file(file, js / file.filename(), fs::copy_options::overwrite_existing);
    }
    // three.js is MIT-licensed: its notice travels with it.
    if (const fs::path notice = "/usr/share/doc/libjs-three/copyright"; fs::is_regular_file(notice))
      fs::copy_file(notice, js / "three.js-copyright.txt", fs::copy_options::overwrite_existing);
    three_js_copied_ = true;
  }

  fs::path directory_;
  int image_count_ = 0;
  bool three_js_copied_ = false;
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
