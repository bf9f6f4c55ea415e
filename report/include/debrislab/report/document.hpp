// The report as a document: sections of paragraphs, tables, figures, animations and 3-D models, written as an
// HTML folder and as a PDF. Figures are files (the renderer's PNGs, or the report's own charts), so that the
// writers never depend on how a figure was made.
//
// Figure formats: HTML shows PNG (and links a vector file if one is given). The PDF draws the report's own
// charts as vectors (Figure::vector, the chart's drawing) and embeds the PNG of every other figure (the
// renderer's images).
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

namespace debrislab::report {

struct Paragraph {
  std::string text;
};

struct Table {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// How one of the report's own charts is drawn (defined in the library's sources).
struct VectorDrawing;

struct Figure {
  std::string caption;
  std::string png_path;     ///< raster image (required)
  std::string vector_path;  ///< optional PDF or SVG of the same figure, linked from the HTML page
  std::shared_ptr<const VectorDrawing> vector;  ///< the report's charts: drawn as vectors in the PDF
};

/// An image sequence that plays in the page (the high-speed view): the renderer's animated PNG, shown as it
/// is in the HTML; on paper its first, middle and last frames.
struct Animation {
  std::string caption;
  std::string animation_path;            ///< the animated PNG (APNG)
  std::vector<std::string> frame_paths;  ///< its frames as PNG files, in order
};

/// A 3-D model the reader can rotate and zoom (the renderer's glTF of the final deposit): in the HTML a
/// viewer page with three.js beside it in the folder, so it works offline; on paper its caption and where
/// the viewer is.
struct Model {
  std::string caption;
  std::string gltf_path;  ///< glTF 2.0 with its data inline
};

using Block = std::variant<Paragraph, Table, Figure, Animation, Model>;

struct Section {
  std::string heading;
  int level = 1;  ///< 1: chapter, 2: sub-section
  std::vector<Block> blocks;
};

struct Document {
  std::string title;
  std::string subtitle;
  std::vector<Section> sections;
};

/// Writes `directory`/index.html and `directory`/images/ (figures and animations copied): a folder
/// that works offline straight from disk. Returns the path of index.html.
std::string write_html(const Document& document, const std::string& directory);

/// Writes a paginated A4 PDF with vector text (cairo + pango), headings as PDF outline entries, tables that
/// break across pages with their header repeated, and embedded PNG figures. Returns the page count.
int write_pdf(const Document& document, const std::string& path);

}  // namespace debrislab::report
