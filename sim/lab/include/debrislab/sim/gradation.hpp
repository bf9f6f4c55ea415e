// Gradation curves (cumulative mass passing, paper Fig. 1) and the seeded diameter sampler that fills the
// lab's bin. The curves are data: scenes/gradations/{fine,even,coarse}.csv, read at run time.
//
// Between two rows of a curve the passing fraction is linear in ln(d) (a straight line on the usual
// semi-log plot). With mass spread evenly over ln(d) inside a segment, the number of particles per ln(d) is
// proportional to d^-3, so inside a segment [a, b] diameters follow the number density n(d) ~ d^-4, and a
// segment holding the mass fraction f of a solid volume V holds
//   N = V f (6 / pi) (a^-3 - b^-3) / (3 ln(b / a))
// particles. The sampler and expected_particle_count() use the same law.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "debrislab/sim/lab.hpp"

namespace debrislab::sim {

/// A cumulative mass-passing curve: diameters [m] strictly increasing, passing fractions from 0 to 1.
struct GradationCurve {
  std::string name;         ///< "fine", "even", "coarse" or the file's stem
  std::string source_path;  ///< the file it was read from, for messages
  std::vector<double> diameters;
  std::vector<double> passing;

  /// Number of segments (sieve intervals); a particle's size class is its segment index.
  int segment_count() const { return static_cast<int>(diameters.size()) - 1; }
};

/// Parses a curve in CSV: '#' comments, the header `diameter_mm,passing_percent`, then rows; the first row
/// passes 0%, the last 100%, diameters strictly increasing, passing non-decreasing. InputError otherwise.
GradationCurve parse_gradation(std::string_view text, const std::string& path_for_messages);

/// Reads the curve file at `path`.
GradationCurve read_gradation_file(const std::string& path);

/// Where a lab scene's curve is read from: `gradations/<name>.csv` next to the scene file when that file
/// exists, otherwise among the shipped scenes (shipped_scenes_directory()).
std::string gradation_file_path(const LabScene& lab);

/// The lab scene's gradation curve, read from gradation_file_path().
GradationCurve load_gradation(const LabScene& lab);

/// Cumulative mass fraction passing `diameter` [m] at scale 1 (0 below the first row, 1 above the last).
double passing_at(const GradationCurve& curve, double diameter);

/// Expected number of particles in `solid_volume` [m^3] with every diameter multiplied by `scale`.
double expected_particle_count(const GradationCurve& curve, double solid_volume, double scale);

/// Seeded diameters [m] whose volumes add up to `solid_volume` (to within one particle per segment), with
/// the mass distribution of `curve` and every diameter multiplied by `scale`. Each segment is drawn until
/// its share of the volume is reached, so the realised curve is exact at the rows and random between them.
/// Same seed, same list. The list is in drawing order (segments in turn, smallest first).
std::vector<double> sample_diameters(const GradationCurve& curve, double solid_volume, double scale,
                                     std::uint64_t seed);

/// The size class of a diameter [m] drawn at `scale`: the index of its curve segment, 0 for the finest.
int size_class(const GradationCurve& curve, double diameter, double scale);

/// Realised cumulative mass fraction of `diameters` [m] passing `diameter` [m] (both at the same scale).
double realised_passing(const std::vector<double>& diameters, double diameter);

/// Largest |realised - target| of the cumulative mass curve, at the rows and at 8 points inside every
/// segment (geometric spacing), for diameters drawn at `scale`.
double largest_curve_gap(const GradationCurve& curve, const std::vector<double>& diameters, double scale);

}  // namespace debrislab::sim
