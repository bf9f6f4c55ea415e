#include "style.hpp"

#include <cmath>

#include <fmt/format.h>
#include <vtkActor2D.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkDoubleArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

namespace debrislab::render::detail {
namespace {

// viridis sampled at nine equal steps (the 9-class palette of matplotlib's map).
constexpr std::array<Rgb, 9> viridis_samples = {{{0x44 / 255.0, 0x01 / 255.0, 0x54 / 255.0},
                                                 {0x47 / 255.0, 0x2D / 255.0, 0x7B / 255.0},
                                                 {0x3B / 255.0, 0x52 / 255.0, 0x8B / 255.0},
                                                 {0x2C / 255.0, 0x72 / 255.0, 0x8E / 255.0},
                                                 {0x21 / 255.0, 0x90 / 255.0, 0x8C / 255.0},
                                                 {0x27 / 255.0, 0xAD / 255.0, 0x81 / 255.0},
                                                 {0x5D / 255.0, 0xC8 / 255.0, 0x63 / 255.0},
                                                 {0xAA / 255.0, 0xDC / 255.0, 0x32 / 255.0},
                                                 {0xFD / 255.0, 0xE7 / 255.0, 0x25 / 255.0}}};

vtkSmartPointer<vtkLookupTable> viridis(double low, double high, bool logarithmic) {
  // 256 entries interpolated linearly between the nine samples: steps finer than the eye resolves.
  constexpr int entries = 256;
  auto map = vtkSmartPointer<vtkLookupTable>::New();
  map->SetNumberOfTableValues(entries);
  const double last = static_cast<double>(viridis_samples.size() - 1);
  for (int k = 0; k < entries; ++k) {
    const double position = last * k / (entries - 1.0);
    const auto lower = std::min(static_cast<std::size_t>(position), viridis_samples.size() - 2);
    const double f = position - static_cast<double>(lower);
    const Rgb& a = viridis_samples[lower];
    const Rgb& b = viridis_samples[lower + 1];
    map->SetTableValue(k, a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]), 1.0);
  }
  if (logarithmic) map->SetScaleToLog10();
  map->SetTableRange(low, high);
  map->SetNanColor(0.6, 0.6, 0.6, 1.0);
  return map;
}

}  // namespace

vtkSmartPointer<vtkLookupTable> viridis_log(double low, double high) {
  return viridis(low, high, true);
}

int font_size_for(int height) {
  return std::max(10, static_cast<int>(std::lround(height / 22.0)));
}

double round_length_below(double limit) {
  const double decade = std::pow(10.0, std::floor(std::log10(limit)));
  for (double factor : {5.0, 2.0, 1.0}) {
    if (factor * decade <= limit) return factor * decade;
  }
  return decade;
}

vtkSmartPointer<vtkScalarBarActor> make_legend(vtkLookupTable* map, const std::string& title,
                                               int image_height, bool logarithmic, double x, double y,
                                               double width, double height) {
  auto legend = vtkSmartPointer<vtkScalarBarActor>::New();
  legend->SetLookupTable(map);
  legend->SetTitle(title.c_str());
  legend->SetOrientationToVertical();
  legend->SetPosition(x, y);
  legend->SetPosition2(width, height);
  legend->SetBarRatio(0.25);
  legend->SetNumberOfLabels(5);
  legend->UnconstrainedFontSizeOn();
  legend->SetTextPad(2);
  legend->SetLabelFormat("%.3g");
  const int font = font_size_for(image_height);
  for (vtkTextProperty* property : {legend->GetLabelTextProperty(), legend->GetTitleTextProperty()}) {
    property->SetColor(text_colour[0], text_colour[1], text_colour[2]);
    property->SetFontFamilyToArial();
    property->ShadowOff();
    property->BoldOff();
    property->ItalicOff();
  }
  legend->GetLabelTextProperty()->SetFontSize(font * 8 / 10);
  legend->GetTitleTextProperty()->SetFontSize(font * 8 / 10);
  if (logarithmic) {
    // Round ticks inside the range (the default ticks of a log bar land on odd values).
    double range[2];
    map->GetTableRange(range);
    vtkNew<vtkDoubleArray> ticks;
    for (double decade = std::pow(10.0, std::floor(std::log10(range[0]))); decade <= range[1];
         decade *= 10.0) {
      for (double factor : {1.0, 2.0, 5.0}) {
        const double tick = factor * decade;
        if (tick >= range[0] * (1 - 1e-9) && tick <= range[1] * (1 + 1e-9)) ticks->InsertNextValue(tick);
      }
    }
    legend->SetCustomLabels(ticks);
    legend->UseCustomLabelsOn();
    legend->SetLabelFormat("%g");
  }
  return legend;
}

vtkSmartPointer<vtkTextActor> make_text(const std::string& text, double x, double y, int font_size,
                                        int justify, bool top) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(text.c_str());
  actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  actor->SetPosition(x, y);
  vtkTextProperty* property = actor->GetTextProperty();
  property->SetFontSize(font_size);
  property->SetFontFamilyToArial();
  property->SetColor(text_colour[0], text_colour[1], text_colour[2]);
  property->SetJustification(justify);
  property->SetVerticalJustification(top ? VTK_TEXT_TOP : VTK_TEXT_BOTTOM);
  return actor;
}

void add_scale_bar(vtkRenderer* renderer, double metres_per_pixel, double x0, double y0, double max_pixels,
                   int width, int height) {
  const double length = round_length_below(max_pixels * metres_per_pixel);
  const double pixels = length / metres_per_pixel;
  const double tick = 0.015 * height;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(x0, y0 + tick, 0);
  points->InsertNextPoint(x0, y0, 0);
  points->InsertNextPoint(x0 + pixels, y0, 0);
  points->InsertNextPoint(x0 + pixels, y0 + tick, 0);
  vtkNew<vtkCellArray> lines;
  const vtkIdType ids[4] = {0, 1, 2, 3};
  lines->InsertNextCell(4, ids);
  vtkNew<vtkPolyData> bar;
  bar->SetPoints(points);
  bar->SetLines(lines);
  vtkNew<vtkCoordinate> display;
  display->SetCoordinateSystemToDisplay();
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(bar);
  mapper->SetTransformCoordinate(display);
  vtkNew<vtkActor2D> actor;
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(text_colour[0], text_colour[1], text_colour[2]);
  actor->GetProperty()->SetLineWidth(std::max(1.0, height / 270.0));
  renderer->AddActor2D(actor);
  const std::string label =
      length >= 1.0 ? fmt::format("{:g} m", length) : fmt::format("{:g} cm", length * 100.0);
  auto text = make_text(label, (x0 + pixels / 2) / width, (y0 + 1.5 * tick) / height,
                        font_size_for(height) * 8 / 10, 1, false);
  renderer->AddActor2D(text);
}

}  // namespace debrislab::render::detail
