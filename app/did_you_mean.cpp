#include <algorithm>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "commands.hpp"

namespace debrislab::app {

namespace {

/// Levenshtein distance: insertions, deletions and substitutions.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string did_you_mean(const std::string& given, const std::vector<std::string>& names) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& name : names) {
    const std::size_t d = edit_distance(given, name);
    if (best == nullptr || d < best_distance) best = &name, best_distance = d;
  }
  const std::size_t limit = std::max<std::size_t>(2, given.size() / 3);
  return best != nullptr && best_distance <= limit ? fmt::format(": did you mean '{}'?", *best) : "";
}

}  // namespace debrislab::app
