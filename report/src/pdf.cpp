// The PDF report: A4 pages drawn with cairo, text laid out with pango (so the text stays vector and
// searchable), headings as PDF outline entries, tables broken across pages with their header repeated.
#include <cairo-pdf.h>
#include <cairo.h>
#include <fmt/format.h>
#include <pango/pangocairo.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <memory>

#include "debrislab/report/document.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/output_file.hpp"
#include "vector_drawing.hpp"

namespace debrislab::report {

namespace {

constexpr double kPageWidth = 595.276;  // A4 in points (210 x 297 mm)
constexpr double kPageHeight = 841.890;
constexpr double kMargin = 56.0;
constexpr double kTextWidth = kPageWidth - 2 * kMargin;
constexpr double kBottom = kPageHeight - kMargin;
constexpr double kCellPad = 3.0;

class PdfWriter {
 public:
  explicit PdfWriter(const std::string& path, const std::string& title)
      : title_(title), file_(path, "report") {
    surface_ = cairo_pdf_surface_create(file_.temporary().c_str(), kPageWidth, kPageHeight);
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(surface_);
      file_.fail_with_errno();
    }
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_TITLE, title.c_str());
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_CREATOR, "debrislab");
    cr_ = cairo_create(surface_);
    layout_ = pango_cairo_create_layout(cr_);
    footer_layout_ =
        pango_cairo_create_layout(cr_);  // its own: a page break inside a text block keeps the block's layout
    pango_layout_set_wrap(layout_, PANGO_WRAP_WORD_CHAR);
    y_ = kMargin;
  }
  ~PdfWriter() {
    g_object_unref(layout_);
    g_object_unref(footer_layout_);
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
  }
  PdfWriter(const PdfWriter&) = delete;
  PdfWriter& operator=(const PdfWriter&) = delete;

  int finish() {
    footer();
    cairo_show_page(cr_);
    errno = 0;
    cairo_surface_finish(surface_);
    const cairo_status_t status = cairo_surface_status(surface_);
    if (status == CAIRO_STATUS_WRITE_ERROR) file_.fail_with_errno();
    if (status != CAIRO_STATUS_SUCCESS) file_.fail(cairo_status_to_string(status));
    file_.commit();
    return page_;
  }

  void title(const std::string& text, const std::string& subtitle) {
    text_block(text, "DejaVu Sans Bold 20", kTextWidth, 8);
    if (!subtitle.empty()) text_block(subtitle, "DejaVu Sans 10", kTextWidth, 14, 0.35);
  }

  void heading(const std::string& text, int level) {
    const char* font = level <= 1 ? "DejaVu Sans Bold 15" : "DejaVu Sans Bold 12";
    const double height = measure(text, font, kTextWidth);
    ensure(height + 60);  // never a heading alone at the foot of a page
    y_ += level <= 1 ? 10 : 4;
    const std::string link = fmt::format("page={} pos=[{} {}]", page_, kMargin, y_);
    const int entry = cairo_pdf_surface_add_outline(surface_, level <= 1 ? CAIRO_PDF_OUTLINE_ROOT : chapter_,
                                                    text.c_str(), link.c_str(), CAIRO_PDF_OUTLINE_FLAG_OPEN);
    if (level <= 1) chapter_ = entry;
    text_block(text, font, kTextWidth, 6);
  }

  void block(const Paragraph& p) { text_block(p.text, "DejaVu Serif 10", kTextWidth, 8); }

  void block(const Table& t) {
    const std::size_t columns = t.header.size();
    if (columns == 0) return;
    if (!t.caption.empty()) {
      ensure(measure(t.caption, "DejaVu Sans Bold 9", kTextWidth) + 40);
      text_block(t.caption, "DejaVu Sans Bold 9", kTextWidth, 3);
    }
    // Column widths: natural widths if they fit; else each column keeps at least its longest word and the
    // rest of the width goes to the columns in proportion to how much more they would need.
    std::vector<double> natural(columns, 0.0);
    std::vector<double> least(columns, 0.0);
    auto widen = [&](std::size_t c, const std::string& text, const char* font) {
      natural[c] = std::max(natural[c], std::min(width_of(text, font), kTextWidth * 0.6) + 2 * kCellPad);
      std::size_t start = 0;
      while (start < text.size()) {
        std::size_t end = text.find_first_of(" \n", start);
        if (end == std::string::npos) end = text.size();
        if (end > start)
          least[c] = std::max(least[c], width_of(text.substr(start, end - start), font) + 2 * kCellPad);
        start = end + 1;
      }
    };
    for (std::size_t c = 0; c < columns; ++c) widen(c, t.header[c], kHeaderFont);
    for (const auto& r : t.rows) {
      for (std::size_t c = 0; c < columns && c < r.size(); ++c) widen(c, r[c], kCellFont);
    }
    double natural_sum = 0.0, least_sum = 0.0;
    for (std::size_t c = 0; c < columns; ++c) {
      least[c] = std::min(least[c], natural[c]);
      natural_sum += natural[c];
      least_sum += least[c];
    }
    std::vector<double> widths = natural;
    if (natural_sum > kTextWidth) {
      for (std::size_t c = 0; c < columns; ++c) {
        widths[c] = least_sum >= kTextWidth ? least[c] * kTextWidth / least_sum
                                            : least[c] + (natural[c] - least[c]) * (kTextWidth - least_sum) /
                                                             (natural_sum - least_sum);
      }
    }
    row(t.header, widths, kHeaderFont, true);
    for (const auto& r : t.rows) {
      if (row_height(r, widths, kCellFont) + y_ > kBottom) {
        new_page();
        row(t.header, widths, kHeaderFont, true);
      }
      row(r, widths, kCellFont, false);
    }
    y_ += 10;
  }

  void block(const Figure& f) {
    if (f.vector) {
      vector(*f.vector, f.caption, kTextWidth, kPageHeight * 0.55);
    } else {
      image(f.png_path, f.caption, kTextWidth, kPageHeight * 0.55);
    }
  }

  // One of the report's charts drawn onto the page itself: vectors and text, at the size its PNG would have.
  void vector(const VectorDrawing& chart, const std::string& caption, double max_width, double max_height) {
    const double scale = std::min({max_width / chart.width, max_height / chart.height, 1.0});
    const double caption_height = measure(caption, "DejaVu Sans Oblique 9", kTextWidth);
    ensure(chart.height * scale + caption_height + 8);
    cairo_save(cr_);
    cairo_translate(cr_, kMargin + (kTextWidth - chart.width * scale) / 2, y_);
    cairo_scale(cr_, scale, scale);
    cairo_rectangle(cr_, 0, 0, chart.width, chart.height);
    cairo_clip(cr_);
    chart.draw(cr_, chart.width, chart.height);
    cairo_restore(cr_);
    y_ += chart.height * scale + 4;
    text_block(caption, "DejaVu Sans Oblique 9", kTextWidth, 12, 0.3);
  }

  // A model cannot turn on paper: its caption says where the viewer is.
  void block(const Model& m) {
    text_block(
        m.caption + " (a 3-D model: the HTML report shows it in a viewer, and the glTF file is beside it)",
        "DejaVu Sans Oblique 9", kTextWidth, 12, 0.3);
  }

  // An animation cannot play on paper: its first, middle and last frames side by side.
  void block(const Animation& a) {
    if (a.frame_paths.empty()) return;
    std::vector<std::string> picks = {a.frame_paths.front()};
    if (a.frame_paths.size() > 2) picks.push_back(a.frame_paths[a.frame_paths.size() / 2]);
    if (a.frame_paths.size() > 1) picks.push_back(a.frame_paths.back());
    const double gap = 6.0;
    const double width =
        (kTextWidth - gap * static_cast<double>(picks.size() - 1)) / static_cast<double>(picks.size());
    double tallest = 0.0;
    std::vector<cairo_surface_t*> images;
    for (const auto& path : picks) {
      images.push_back(load_png(path));
      const double w = cairo_image_surface_get_width(images.back());
      tallest = std::max(tallest, width * cairo_image_surface_get_height(images.back()) / w);
    }
    ensure(tallest + 30);
    for (std::size_t k = 0; k < images.size(); ++k) {
      draw_image(images[k], kMargin + k * (width + gap), y_, width);
      cairo_surface_destroy(images[k]);
    }
    y_ += tallest + 4;
    text_block(fmt::format("{} (first, middle and last of {} frames; the HTML report plays them)", a.caption,
                           a.frame_paths.size()),
               "DejaVu Sans Oblique 9", kTextWidth, 10, 0.3);
  }

 private:
  static constexpr const char* kHeaderFont = "DejaVu Sans Bold 8";
  static constexpr const char* kCellFont = "DejaVu Sans 8";

  void set_text(const std::string& text, const char* font, double width) {
    PangoFontDescription* description = pango_font_description_from_string(font);
    pango_layout_set_font_description(layout_, description);
    pango_font_description_free(description);
    pango_layout_set_width(layout_, width < 0 ? -1 : static_cast<int>(width * PANGO_SCALE));
    pango_layout_set_text(layout_, text.c_str(), -1);
  }

  double width_of(const std::string& text, const char* font) {
    set_text(text, font, -1);
    int w = 0, h = 0;
    pango_layout_get_size(layout_, &w, &h);
    return w / static_cast<double>(PANGO_SCALE);
  }

  double measure(const std::string& text, const char* font, double width) {
    set_text(text, font, width);
    int w = 0, h = 0;
    pango_layout_get_size(layout_, &w, &h);
    return h / static_cast<double>(PANGO_SCALE);
  }

  // Draws wrapped text at the cursor, breaking between lines onto new pages.
  void text_block(const std::string& text, const char* font, double width, double space_after,
                  double grey = 0.0) {
    set_text(text, font, width);
    PangoLayoutIter* iter = pango_layout_get_iter(layout_);
    double page_offset = 0.0;  // layout y of the first line on the current page
    double start = y_;
    do {
      int baseline = 0;
      PangoRectangle logical;
      pango_layout_iter_get_line_extents(iter, nullptr, &logical);
      baseline = pango_layout_iter_get_baseline(iter);
      const double top = logical.y / static_cast<double>(PANGO_SCALE);
      const double bottom = (logical.y + logical.height) / static_cast<double>(PANGO_SCALE);
      if (start + bottom - page_offset > kBottom) {
        new_page();
        start = y_;
        page_offset = top;
      }
      cairo_set_source_rgb(cr_, grey, grey, grey);
      cairo_move_to(cr_, kMargin + logical.x / static_cast<double>(PANGO_SCALE),
                    start + baseline / static_cast<double>(PANGO_SCALE) - page_offset);
      pango_cairo_show_layout_line(cr_, pango_layout_iter_get_line_readonly(iter));
      y_ = start + bottom - page_offset;
    } while (pango_layout_iter_next_line(iter));
    pango_layout_iter_free(iter);
    y_ += space_after;
  }

  double row_height(const std::vector<std::string>& cells, const std::vector<double>& widths,
                    const char* font) {
    double height = 0.0;
    for (std::size_t c = 0; c < widths.size() && c < cells.size(); ++c) {
      height = std::max(height, measure(cells[c], font, widths[c] - 2 * kCellPad));
    }
    return height + 2 * kCellPad;
  }

  void row(const std::vector<std::string>& cells, const std::vector<double>& widths, const char* font,
           bool header) {
    const double height = row_height(cells, widths, font);
    if (y_ + height > kBottom) new_page();
    double x = kMargin;
    for (std::size_t c = 0; c < widths.size(); ++c) {
      const std::string text = c < cells.size() ? cells[c] : "";
      cairo_rectangle(cr_, x, y_, widths[c], height);
      if (header) {
        cairo_set_source_rgb(cr_, 0.92, 0.92, 0.92);
      } else if (text == "agrees") {
        cairo_set_source_rgb(cr_, 0.87, 0.94, 0.85);
      } else if (text == "disagrees") {
        cairo_set_source_rgb(cr_, 0.95, 0.87, 0.87);
      } else if (text == "undecided") {
        cairo_set_source_rgb(cr_, 0.99, 0.97, 0.89);
      } else {
        cairo_set_source_rgb(cr_, 1, 1, 1);
      }
      cairo_fill_preserve(cr_);
      cairo_set_source_rgb(cr_, 0.6, 0.6, 0.6);
      cairo_set_line_width(cr_, 0.5);
      cairo_stroke(cr_);
      set_text(text, font, widths[c] - 2 * kCellPad);
      cairo_set_source_rgb(cr_, 0, 0, 0);
      cairo_move_to(cr_, x + kCellPad, y_ + kCellPad);
      pango_cairo_show_layout(cr_, layout_);
      x += widths[c];
    }
    y_ += height;
  }

  cairo_surface_t* load_png(const std::string& path) {
    if (!std::filesystem::is_regular_file(path)) {
      throw InputError("report figure '" + path + "': file not found; expected a PNG image");
    }
    cairo_surface_t* image = cairo_image_surface_create_from_png(path.c_str());
    if (cairo_surface_status(image) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(image);
      throw InputError("report figure '" + path + "': not a readable PNG image");
    }
    return image;
  }

  void draw_image(cairo_surface_t* image, double x, double y, double width) {
    const double scale = width / cairo_image_surface_get_width(image);
    cairo_save(cr_);
    cairo_translate(cr_, x, y);
    cairo_scale(cr_, scale, scale);
    cairo_set_source_surface(cr_, image, 0, 0);
    cairo_paint(cr_);
    cairo_restore(cr_);
  }

  void image(const std::string& path, const std::string& caption, double max_width, double max_height) {
    cairo_surface_t* picture = load_png(path);
    const double w = cairo_image_surface_get_width(picture);
    const double h = cairo_image_surface_get_height(picture);
    const double scale = std::min({max_width / w, max_height / h, 1.0});
    const double caption_height = measure(caption, "DejaVu Sans Oblique 9", kTextWidth);
    ensure(h * scale + caption_height + 8);
    draw_image(picture, kMargin + (kTextWidth - w * scale) / 2, y_, w * scale);
    cairo_surface_destroy(picture);
    y_ += h * scale + 4;
    text_block(caption, "DejaVu Sans Oblique 9", kTextWidth, 12, 0.3);
  }

  void ensure(double height) {
    if (y_ + height > kBottom && y_ > kMargin) new_page();
  }

  void footer() {
    PangoFontDescription* description = pango_font_description_from_string("DejaVu Sans 7");
    pango_layout_set_font_description(footer_layout_, description);
    pango_font_description_free(description);
    pango_layout_set_text(footer_layout_, fmt::format("{} \u2014 page {}", title_, page_).c_str(), -1);
    cairo_set_source_rgb(cr_, 0.4, 0.4, 0.4);
    cairo_move_to(cr_, kMargin, kPageHeight - kMargin * 0.6);
    pango_cairo_show_layout(cr_, footer_layout_);
  }

  void new_page() {
    footer();
    cairo_show_page(cr_);
    ++page_;
    y_ = kMargin;
  }

  std::string title_;
  OutputFile file_;  // renamed into place by finish(): a PDF cut short leaves none
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  PangoLayout* layout_ = nullptr;
  PangoLayout* footer_layout_ = nullptr;
  double y_ = 0.0;
  int page_ = 1;
  int chapter_ = CAIRO_PDF_OUTLINE_ROOT;
};

}  // namespace

int write_pdf(const Document& document, const std::string& path) {
  PdfWriter writer(path, document.title);
  writer.title(document.title, document.subtitle);
  for (const Section& section : document.sections) {
    writer.heading(section.heading, section.level);
    for (const Block& b : section.blocks) std::visit([&](const auto& item) { writer.block(item); }, b);
  }
  return writer.finish();
}

}  // namespace debrislab::report
