#include "debrislab/sim/gradation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/shipped_data.hpp"

namespace debrislab::sim {
namespace {

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

double parse_number(std::string_view field, const std::string& path, int line, const char* column) {
  const std::string text(trim(field));
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size() || !std::isfinite(value)) {
    throw InputError(fmt::format("{}:{}: {} = '{}': expected a number", path, line, column, text));
  }
  return value;
}

/// Uniform in [0, 1) from the top 53 bits, so the stream is the same on every standard library.
double uniform(std::mt19937_64& generator) {
  return static_cast<double>(generator() >> 11) * 0x1.0p-53;
}

double sphere_volume(double diameter) {
  return std::numbers::pi / 6.0 * diameter * diameter * diameter;
}

}  // namespace

GradationCurve parse_gradation(std::string_view text, const std::string& path) {
  GradationCurve curve;
  curve.source_path = path;
  curve.name = std::filesystem::path(path).stem().string();
  bool header_seen = false;
  int line_number = 0;
  std::istringstream stream{std::string(text)};
  std::string raw;
  while (std::getline(stream, raw)) {
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;
    if (!header_seen) {
      if (line != "diameter_mm,passing_percent") {
        throw InputError(fmt::format("{}:{}: header '{}': expected 'diameter_mm,passing_percent'", path,
                                     line_number, line));
      }
      header_seen = true;
      continue;
    }
    const auto comma = line.find(',');
    if (comma == std::string_view::npos || line.find(',', comma + 1) != std::string_view::npos) {
      throw InputError(fmt::format("{}:{}: row '{}': expected two fields 'diameter_mm,passing_percent'", path,
                                   line_number, line));
    }
    const double diameter_mm = parse_number(line.substr(0, comma), path, line_number, "diameter_mm");
    const double percent = parse_number(line.substr(comma + 1), path, line_number, "passing_percent");
    if (diameter_mm <= 0.0 || (!curve.diameters.empty() && diameter_mm * 1e-3 <= curve.diameters.back())) {
      throw InputError(
          fmt::format("{}:{}: diameter_mm = {}: expected a positive diameter larger than the "
                      "row before",
                      path, line_number, diameter_mm));
    }
    if (percent < 0.0 || percent > 100.0 ||
        (!curve.passing.empty() && percent * 0.01 < curve.passing.back())) {
      throw InputError(fmt::format("{}:{}: passing_percent = {}: expected 0 to 100, not below the row before",
                                   path, line_number, percent));
    }
    curve.diameters.push_back(diameter_mm * 1e-3);
    curve.passing.push_back(percent * 0.01);
  }
  if (curve.diameters.size() < 2) {
    throw InputError(fmt::format("{}: {} rows: expected at least two rows", path, curve.diameters.size()));
  }
  if (curve.passing.front() != 0.0 || curve.passing.back() != 1.0) {
    throw InputError(
        fmt::format("{}: passing_percent runs from {} to {}: expected 0 at the first row and "
                    "100 at the last",
                    path, 100.0 * curve.passing.front(), 100.0 * curve.passing.back()));
  }
  return curve;
}

GradationCurve read_gradation_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(fmt::format("{}: cannot open the gradation curve", path));
  std::ostringstream text;
  text << file.rdbuf();
  return parse_gradation(text.str(), path);
}

std::string gradation_file_path(const LabScene& lab) {
  const std::string file_name = fmt::format("{}.csv", gradation_name(lab.gradation));
  if (!lab.source_path.empty()) {
    const auto beside = std::filesystem::path(lab.source_path).parent_path() / "gradations" / file_name;
    if (std::filesystem::is_regular_file(beside)) return beside.string();
  }
  return (shipped_scenes_directory() / "gradations" / file_name).string();
}

GradationCurve load_gradation(const LabScene& lab) {
  GradationCurve curve = read_gradation_file(gradation_file_path(lab));
  curve.name = std::string(gradation_name(lab.gradation));
  return curve;
}

double passing_at(const GradationCurve& curve, double diameter) {
  if (diameter <= curve.diameters.front()) return 0.0;
  if (diameter >= curve.diameters.back()) return 1.0;
  const auto upper = std::upper_bound(curve.diameters.begin(), curve.diameters.end(), diameter);
  const auto i = static_cast<std::size_t>(upper - curve.diameters.begin()) - 1;
  const double a = curve.diameters[i];
  const double b = curve.diameters[i + 1];
  const double weight = std::log(diameter / a) / std::log(b / a);
  return curve.passing[i] + weight * (curve.passing[i + 1] - curve.passing[i]);
}

double expected_particle_count(const GradationCurve& curve, double solid_volume, double scale) {
  double count = 0.0;
  for (int i = 0; i < curve.segment_count(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double fraction = curve.passing[k + 1] - curve.passing[k];
    const double a = curve.diameters[k] * scale;
    const double b = curve.diameters[k + 1] * scale;
    count += solid_volume * fraction * (6.0 / std::numbers::pi) * (std::pow(a, -3.0) - std::pow(b, -3.0)) /
             (3.0 * std::log(b / a));
  }
  return count;
}

std::vector<double> sample_diameters(const GradationCurve& curve, double solid_volume, double scale,
                                     std::uint64_t seed) {
  if (!(solid_volume > 0.0) || !(scale > 0.0)) {
    throw InputError(fmt::format("{}: solid volume {} m^3 and scale {}: expected both positive",
                                 curve.source_path, solid_volume, scale));
  }
  std::mt19937_64 generator(seed);
  std::vector<double> diameters;
  diameters.reserve(static_cast<std::size_t>(1.05 * expected_particle_count(curve, solid_volume, scale)) +
                    16);
  for (int i = 0; i < curve.segment_count(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double target = solid_volume * (curve.passing[k + 1] - curve.passing[k]);
    if (target <= 0.0) continue;
    // Inverse CDF of n(d) ~ d^-4 on [a, b]: d = (a^-3 - u (a^-3 - b^-3))^(-1/3).
    const double a_inv3 = std::pow(curve.diameters[k] * scale, -3.0);
    const double b_inv3 = std::pow(curve.diameters[k + 1] * scale, -3.0);
    double volume = 0.0;
    while (volume < target) {
      const double diameter = std::pow(a_inv3 - uniform(generator) * (a_inv3 - b_inv3), -1.0 / 3.0);
      const double particle = sphere_volume(diameter);
      // The last particle of a segment is kept only if it brings the volume closer to the target.
      if (volume + particle > target && volume + particle - target > target - volume) break;
      diameters.push_back(diameter);
      volume += particle;
    }
  }
  return diameters;
}

int size_class(const GradationCurve& curve, double diameter, double scale) {
  const double unscaled = diameter / scale;
  const auto upper = std::upper_bound(curve.diameters.begin(), curve.diameters.end(), unscaled);
  const int index = static_cast<int>(upper - curve.diameters.begin()) - 1;
  return std::clamp(index, 0, curve.segment_count() - 1);
}

double realised_passing(const std::vector<double>& diameters, double diameter) {
  double passing = 0.0;
  double total = 0.0;
  for (const double d : diameters) {
    const double volume = sphere_volume(d);
    total += volume;
    if (d <= diameter) passing += volume;
  }
  return total > 0.0 ? passing / total : 0.0;
}

double largest_curve_gap(const GradationCurve& curve, const std::vector<double>& diameters, double scale) {
  std::vector<double> sorted = diameters;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> cumulative(sorted.size());
  double total = 0.0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    total += sphere_volume(sorted[i]);
    cumulative[i] = total;
  }
  const auto realised = [&](double diameter) {
    const auto end = std::upper_bound(sorted.begin(), sorted.end(), diameter);
    if (end == sorted.begin() || total <= 0.0) return 0.0;
    return cumulative[static_cast<std::size_t>(end - sorted.begin()) - 1] / total;
  };
  double gap = 0.0;
  for (int i = 0; i < curve.segment_count(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    for (int step = 0; step <= 8; ++step) {
      const double unscaled =
          curve.diameters[k] * std::pow(curve.diameters[k + 1] / curve.diameters[k], step / 8.0);
      gap = std::max(gap, std::abs(realised(unscaled * scale) - passing_at(curve, unscaled)));
    }
  }
  return gap;
}

}  // namespace debrislab::sim
