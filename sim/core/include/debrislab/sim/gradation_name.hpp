// The paper's three gradations (Table 1, Fig. 1), one vocabulary for scenes, run files and the report:
// scene files and data files (the run file's label, metrics.json, metrics.csv) say "fine", "even" and
// "coarse"; text for readers says the paper's "mainly fine", "even gradation" and "mainly coarse".
// Header-only, so that the report can use it without linking the simulator.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace debrislab::sim {

/// In the order of coarseness (comparisons along it use this order).
enum class Gradation { fine, even, coarse };

/// The word of scene and data files: "fine", "even", "coarse".
constexpr std::string_view gradation_name(Gradation gradation) {
  switch (gradation) {
    case Gradation::fine:
      return "fine";
    case Gradation::even:
      return "even";
    case Gradation::coarse:
      return "coarse";
  }
  return "even";
}

/// The paper's words: "mainly fine", "even", "mainly coarse".
constexpr std::string_view gradation_title(Gradation gradation) {
  switch (gradation) {
    case Gradation::fine:
      return "mainly fine";
    case Gradation::even:
      return "even";
    case Gradation::coarse:
      return "mainly coarse";
  }
  return "even";
}

/// Either word, in any case, with spaces, '-' or '_' between words; nullopt for anything else.
inline std::optional<Gradation> parse_gradation_name(std::string_view text) {
  std::string key;
  for (const char c : text) {
    key += c == '-' || c == ' ' ? '_' : static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  }
  if (key == "fine" || key == "mainly_fine") return Gradation::fine;
  if (key == "even") return Gradation::even;
  if (key == "coarse" || key == "mainly_coarse") return Gradation::coarse;
  return std::nullopt;
}

}  // namespace debrislab::sim
