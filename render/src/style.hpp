// The look shared by every drawing: colours, the diameter colour map, text, scale bar.
#pragma once

#include <array>
#include <string>

#include <vtkSmartPointer.h>

class vtkActor2D;
class vtkLookupTable;
class vtkRenderer;
class vtkScalarBarActor;
class vtkTextActor;

namespace debrislab::render::detail {

using Rgb = std::array<double, 3>;

inline constexpr Rgb background_colour = {1.0, 1.0, 1.0};
inline constexpr Rgb text_colour = {0.1, 0.1, 0.1};
inline constexpr Rgb landslide_colour = {0.55, 0.68, 0.82};  // the flume: light blue-grey, like plexiglass
inline constexpr Rgb valley_colour = {0.72, 0.68, 0.62};     // the concrete trench and ground
inline constexpr Rgb edge_colour = {0.45, 0.45, 0.45};
inline constexpr double facet_opacity = 0.18;

/// Viridis (van der Walt and Smith, matplotlib 2015), a perceptually uniform map readable in grey
/// and by colour-blind readers, laid over [low, high] on a log10 scale.
vtkSmartPointer<vtkLookupTable> viridis_log(double low, double high);

/// A vertical colour legend with ticks at round values, in the box of normalised viewport coordinates
/// from (x, y) with size (width, height).
vtkSmartPointer<vtkScalarBarActor> make_legend(vtkLookupTable* map, const std::string& title,
                                               int image_height, bool logarithmic, double x, double y,
                                               double width, double height);

/// Text at a normalised viewport position; `justify` 0 left, 1 centre, 2 right; `top` aligns its top edge.
vtkSmartPointer<vtkTextActor> make_text(const std::string& text, double x, double y, int font_size,
                                        int justify, bool top);

/// Adds a scale bar (a bar of round length, at most `max_pixels` long, with its label above it) starting at
/// pixel (x0, y0) of an image `width` x `height`, for an orthographic camera showing `metres_per_pixel`.
void add_scale_bar(vtkRenderer* renderer, double metres_per_pixel, double x0, double y0, double max_pixels,
                   int width, int height);

/// A round length ("nice number": 1, 2 or 5 times a power of ten) not above `limit`.
double round_length_below(double limit);

/// Font size for an image of `height` pixels: legible at 270 and at 1080.
int font_size_for(int height);

}  // namespace debrislab::render::detail
