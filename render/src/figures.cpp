// Contour maps of a thickness grid (top-view orientation, labelled isolines) and charts (vtkChartXY)
// drawn through the same off-screen window, as images or as vector files (vtkGL2PSExporter).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextActor.h>
#include <vtkContextScene.h>
#include <vtkContourFilter.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGL2PSExporter.h>
#include <vtkImageData.h>
#include <vtkImageDataGeometryFilter.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPlotBar.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTextPropertyCollection.h>

#include "debrislab/render/renderer.hpp"
#include "debrislab/sim/error.hpp"
#include "renderer_impl.hpp"
#include "style.hpp"

namespace debrislab::render {
namespace {

// Distinct colours for overlaid curves (Okabe and Ito 2008, "Color universal design"): readable by
// colour-blind readers and in print.
constexpr std::array<std::array<unsigned char, 3>, 7> curve_colours = {
    {{0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167}, {230, 159, 0}, {86, 180, 233}, {0, 0, 0}}};

void check_grid(const ThicknessGrid& grid) {
  if (grid.nx < 2 || grid.ny < 2 || !(grid.dx > 0.0) || !(grid.dy > 0.0) ||
      grid.thickness.size() != static_cast<std::size_t>(grid.nx) * grid.ny) {
    throw InputError(
        fmt::format("thickness grid of {} x {} cells of {} x {} m holds {} values; expected at least "
                    "2 x 2 cells of positive size and nx * ny values",
                    grid.nx, grid.ny, grid.dx, grid.dy, grid.thickness.size()));
  }
}

vtkSmartPointer<vtkActor> line_actor(const std::vector<std::array<Point3, 2>>& segments, detail::Rgb colour,
                                     double width) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  for (const auto& segment : segments) {
    const vtkIdType ids[2] = {points->InsertNextPoint(segment[0].data()),
                              points->InsertNextPoint(segment[1].data())};
    lines->InsertNextCell(2, ids);
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(colour[0], colour[1], colour[2]);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->LightingOff();
  return actor;
}

void style_axis(vtkAxis* axis, const std::string& title, int font) {
  axis->SetTitle(title);
  axis->GetTitleProperties()->SetFontSize(font);
  axis->GetTitleProperties()->SetColor(detail::text_colour[0], detail::text_colour[1],
                                       detail::text_colour[2]);
  axis->GetTitleProperties()->BoldOff();
  axis->GetLabelProperties()->SetFontSize(font * 9 / 10);
  axis->GetLabelProperties()->SetColor(detail::text_colour[0], detail::text_colour[1],
                                       detail::text_colour[2]);
  axis->GetGridPen()->SetColor(220, 220, 220);
}

/// A chart in a renderer of its own, ready to draw or export.
struct ChartScene {
  vtkSmartPointer<vtkRenderer> renderer;
  vtkSmartPointer<vtkChartXY> chart;
};

ChartScene new_chart_scene(Renderer::Impl& impl, const std::string& title, ImageSize size) {
  ChartScene scene;
  scene.renderer = impl.new_renderer();
  scene.renderer->UseFXAAOff();  // charts are 2D vector drawings: lines and text stay crisp without it
  scene.chart = vtkSmartPointer<vtkChartXY>::New();
  vtkNew<vtkContextActor> actor;
  actor->GetScene()->AddItem(scene.chart);
  scene.renderer->AddActor(actor);
  const int font = detail::font_size_for(size.height) * 8 / 10;
  scene.chart->SetTitle(title);
  scene.chart->GetTitleProperties()->SetFontSize(font * 12 / 10);
  scene.chart->GetTitleProperties()->SetColor(detail::text_colour[0], detail::text_colour[1],
                                              detail::text_colour[2]);
  scene.chart->SetShowLegend(true);
  scene.chart->GetLegend()->SetLabelSize(font * 9 / 10);
  return scene;
}

/// Puts the legend in the corner of the plot where the fewest curve points fall (it hides the least).
void place_legend(vtkChartXY* chart, const LineChart& spec, const double low[2], const double high[2]) {
  const auto position = [&](double x, double y) {
    const double u = spec.x_logarithmic
                         ? (std::log10(x) - std::log10(low[0])) / (std::log10(high[0]) - std::log10(low[0]))
                         : (x - low[0]) / (high[0] - low[0]);
    return std::array<double, 2>{u, (y - low[1]) / (high[1] - low[1])};
  };
  // Corners: top right, top left, bottom right, bottom left; the legend covers about 40% x 30%.
  std::array<int, 4> counts{};
  for (const Curve& curve : spec.curves) {
    // Along the segments, not only at the points: a straight line of two points still counts.
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      const std::size_t j = std::min(i + 1, curve.x.size() - 1);
      for (int step = 0; step < 10; ++step) {
        const double f = step / 10.0;
        const auto [u, v] =
            position(curve.x[i] + f * (curve.x[j] - curve.x[i]), curve.y[i] + f * (curve.y[j] - curve.y[i]));
        const bool right = u > 0.6;
        const bool left = u < 0.4;
        const bool top = v > 0.7;
        const bool bottom = v < 0.3;
        if (top && right) ++counts[0];
        if (top && left) ++counts[1];
        if (bottom && right) ++counts[2];
        if (bottom && left) ++counts[3];
      }
    }
  }
  const auto best = static_cast<int>(std::min_element(counts.begin(), counts.end()) - counts.begin());
  chart->GetLegend()->SetHorizontalAlignment(best % 2 == 0 ? vtkChartLegend::RIGHT : vtkChartLegend::LEFT);
  chart->GetLegend()->SetVerticalAlignment(best < 2 ? vtkChartLegend::TOP : vtkChartLegend::BOTTOM);
}

ChartScene build_line_chart(Renderer::Impl& impl, const LineChart& spec, ImageSize size) {
  ChartScene scene = new_chart_scene(impl, spec.title, size);
  const int font = detail::font_size_for(size.height) * 8 / 10;
  double low[2] = {HUGE_VAL, HUGE_VAL};
  double high[2] = {-HUGE_VAL, -HUGE_VAL};
  for (std::size_t c = 0; c < spec.curves.size(); ++c) {
    const Curve& curve = spec.curves[c];
    if (curve.x.size() != curve.y.size() || curve.x.empty()) {
      throw InputError(
          fmt::format("chart '{}', curve '{}': {} x values and {} y values; expected the same "
                      "number, at least one",
                      spec.title, curve.name, curve.x.size(), curve.y.size()));
    }
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x;
    x->SetName("x");
    vtkNew<vtkDoubleArray> y;
    y->SetName(curve.name.empty() ? fmt::format("curve {}", c + 1).c_str() : curve.name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(curve.x.size()));
    for (std::size_t i = 0; i < curve.x.size(); ++i) {
      if (spec.x_logarithmic && !(curve.x[i] > 0.0)) {
        throw InputError(fmt::format("chart '{}', curve '{}': x = {} on a logarithmic axis; expected x > 0",
                                     spec.title, curve.name, curve.x[i]));
      }
      table->SetValue(static_cast<vtkIdType>(i), 0, spec.x_logarithmic ? std::log10(curve.x[i]) : curve.x[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, curve.y[i]);
      low[0] = std::min(low[0], curve.x[i]);
      high[0] = std::max(high[0], curve.x[i]);
      low[1] = std::min(low[1], curve.y[i]);
      high[1] = std::max(high[1], curve.y[i]);
    }
    vtkPlot* plot = scene.chart->AddPlot(vtkChart::LINE);
    plot->SetInputData(table, 0, 1);
    const auto& colour = curve_colours[c % curve_colours.size()];
    plot->SetColor(colour[0], colour[1], colour[2], 255);
    plot->SetWidth(static_cast<float>(std::max(1.5, size.height / 400.0)));
  }
  place_legend(scene.chart, spec, low, high);
  vtkAxis* bottom = scene.chart->GetAxis(vtkAxis::BOTTOM);
  vtkAxis* left = scene.chart->GetAxis(vtkAxis::LEFT);
  style_axis(bottom, spec.x_label, font);
  style_axis(left, spec.y_label, font);
  if (spec.x_logarithmic && !spec.curves.empty()) {
    // The curves are drawn against log10(x) with ticks at 1, 2 and 5 per decade: VTK 9.1's own log axis
    // left line plots undrawn.
    vtkNew<vtkDoubleArray> positions;
    vtkNew<vtkStringArray> labels;
    for (double decade = std::pow(10.0, std::floor(std::log10(low[0]))); decade <= high[0]; decade *= 10.0) {
      for (double factor : {1.0, 2.0, 5.0}) {
        const double tick = factor * decade;
        if (tick < low[0] * (1 - 1e-9) || tick > high[0] * (1 + 1e-9)) continue;
        positions->InsertNextValue(std::log10(tick));
        labels->InsertNextValue(fmt::format("{:g}", tick));
      }
    }
    bottom->SetCustomTickPositions(positions, labels);
    bottom->SetBehavior(vtkAxis::FIXED);
    bottom->SetRange(std::log10(low[0]), std::log10(high[0]));
  }
  if (spec.equal_axes && !spec.curves.empty()) {
    // The same metres per pixel on both axes, estimated from the plot area inside the chart's margins.
    const double plot_width = size.width * 0.80;
    const double plot_height = size.height * 0.70;
    const double span_x = std::max(high[0] - low[0], 1e-9) * 1.1;
    const double span_y = std::max(high[1] - low[1], 1e-9) * 1.1;
    const double scale = std::max(span_x / plot_width, span_y / plot_height);
    const double cx = 0.5 * (low[0] + high[0]);
    const double cy = 0.5 * (low[1] + high[1]);
    bottom->SetBehavior(vtkAxis::FIXED);
    left->SetBehavior(vtkAxis::FIXED);
    bottom->SetRange(cx - 0.5 * scale * plot_width, cx + 0.5 * scale * plot_width);
    left->SetRange(cy - 0.5 * scale * plot_height, cy + 0.5 * scale * plot_height);
  }
  return scene;
}

ChartScene build_bar_chart(Renderer::Impl& impl, const BarChart& spec, ImageSize size) {
  ChartScene scene = new_chart_scene(impl, spec.title, size);
  const int font = detail::font_size_for(size.height) * 8 / 10;
  if (spec.values.size() != spec.series_names.size()) {
    throw InputError(
        fmt::format("bar chart '{}': {} series names and {} value rows; expected one row per series",
                    spec.title, spec.series_names.size(), spec.values.size()));
  }
  for (std::size_t s = 0; s < spec.values.size(); ++s) {
    if (spec.values[s].size() != spec.categories.size()) {
      throw InputError(fmt::format("bar chart '{}', series '{}': {} values for {} categories", spec.title,
                                   spec.series_names[s], spec.values[s].size(), spec.categories.size()));
    }
    vtkNew<vtkTable> table;
    vtkNew<vtkDoubleArray> x;
    x->SetName("category");
    vtkNew<vtkDoubleArray> y;
    y->SetName(spec.series_names[s].c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(spec.categories.size()));
    for (std::size_t c = 0; c < spec.categories.size(); ++c) {
      table->SetValue(static_cast<vtkIdType>(c), 0, static_cast<double>(c + 1));
      table->SetValue(static_cast<vtkIdType>(c), 1, spec.values[s][c]);
    }
    vtkPlot* plot = scene.chart->AddPlot(vtkChart::BAR);
    plot->SetInputData(table, 0, 1);
    const auto& colour = curve_colours[s % curve_colours.size()];
    plot->SetColor(colour[0], colour[1], colour[2], 255);
  }
  scene.chart->SetBarWidthFraction(0.8f);
  vtkAxis* bottom = scene.chart->GetAxis(vtkAxis::BOTTOM);
  vtkAxis* left = scene.chart->GetAxis(vtkAxis::LEFT);
  style_axis(bottom, "", font);
  style_axis(left, spec.y_label, font);
  vtkNew<vtkDoubleArray> positions;
  vtkNew<vtkStringArray> labels;
  for (std::size_t c = 0; c < spec.categories.size(); ++c) {
    positions->InsertNextValue(static_cast<double>(c + 1));
    labels->InsertNextValue(spec.categories[c]);
  }
  bottom->SetCustomTickPositions(positions, labels);
  bottom->SetBehavior(vtkAxis::FIXED);
  bottom->SetRange(0.4, static_cast<double>(spec.categories.size()) + 0.6);
  bottom->SetGridVisible(false);
  left->SetBehavior(vtkAxis::FIXED);
  double top_value = 0.0;
  for (const auto& row : spec.values) {
    for (double v : row) top_value = std::max(top_value, v);
  }
  left->SetRange(0.0, top_value > 0.0 ? top_value * 1.15 : 1.0);
  return scene;
}

void export_scene(Renderer::Impl& impl, ChartScene& scene, ImageSize size, const std::string& path) {
  const std::filesystem::path target(path);
  const std::string extension = target.extension().string();
  vtkNew<vtkGL2PSExporter> exporter;
  if (extension == ".svg") {
    exporter->SetFileFormatToSVG();
  } else if (extension == ".pdf") {
    exporter->SetFileFormatToPDF();
  } else if (extension == ".eps") {
    exporter->SetFileFormatToEPS();
  } else {
    throw InputError(fmt::format("{}: vector charts are written as .svg, .pdf or .eps", path));
  }
  impl.window.render(scene.renderer, size.width, size.height);
  exporter->SetRenderWindow(impl.window.window());
  // GL2PS appends the extension to the prefix itself.
  exporter->SetFilePrefix((target.parent_path() / target.stem()).string().c_str());
  exporter->CompressOff();
  // VTK's OpenGL2 GL2PS path always adds the background as a raster image: PDF and EPS embed it, while
  // Debian's gl2ps (built without libpng) leaves it out of SVG with a warning, so an SVG page is
  // transparent. Curves, axes and text are vector in all three.
  exporter->DrawBackgroundOn();
  exporter->TextAsPathOff();
  exporter->Write();
  if (!std::filesystem::exists(target) || std::filesystem::file_size(target) == 0) {
    throw RunError(fmt::format("vtkGL2PSExporter did not write {}", path));
  }
}

}  // namespace

Image Renderer::render_contour_map(const ThicknessGrid& grid, const FlumeGeometry& layout,
                                   const ContourMapStyle& style, ImageSize size) {
  check_grid(grid);
  if (!(style.isoline_step > 0.0)) {
    throw InputError(
        fmt::format("contour map isoline step {} m: expected a positive step", style.isoline_step));
  }
  auto renderer = impl_->new_renderer();
  double peak_mm = 0.0;
  vtkNew<vtkImageData> image;
  image->SetDimensions(grid.nx, grid.ny, 1);
  image->SetOrigin(grid.x0, grid.y0, 0.0);
  image->SetSpacing(grid.dx, grid.dy, 1.0);
  vtkNew<vtkFloatArray> thickness;
  thickness->SetName("thickness_mm");
  thickness->SetNumberOfValues(static_cast<vtkIdType>(grid.thickness.size()));
  for (std::size_t k = 0; k < grid.thickness.size(); ++k) {
    // NaN (no deposit reaches the cell, as report::ThicknessGrid marks it) draws as bare ground.
    const double mm = std::isfinite(grid.thickness[k]) ? 1000.0 * grid.thickness[k] : 0.0;
    peak_mm = std::max(peak_mm, mm);
    thickness->SetValue(static_cast<vtkIdType>(k), static_cast<float>(mm));
  }
  image->GetPointData()->SetScalars(thickness);
  const double step_mm = 1000.0 * style.isoline_step;
  const double top_mm = std::max(step_mm, std::ceil(peak_mm / step_mm) * step_mm);

  // Filled field: bare ground (no deposit) stays white.
  auto colours = detail::viridis_linear(0.0, top_mm);
  colours->SetBelowRangeColor(1.0, 1.0, 1.0, 1.0);
  colours->UseBelowRangeColorOn();
  colours->SetTableRange(1e-3, top_mm);
  vtkNew<vtkImageDataGeometryFilter> surface;
  surface->SetInputData(image);
  vtkNew<vtkPolyDataMapper> surface_mapper;
  surface_mapper->SetInputConnection(surface->GetOutputPort());
  surface_mapper->SetLookupTable(colours);
  surface_mapper->UseLookupTableScalarRangeOn();
  surface_mapper->InterpolateScalarsBeforeMappingOn();
  vtkNew<vtkActor> surface_actor;
  surface_actor->SetMapper(surface_mapper);
  surface_actor->GetProperty()->LightingOff();
  surface_actor->SetPosition(0.0, 0.0, -0.01);  // below the isolines, which would z-fight in its plane
  renderer->AddActor(surface_actor);

  // Isolines every step, each labelled once where it crosses the chute centre line on the far side
  // (or at its point farthest along X): vtkLabeledContourMapper drew nothing on this context (it masks
  // labels with the stencil buffer), so the labels are text actors placed in world coordinates.
  vtkNew<vtkContourFilter> contours;
  contours->SetInputData(image);
  int level_count = 0;
  for (double level = step_mm; level < peak_mm; level += step_mm) contours->SetValue(level_count++, level);
  if (level_count > 0) {
    contours->Update();
    vtkPolyData* lines = contours->GetOutput();
    vtkNew<vtkPolyDataMapper> isoline_mapper;
    isoline_mapper->SetInputData(lines);
    isoline_mapper->ScalarVisibilityOff();
    vtkNew<vtkActor> isoline_actor;
    isoline_actor->SetMapper(isoline_mapper);
    isoline_actor->GetProperty()->SetColor(0.15, 0.15, 0.15);
    isoline_actor->GetProperty()->SetLineWidth(static_cast<float>(std::max(1.0, size.height / 400.0)));
    isoline_actor->GetProperty()->LightingOff();
    renderer->AddActor(isoline_actor);
    // For each level, the contour point with the largest x near the centre line.
    vtkDataArray* values = lines->GetPointData()->GetScalars();
    std::map<long, std::array<double, 3>> label_at;
    for (vtkIdType p = 0; values != nullptr && p < lines->GetNumberOfPoints(); ++p) {
      const long level = std::lround(values->GetTuple1(p) / step_mm);
      double point[3];
      lines->GetPoint(p, point);
      // Prefer points near the centre line, then far along x.
      const double score = point[0] - 2.0 * std::abs(point[1] - layout.chute_centre_y);
      auto found = label_at.find(level);
      if (found == label_at.end() || score > found->second[2]) label_at[level] = {point[0], point[1], score};
    }
    for (const auto& [level, where] : label_at) {
      auto text = vtkSmartPointer<vtkTextActor>::New();
      text->SetInput(fmt::format("{:g}", level * step_mm).c_str());
      text->GetPositionCoordinate()->SetCoordinateSystemToWorld();
      text->GetPositionCoordinate()->SetValue(where[0], where[1], 0.2);
      vtkTextProperty* property = text->GetTextProperty();
      property->SetFontSize(detail::font_size_for(size.height) * 7 / 10);
      property->SetFontFamilyToArial();
      property->SetColor(detail::text_colour[0], detail::text_colour[1], detail::text_colour[2]);
      property->SetBackgroundColor(1.0, 1.0, 1.0);
      property->SetBackgroundOpacity(0.75);
      property->SetJustificationToCentered();
      property->SetVerticalJustificationToCentered();
      renderer->AddActor2D(text);
    }
  }

  // The valley's lines: bottom, crests, chute outlet edge; and the chute centre line.
  const double d = layout.crest_half_width;
  const double outlet = layout.outlet[0];
  const double z = 0.5;  // above the field, towards the camera
  const double y_end = layout.valley_length;
  const double half = layout.chute_width / 2.0;
  renderer->AddActor(line_actor({{Point3{0, 0, z}, Point3{0, y_end, z}},
                                 {Point3{-d, 0, z}, Point3{-d, y_end, z}},
                                 {Point3{d, 0, z}, Point3{d, y_end, z}}},
                                detail::edge_colour, 1.0));
  renderer->AddActor(line_actor(
      {{Point3{outlet, layout.chute_centre_y - half, z}, Point3{outlet, layout.chute_centre_y + half, z}},
       {Point3{outlet - 0.3, layout.chute_centre_y, z}, Point3{d + 0.1, layout.chute_centre_y, z}}},
      {0.8, 0.2, 0.1}, 2.0));

  // Oriented as the top view (landslide side at the bottom), framed on the deposit and the outlet.
  double deposit_low[2] = {outlet, layout.chute_centre_y - half};
  double deposit_high[2] = {d, layout.chute_centre_y + half};
  for (int j = 0; j < grid.ny; ++j) {
    for (int i = 0; i < grid.nx; ++i) {
      if (!(grid.value(i, j) > 0.0)) continue;
      deposit_low[0] = std::min(deposit_low[0], grid.x0 + i * grid.dx);
      deposit_high[0] = std::max(deposit_high[0], grid.x0 + i * grid.dx);
      deposit_low[1] = std::min(deposit_low[1], grid.y0 + j * grid.dy);
      deposit_high[1] = std::max(deposit_high[1], grid.y0 + j * grid.dy);
    }
  }
  vtkCamera* camera = renderer->GetActiveCamera();
  const double x_low = deposit_low[0] - 0.1;
  const double x_high = deposit_high[0] + 0.1;
  const double y_mid = 0.5 * (deposit_low[1] + deposit_high[1]);
  // Room on the right for the legend.
  const double box_width = (deposit_high[1] - deposit_low[1]) * 1.3 + 0.2;
  const double box_height = x_high - x_low;
  const double aspect = static_cast<double>(size.width) / size.height;
  const double half_height = std::max(box_height / 2.0, box_width / 2.0 / aspect);
  camera->ParallelProjectionOn();
  camera->SetFocalPoint(0.5 * (x_low + x_high), y_mid, 0.0);
  camera->SetPosition(0.5 * (x_low + x_high), y_mid, 10.0);
  camera->SetViewUp(1.0, 0.0, 0.0);
  camera->SetParallelScale(half_height);
  renderer->ResetCameraClippingRange();

  const int font = detail::font_size_for(size.height);
  if (!style.title.empty()) renderer->AddActor2D(detail::make_text(style.title, 0.5, 0.97, font, 1, true));
  auto legend_colours = detail::viridis_linear(0.0, top_mm);
  renderer->AddActor2D(detail::make_legend(legend_colours, "h (mm)", size.height, false));
  detail::add_scale_bar(renderer, 2.0 * half_height / size.height, size.width, size.height);
  return impl_->draw(renderer, size);
}

Image Renderer::render_chart(const LineChart& chart, ImageSize size) {
  ChartScene scene = build_line_chart(*impl_, chart, size);
  return impl_->draw(scene.renderer, size);
}

Image Renderer::render_chart(const BarChart& chart, ImageSize size) {
  ChartScene scene = build_bar_chart(*impl_, chart, size);
  return impl_->draw(scene.renderer, size);
}

void Renderer::export_chart(const LineChart& chart, ImageSize size, const std::string& path) {
  ChartScene scene = build_line_chart(*impl_, chart, size);
  export_scene(*impl_, scene, size, path);
}

void Renderer::export_chart(const BarChart& chart, ImageSize size, const std::string& path) {
  ChartScene scene = build_bar_chart(*impl_, chart, size);
  export_scene(*impl_, scene, size, path);
}

}  // namespace debrislab::render
