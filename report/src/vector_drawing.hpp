// The drawing of one of the report's own charts, kept with its Figure (Figure::vector) so that the PDF draws
// the chart itself, as vectors, where it would otherwise embed the chart's PNG. Private to the library: the
// public header only names the type.
#pragma once

#include <cairo.h>

#include <functional>

#include "debrislab/report/document.hpp"

namespace debrislab::report {

struct VectorDrawing {
  std::function<void(cairo_t*, double width, double height)> draw;  ///< in the chart's own units
  double width = 0.0;                                               ///< [chart units; the PNG's pixels]
  double height = 0.0;
};

}  // namespace debrislab::report
