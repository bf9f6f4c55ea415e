#include "debrislab/report/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>
#include <Eigen/Dense>

#include "debrislab/sim/error.hpp"

namespace debrislab::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double degrees(double radians) {
  return radians * 180.0 / std::numbers::pi;
}

double speed(const Vec3& v) {
  return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

bool over_valley(const LabGeometry& geometry, const Vec3& p) {
  return std::abs(p[0]) <= geometry.crest_half_width() && p[1] >= 0.0 && p[1] <= geometry.flume.valley_length;
}

struct WeightedValue {
  double value;
  double weight;
  std::size_t index;  // tie-break, so that equal values sort the same way every time
};

// Value below which `share` of the total weight lies (lower quantile of a weighted sample).
double weighted_quantile(std::vector<WeightedValue> sample, double share) {
  if (sample.empty()) return kNaN;
  std::sort(sample.begin(), sample.end(), [](const WeightedValue& a, const WeightedValue& b) {
    return a.value < b.value || (a.value == b.value && a.index < b.index);
  });
  double total = 0.0;
  for (const auto& s : sample) total += s.weight;
  double cumulative = 0.0;
  for (const auto& s : sample) {
    cumulative += s.weight;
    // Relative slack: a sum of equal weights must not miss its exact share by one rounding.
    if (cumulative >= share * total * (1.0 - 1e-12)) return s.value;
  }
  return sample.back().value;
}

// Mass-weighted mean diameter (mm) of the selected particles that pass `keep`.
template <class Keep>
double mean_diameter_mm(const ParticleConstants& particles, const std::vector<std::size_t>& selection,
                        Keep keep) {
  double mass = 0.0;
  double sum = 0.0;
  for (const std::size_t i : selection) {
    if (!keep(i)) continue;
    const double m = particle_mass(particles, i);
    mass += m;
    sum += m * 2000.0 * particles.radius[i];
  }
  return mass > 0.0 ? sum / mass : kNaN;
}

// Index of the first frame from `from` on whose `field` lies above `level` (rising) or below it (!rising);
// history.size() if there is none.
std::size_t first_crossed(const std::vector<FrameSummary>& history, std::size_t from, double level,
                          double FrameSummary::*field, bool rising) {
  for (std::size_t k = from; k < history.size(); ++k) {
    const double v = history[k].*field;
    if (rising ? v > level : v < level) return k;
  }
  return history.size();
}

// Linear interpolation of the time at which `field` first rises through (rising) or falls through
// (!rising) `level`, searched from index `from`.
double crossing_time(const std::vector<FrameSummary>& history, std::size_t from, double level,
                     double FrameSummary::*field, bool rising) {
  const std::size_t k = first_crossed(history, from, level, field, rising);
  if (k == history.size()) return kNaN;
  if (k == 0) return history[0].time;
  const double v = history[k].*field;
  const double before = history[k - 1].*field;
  const double t0 = history[k - 1].time;
  const double t1 = history[k].time;
  if (v == before) return t1;
  return t0 + (t1 - t0) * (level - before) / (v - before);
}

// A crossing timed from frames, and the spacing of the two frames around it (its resolution).
struct FrameCrossing {
  double time = kNaN;
  double spacing = 0.0;
};

// The first time `field` rises through `level` in `frames` (ascending time).
FrameCrossing rising_crossing(const std::vector<FrameSummary>& frames, double level,
                              double FrameSummary::*field) {
  FrameCrossing crossing;
  crossing.time = crossing_time(frames, 0, level, field, true);
  const std::size_t k = std::max<std::size_t>(1, first_crossed(frames, 0, level, field, true));
  if (k < frames.size()) crossing.spacing = frames[k].time - frames[k - 1].time;
  return crossing;
}

// The regular frames with the high-speed ones among them, ascending; a time both streams hold is kept once
// (the regular frame's).
std::vector<FrameSummary> with_high_speed(const RunInput& run) {
  std::vector<FrameSummary> frames = run.history;
  frames.insert(frames.end(), run.high_speed.begin(), run.high_speed.end());
  std::stable_sort(frames.begin(), frames.end(),
                   [](const FrameSummary& a, const FrameSummary& b) { return a.time < b.time; });
  const auto same_time = [](const FrameSummary& a, const FrameSummary& b) {
    return std::abs(a.time - b.time) < 1e-9;
  };
  frames.erase(std::unique(frames.begin(), frames.end(), same_time), frames.end());
  return frames;
}

}  // namespace

double RunMetrics::value(const std::string& id) const {
  for (const auto& m : metrics) {
    if (m.id == id) return m.value;
  }
  return kNaN;
}

std::vector<Metric> metric_definitions() {
  // id, name, unit, definition. The only place a metric is defined; compute_metrics fills the values.
  static const std::vector<Metric> definitions = {
      {"deposit_mass_share", "Deposit mass share", "1",
       "mass at rest over the valley (|x| <= crest, 0 <= y <= valley length) / total mass", kNaN},
      {"slope_mass_share", "Mass left on the slopes", "1",
       "mass upslope of the chute outlet (x < outlet x) / total mass", kNaN},
      {"beyond_mass_share", "Mass beyond the valley", "1",
       "mass beyond the opposite crest (x > crest) / total mass", kNaN},
      {"trench_mass_share", "Trench share of the mass that left the chute", "1",
       "mass between the crests / mass past the chute outlet: (1 - slope share - beyond share) / (1 - slope "
       "share)",
       kNaN},
      {"end_wall_mass_share", "Deposit mass at the valley ends", "1",
       "deposit mass within 0.1 m of either end wall (y = 0, y = valley length) / deposit mass: 0 for a "
       "deposit whose outline closes inside the valley",
       kNaN},
      {"deposit_particle_count", "Deposit particles", "1", "number of particles in the deposit", kNaN},
      {"deposit_length_m", "Length along X", "m",
       "extent along X of the largest component of the plan outline", kNaN},
      {"deposit_width_m", "Width along Y", "m",
       "extent along Y of the largest component of the plan outline; not given (n/a) when that outline comes "
       "within 0.1 m of an end wall, where the valley clips it",
       kNaN},
      {"outline_at_end_wall", "Outline clipped by an end wall", "1",
       "1 when the largest component of the plan outline comes within 0.1 m of an end wall, else 0", kNaN},
      {"plan_area_m2", "Plan area", "m2",
       "area inside the plan outline (alpha shape of the particles' plan discs), all components", kNaN},
      {"outline_irregularity", "Outline irregularity", "1", "1 - plan area / area of its convex hull", kNaN},
      {"outline_roughness", "Outline roughness", "1",
       "1 - perimeter of the convex hull of the plan outline's outer boundary / that boundary's perimeter "
       "(largest component; 0 for a convex outline, rising as its edge grows jagged)",
       kNaN},
      {"max_thickness_m", "Maximum thickness", "m",
       "largest vertical thickness (top of debris above the valley surface) on the thickness grid", kNaN},
      {"centroid_x_m", "Centroid x", "m", "mass-weighted mean x of the deposit", kNaN},
      {"centroid_y_m", "Centroid y", "m", "mass-weighted mean y of the deposit", kNaN},
      {"centroid_z_m", "Centroid z", "m", "mass-weighted mean z of the deposit", kNaN},
      {"outlet_distance_m", "Distance from the chute outlet", "m", "deposit centroid x - chute outlet x",
       kNaN},
      {"inner_bank_height_m", "Stacking height, landslide side", "m",
       "mean deposit surface on the centre-line profile over x < 0 (above the valley bottom), where it has "
       "debris",
       kNaN},
      {"outer_bank_height_m", "Stacking height, opposite side", "m",
       "mean deposit surface on the centre-line profile over x > 0 (above the valley bottom), where it has "
       "debris",
       kNaN},
      {"opposite_bank_reach_m", "Reach up the opposite bank", "m",
       "highest valley-surface elevation on the opposite bank (x > 0) covered by the deposit (thickness "
       "grid)",
       kNaN},
      {"profile_angle_deg", "Profile angle", "deg",
       "atan of the least-squares slope of the centre-line surface profile; positive rising towards +X",
       kNaN},
      {"profile_roughness_m", "Profile roughness", "m",
       "RMS residual of the centre-line profile about its line", kNaN},
      {"heim_ratio_toe", "Heim ratio H/L (top to toe)", "1",
       "(release top z - toe z) / (toe x - release top x); toe: deposit particle of largest x", kNaN},
      {"apparent_friction_toe_deg", "Apparent friction angle (top to toe)", "deg", "atan(H/L top to toe)",
       kNaN},
      {"heim_ratio_com", "Heim ratio H/L (centres of mass)", "1",
       "(release centroid z - deposit centroid z) / (deposit centroid x - release centroid x)", kNaN},
      {"apparent_friction_com_deg", "Apparent friction angle (centres of mass)", "deg",
       "atan(H/L centres of mass)", kNaN},
      {"time_enter_valley_s", "Time of entering the valley", "s",
       "time the flow front (the x beyond which front_mass_share = 1% of the mass lies) crosses the chute "
       "outlet: run event front_at_outlet (every step), else from the frames",
       kNaN},
      {"time_half_past_outlet_s", "Time half the mass has passed the outlet", "s",
       "time the x beyond which half the mass lies crosses the chute outlet (the bulk of the flow, not its "
       "front), interpolated between the frames around it: the high-speed ones where they cover it, else the "
       "regular ones",
       kNaN},
      {"time_accumulation_complete_s", "Time of completing accumulation", "s",
       "run event accumulation_complete, else first time after the peak that kinetic energy < rest share x "
       "peak",
       kNaN},
      {"spread_width_early_m", "Early width in the valley", "m",
       "5-95% mass-quantile span along Y of the debris over the valley when it first holds the early share "
       "of its "
       "final mass",
       kNaN},
      {"spread_width_final_m", "Final width in the valley", "m", "the same span in the last frame", kNaN},
      {"spread_ratio", "Spreading ratio", "1", "final width / early width", kNaN},
      {"early_centre_offset_m", "Early offset from the chute centre", "m",
       "|mass-weighted mean y of the early debris in the valley - chute centre y|", kNaN},
      {"mean_diameter_front_mm", "Mean diameter, front third", "mm",
       "mass-weighted mean diameter of the deposit's third of largest x (thirds of the span of centres)",
       kNaN},
      {"mean_diameter_back_mm", "Mean diameter, back third", "mm",
       "mass-weighted mean diameter of the deposit's third of smallest x", kNaN},
      {"front_back_diameter_ratio", "Front / back diameter ratio", "1",
       "mean diameter front third / back third (> 1: coarse at the front)", kNaN},
      {"mean_diameter_surface_mm", "Mean diameter, surface layer", "mm",
       "mass-weighted mean diameter of particles in the upper third of their column's thickness", kNaN},
      {"mean_diameter_bottom_mm", "Mean diameter, bottom layer", "mm",
       "mass-weighted mean diameter of particles in the lower third of their column's thickness", kNaN},
      {"surface_bottom_diameter_ratio", "Surface / bottom diameter ratio", "1",
       "mean diameter surface layer / bottom layer (> 1: coarse on top)", kNaN},
      {"coarse_fine_separation_x", "Coarse-fine separation along the flow", "1",
       "(centroid x of coarse class - centroid x of fine class) / deposit length", kNaN},
      {"coarse_fine_separation_z", "Coarse-fine separation in height", "1",
       "(mean height above the valley surface of coarse - of fine) / maximum thickness", kNaN},
      {"lacey_index", "Lacey mixing index", "1",
       "coarse vs rest, cubes of lacey_cell edge with >= lacey_min_particles particles; 0 segregated, 1 "
       "random",
       kNaN},
      {"coarse_share_middle_third", "Coarse share in the middle third", "1",
       "mass share of the coarse class in the middle third of the deposit along X", kNaN},
      {"fine_zone_area_m2", "Fine-particle zone area", "m2",
       "plan area of thickness-grid cells whose deposit particles are more than half fine by mass", kNaN},
  };
  return definitions;
}

double particle_mass(const ParticleConstants& particles, std::size_t i) {
  const double r = particles.radius[i];
  return 4.0 / 3.0 * std::numbers::pi * r * r * r * particles.density[i];
}

FrameSummary summarize_frame(const LabGeometry& geometry, const ParticleConstants& particles,
                             const ParticleState& state) {
  FrameSummary summary;
  summary.time = state.time;
  std::vector<WeightedValue> all_x, valley_y;
  all_x.reserve(state.position.size());
  double valley_y_moment = 0.0;
  for (std::size_t i = 0; i < state.position.size(); ++i) {
    const Vec3& p = state.position[i];
    const double m = particle_mass(particles, i);
    const double v = speed(state.velocity[i]);
    all_x.push_back({p[0], m, i});
    summary.kinetic_energy += 0.5 * m * v * v;
    if (over_valley(geometry, p)) {
      summary.valley_mass += m;
      valley_y_moment += m * p[1];
      valley_y.push_back({p[1], m, i});
    }
  }
  if (summary.valley_mass > 0.0) {
    summary.valley_centroid_y = valley_y_moment / summary.valley_mass;
    summary.valley_width = weighted_quantile(valley_y, 0.95) - weighted_quantile(valley_y, 0.05);
  }
  // The front: the x beyond which front_mass_share of the mass lies (a lone particle ahead is not the front).
  summary.front_x = all_x.empty() ? -std::numeric_limits<double>::infinity()
                                  : weighted_quantile(all_x, 1.0 - geometry.front_mass_share);
  summary.half_mass_x =
      all_x.empty() ? -std::numeric_limits<double>::infinity() : weighted_quantile(std::move(all_x), 0.5);
  return summary;
}

std::vector<TimeWindow> crossing_windows(const RunInput& run) {
  std::vector<double FrameSummary::*> fields = {&FrameSummary::half_mass_x};
  if (!run.events.contains("front_at_outlet")) fields.push_back(&FrameSummary::front_x);
  std::vector<TimeWindow> windows;
  for (const auto field : fields) {
    const std::size_t k = first_crossed(run.history, 0, run.geometry.flume.outlet[0], field, true);
    if (k > 0 && k < run.history.size()) windows.push_back({run.history[k - 1].time, run.history[k].time});
  }
  return windows;
}

std::vector<std::size_t> select_deposit(const LabGeometry& geometry, const ParticleConstants& particles,
                                        const ParticleState& state) {
  std::vector<std::size_t> deposit;
  for (std::size_t i = 0; i < state.position.size() && i < particles.radius.size(); ++i) {
    if (speed(state.velocity[i]) < geometry.rest_speed && over_valley(geometry, state.position[i])) {
      deposit.push_back(i);
    }
  }
  return deposit;
}

ThicknessGrid thickness_grid(const LabGeometry& geometry, const ParticleConstants& particles,
                             const ParticleState& state, const std::vector<std::size_t>& selection) {
  ThicknessGrid grid;
  const double half = geometry.crest_half_width();
  grid.cell = geometry.grid_cell;
  grid.x0 = -half;
  grid.y0 = 0.0;
  grid.nx = static_cast<int>(std::ceil(2.0 * half / grid.cell - 1e-9));
  grid.ny = static_cast<int>(std::ceil(geometry.flume.valley_length / grid.cell - 1e-9));
  std::vector<double> top(static_cast<std::size_t>(grid.nx) * grid.ny,
                          -std::numeric_limits<double>::infinity());
  auto cell_of = [&](double coordinate, double origin, int count) {
    return std::clamp(static_cast<int>(std::floor((coordinate - origin) / grid.cell)), 0, count - 1);
  };
  for (const std::size_t i : selection) {
    const Vec3& p = state.position[i];
    const double r = particles.radius[i];
    const int own_x = cell_of(p[0], grid.x0, grid.nx);
    const int own_y = cell_of(p[1], grid.y0, grid.ny);
    double& own = top[static_cast<std::size_t>(own_y) * grid.nx + own_x];
    own = std::max(own, p[2] + r);
    for (int iy = cell_of(p[1] - r, grid.y0, grid.ny); iy <= cell_of(p[1] + r, grid.y0, grid.ny); ++iy) {
      for (int ix = cell_of(p[0] - r, grid.x0, grid.nx); ix <= cell_of(p[0] + r, grid.x0, grid.nx); ++ix) {
        const double dx = grid.x_centre(ix) - p[0];
        const double dy = grid.y_centre(iy) - p[1];
        const double d2 = dx * dx + dy * dy;
        if (d2 > r * r) continue;
        double& cell_top = top[static_cast<std::size_t>(iy) * grid.nx + ix];
        cell_top = std::max(cell_top, p[2] + std::sqrt(r * r - d2));
      }
    }
  }
  grid.thickness.resize(top.size());
  for (int iy = 0; iy < grid.ny; ++iy) {
    for (int ix = 0; ix < grid.nx; ++ix) {
      const std::size_t k = static_cast<std::size_t>(iy) * grid.nx + ix;
      grid.thickness[k] =
          std::isinf(top[k]) ? kNaN : std::max(0.0, top[k] - geometry.surface_z(grid.x_centre(ix)));
    }
  }
  return grid;
}

Profile centreline_profile(const LabGeometry& geometry, const ParticleConstants& particles,
                           const ParticleState& state, const std::vector<std::size_t>& selection) {
  Profile profile;
  const double half = geometry.crest_half_width();
  const int samples = static_cast<int>(std::floor(2.0 * half / geometry.profile_step + 1e-9)) + 1;
  for (int k = 0; k < samples; ++k) {
    const double x = -half + k * geometry.profile_step;
    profile.x.push_back(x);
    profile.valley_z.push_back(geometry.surface_z(x));
    profile.surface_z.push_back(kNaN);
  }
  for (const std::size_t i : selection) {
    const Vec3& p = state.position[i];
    const double r = particles.radius[i];
    if (std::abs(p[1] - geometry.flume.chute_centre_y) > geometry.profile_half_width) continue;
    const int first = std::max(0, static_cast<int>(std::ceil((p[0] - r + half) / geometry.profile_step)));
    const int last =
        std::min(samples - 1, static_cast<int>(std::floor((p[0] + r + half) / geometry.profile_step)));
    for (int k = first; k <= last; ++k) {
      const double dx = profile.x[k] - p[0];
      if (dx * dx > r * r) continue;
      const double z = p[2] + std::sqrt(r * r - dx * dx);
      if (std::isnan(profile.surface_z[k]) || z > profile.surface_z[k]) profile.surface_z[k] = z;
    }
  }
  std::vector<int> with_deposit;
  for (int k = 0; k < samples; ++k) {
    if (!std::isnan(profile.surface_z[k])) with_deposit.push_back(k);
  }
  if (with_deposit.size() < 2) {
    profile.fit_intercept = profile.fit_slope = profile.fit_rms_residual = kNaN;
    return profile;
  }
  Eigen::MatrixXd design(with_deposit.size(), 2);
  Eigen::VectorXd heights(with_deposit.size());
  for (std::size_t row = 0; row < with_deposit.size(); ++row) {
    design(row, 0) = 1.0;
    design(row, 1) = profile.x[with_deposit[row]];
    heights(row) = profile.surface_z[with_deposit[row]];
  }
  const Eigen::Vector2d line = design.colPivHouseholderQr().solve(heights);
  profile.fit_intercept = line(0);
  profile.fit_slope = line(1);
  profile.fit_rms_residual =
      std::sqrt((design * line - heights).squaredNorm() / static_cast<double>(heights.size()));
  return profile;
}

double lacey_index(const LabGeometry& geometry, const ParticleConstants& particles,
                   const ParticleState& state, const std::vector<std::size_t>& selection) {
  struct Count {
    int coarse = 0;
    int total = 0;
  };
  std::map<std::array<long, 3>, Count> cells;
  for (const std::size_t i : selection) {
    std::array<long, 3> key{};
    for (int axis = 0; axis < 3; ++axis) {
      key[axis] = static_cast<long>(std::floor(state.position[i][axis] / geometry.lacey_cell));
    }
    Count& count = cells[key];
    ++count.total;
    if (2.0 * particles.radius[i] >= geometry.coarse_min_diameter) ++count.coarse;
  }
  int coarse = 0;
  int total = 0;
  int counted = 0;
  for (const auto& [key, count] : cells) {
    if (count.total < geometry.lacey_min_particles) continue;
    coarse += count.coarse;
    total += count.total;
    ++counted;
  }
  if (counted == 0) return kNaN;
  const double p = static_cast<double>(coarse) / total;
  if (p <= 0.0 || p >= 1.0) return kNaN;
  double variance = 0.0;
  for (const auto& [key, count] : cells) {
    if (count.total < geometry.lacey_min_particles) continue;
    const double share = static_cast<double>(count.coarse) / count.total;
    variance += (share - p) * (share - p);
  }
  variance /= counted;
  const double segregated = p * (1.0 - p);
  const double random = segregated / (static_cast<double>(total) / counted);
  return (segregated - variance) / (segregated - random);
}

RunMetrics compute_metrics(const RunInput& run) {
  const LabGeometry& g = run.geometry;
  const ParticleConstants& particles = run.particles;
  const ParticleState& state = run.final;
  if (state.position.size() != particles.radius.size() || state.velocity.size() != particles.radius.size() ||
      particles.density.size() != particles.radius.size()) {
    throw InputError(
        fmt::format("run '{}': radius {}, density {}, final positions {}, final velocities {}: expected "
                    "one entry a particle in each",
                    run.name, particles.radius.size(), particles.density.size(), state.position.size(),
                    state.velocity.size()));
  }
  RunMetrics result;
  result.name = run.name;
  result.metrics = metric_definitions();
  auto metric = [&](const char* id) -> Metric& {
    for (auto& m : result.metrics) {
      if (m.id == id) return m;
    }
    throw std::logic_error(std::string("metric '") + id + "' is not in metric_definitions()");
  };
  auto set = [&](const char* id, double value) { metric(id).value = value; };
  auto set_resolution = [&](const char* id, double resolution) { metric(id).resolution = resolution; };

  {  // Gradation curve (paper Fig. 1): cumulative mass passing, one point per distinct diameter.
    std::vector<std::size_t> order(particles.radius.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return particles.radius[a] < particles.radius[b] ||
             (particles.radius[a] == particles.radius[b] && a < b);
    });
    double total = 0.0;
    for (const std::size_t i : order) total += particle_mass(particles, i);
    double passing = 0.0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      passing += particle_mass(particles, order[k]);
      const bool last_of_size =
          k + 1 == order.size() || particles.radius[order[k + 1]] != particles.radius[order[k]];
      if (last_of_size)
        result.gradation_curve.push_back({2000.0 * particles.radius[order[k]], 100.0 * passing / total});
    }
  }
  const std::vector<std::size_t> deposit = select_deposit(g, particles, state);
  const double half = g.crest_half_width();
  double total_mass = 0.0;
  double slope_mass = 0.0;
  double beyond_mass = 0.0;
  for (std::size_t i = 0; i < particles.radius.size(); ++i) {
    const double m = particle_mass(particles, i);
    total_mass += m;
    if (state.position[i][0] < g.flume.outlet[0]) slope_mass += m;
    if (state.position[i][0] > half) beyond_mass += m;
  }
  double deposit_mass = 0.0;
  double end_wall_mass = 0.0;
  Vec3 moment{0.0, 0.0, 0.0};
  for (const std::size_t i : deposit) {
    const double m = particle_mass(particles, i);
    deposit_mass += m;
    const double y = state.position[i][1];
    if (y < g.end_wall_band || y > g.flume.valley_length - g.end_wall_band) end_wall_mass += m;
    for (int axis = 0; axis < 3; ++axis) moment[axis] += m * state.position[i][axis];
  }
  set("deposit_mass_share", total_mass > 0.0 ? deposit_mass / total_mass : kNaN);
  set("slope_mass_share", total_mass > 0.0 ? slope_mass / total_mass : kNaN);
  set("beyond_mass_share", total_mass > 0.0 ? beyond_mass / total_mass : kNaN);
  set("trench_mass_share",
      total_mass > slope_mass ? (total_mass - slope_mass - beyond_mass) / (total_mass - slope_mass) : kNaN);
  set("end_wall_mass_share", deposit_mass > 0.0 ? end_wall_mass / deposit_mass : kNaN);
  set("deposit_particle_count", static_cast<double>(deposit.size()));

  result.thickness = thickness_grid(g, particles, state, deposit);
  result.profile = centreline_profile(g, particles, state, deposit);
  result.outline = plan_outline(particles, state, deposit, g.outline_alpha_radius);

  const bool has_deposit = deposit_mass > 0.0;
  const double length = has_deposit ? result.outline.main_max_x - result.outline.main_min_x : kNaN;
  set("deposit_length_m", length);
  // A width clipped by an end wall is the valley's, not the deposit's: it is not given.
  const bool clipped = has_deposit && (result.outline.main_min_y < g.end_wall_band ||
                                       result.outline.main_max_y > g.flume.valley_length - g.end_wall_band);
  set("outline_at_end_wall", has_deposit ? (clipped ? 1.0 : 0.0) : kNaN);
  set("deposit_width_m",
      has_deposit && !clipped ? result.outline.main_max_y - result.outline.main_min_y : kNaN);
  set("plan_area_m2", has_deposit ? result.outline.area : kNaN);
  set("outline_irregularity", has_deposit && result.outline.convex_hull_area > 0.0
                                  ? 1.0 - result.outline.area / result.outline.convex_hull_area
                                  : kNaN);
  set("outline_roughness", has_deposit && result.outline.outer_perimeter > 0.0
                               ? 1.0 - result.outline.outer_hull_perimeter / result.outline.outer_perimeter
                               : kNaN);

  double max_thickness = kNaN;
  double reach = kNaN;
  for (int iy = 0; iy < result.thickness.ny; ++iy) {
    for (int ix = 0; ix < result.thickness.nx; ++ix) {
      const double t = result.thickness.at(ix, iy);
      if (std::isnan(t)) continue;
      if (std::isnan(max_thickness) || t > max_thickness) max_thickness = t;
      const double x = result.thickness.x_centre(ix);
      if (x > 0.0 && (std::isnan(reach) || g.surface_z(x) > reach)) reach = g.surface_z(x);
    }
  }
  set("max_thickness_m", max_thickness);
  set("opposite_bank_reach_m", reach);
  // The reach is the bank's height at a covered cell's centre: it moves in steps of one cell up the bank.
  set_resolution("opposite_bank_reach_m", g.grid_cell * g.bank_slope());

  const Vec3 centroid =
      has_deposit ? Vec3{moment[0] / deposit_mass, moment[1] / deposit_mass, moment[2] / deposit_mass}
                  : Vec3{kNaN, kNaN, kNaN};
  set("centroid_x_m", centroid[0]);
  set("centroid_y_m", centroid[1]);
  set("centroid_z_m", centroid[2]);
  set("outlet_distance_m", centroid[0] - g.flume.outlet[0]);

  // The stacking height of each side (paper Fig. 8) is the mean of the profile over that side, not its
  // highest point: one large sphere perched near a crest would set a maximum.
  double height_sum[2] = {0.0, 0.0};
  int height_count[2] = {0, 0};
  for (std::size_t k = 0; k < result.profile.x.size(); ++k) {
    const double z = result.profile.surface_z[k];
    if (std::isnan(z) || result.profile.x[k] == 0.0) continue;
    const int side = result.profile.x[k] < 0.0 ? 0 : 1;
    height_sum[side] += z;
    ++height_count[side];
  }
  set("inner_bank_height_m", height_count[0] > 0 ? height_sum[0] / height_count[0] : kNaN);
  set("outer_bank_height_m", height_count[1] > 0 ? height_sum[1] / height_count[1] : kNaN);
  set("profile_angle_deg", degrees(std::atan(result.profile.fit_slope)));
  set("profile_roughness_m", result.profile.fit_rms_residual);

  // Heim ratio: fall height over run-out (Heim 1932, "Bergsturz und Menschenleben").
  if (has_deposit) {
    std::size_t toe = deposit.front();
    for (const std::size_t i : deposit) {
      if (state.position[i][0] > state.position[toe][0]) toe = i;
    }
    const double h = g.release_z() - state.position[toe][2];
    const double l = state.position[toe][0] - g.release_x();
    set("heim_ratio_toe", h / l);
    set("apparent_friction_toe_deg", degrees(std::atan2(h, l)));
  }
  if (has_deposit && run.initial.position.size() == particles.radius.size()) {
    Vec3 release_moment{0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < particles.radius.size(); ++i) {
      const double m = particle_mass(particles, i);
      for (int axis = 0; axis < 3; ++axis) release_moment[axis] += m * run.initial.position[i][axis];
    }
    const double h = release_moment[2] / total_mass - centroid[2];
    const double l = centroid[0] - release_moment[0] / total_mass;
    set("heim_ratio_com", h / l);
    set("apparent_friction_com_deg", degrees(std::atan2(h, l)));
  }

  // Timing: the run's own events win over the frame history. The front is watched on every step, the
  // rest every rest_check_interval; the frames tell a time to within their spacing.
  const auto& history = run.history;
  double frame_spacing = 0.0;
  for (std::size_t k = 1; k < history.size(); ++k) {
    frame_spacing = std::max(frame_spacing, history[k].time - history[k - 1].time);
  }
  // A crossing timed from frames is read at the high-speed rate where those frames cover it.
  const std::vector<FrameSummary> frames = with_high_speed(run);
  if (const auto e = run.events.find("front_at_outlet"); e != run.events.end()) {
    set("time_enter_valley_s", e->second);
  } else {
    const FrameCrossing front = rising_crossing(frames, g.flume.outlet[0], &FrameSummary::front_x);
    set("time_enter_valley_s", front.time);
    set_resolution("time_enter_valley_s", front.spacing);
  }
  const FrameCrossing bulk = rising_crossing(frames, g.flume.outlet[0], &FrameSummary::half_mass_x);
  set("time_half_past_outlet_s", bulk.time);
  set_resolution("time_half_past_outlet_s", bulk.spacing);
  if (const auto e = run.events.find("accumulation_complete"); e != run.events.end()) {
    set("time_accumulation_complete_s", e->second);
    set_resolution("time_accumulation_complete_s", g.rest_check_interval);
  } else if (!history.empty()) {
    set_resolution("time_accumulation_complete_s", frame_spacing);
    std::size_t peak = 0;
    for (std::size_t k = 1; k < history.size(); ++k) {
      if (history[k].kinetic_energy > history[peak].kinetic_energy) peak = k;
    }
    if (history[peak].kinetic_energy > 0.0) {
      set("time_accumulation_complete_s",
          crossing_time(history, peak, g.rest_energy_share * history[peak].kinetic_energy,
                        &FrameSummary::kinetic_energy, false));
    }
  }
  if (!history.empty() && history.back().valley_mass > 0.0) {
    const double early_mass = g.early_mass_share * history.back().valley_mass;
    const auto early = std::find_if(history.begin(), history.end(),
                                    [&](const FrameSummary& f) { return f.valley_mass >= early_mass; });
    set("spread_width_early_m", early->valley_width);
    set("spread_width_final_m", history.back().valley_width);
    set("spread_ratio", early->valley_width > 0.0 ? history.back().valley_width / early->valley_width : kNaN);
    set("early_centre_offset_m", std::abs(early->valley_centroid_y - g.flume.chute_centre_y));
  }

  // Segregation.
  if (has_deposit) {
    double min_x = state.position[deposit.front()][0];
    double max_x = min_x;
    for (const std::size_t i : deposit) {
      min_x = std::min(min_x, state.position[i][0]);
      max_x = std::max(max_x, state.position[i][0]);
    }
    const double third = (max_x - min_x) / 3.0;
    const double front = mean_diameter_mm(
        particles, deposit, [&](std::size_t i) { return state.position[i][0] >= max_x - third; });
    const double back = mean_diameter_mm(
        particles, deposit, [&](std::size_t i) { return state.position[i][0] <= min_x + third; });
    set("mean_diameter_front_mm", front);
    set("mean_diameter_back_mm", back);
    set("front_back_diameter_ratio", front / back);

    const ThicknessGrid& grid = result.thickness;
    auto cell_index = [&](std::size_t i) {
      const int ix = std::clamp(static_cast<int>(std::floor((state.position[i][0] - grid.x0) / grid.cell)), 0,
                                grid.nx - 1);
      const int iy = std::clamp(static_cast<int>(std::floor((state.position[i][1] - grid.y0) / grid.cell)), 0,
                                grid.ny - 1);
      return static_cast<std::size_t>(iy) * grid.nx + ix;
    };
    auto height_above_surface = [&](std::size_t i) {
      return state.position[i][2] - g.surface_z(state.position[i][0]);
    };
    auto relative_height = [&](std::size_t i) {
      const double column = grid.thickness[cell_index(i)];
      return column > 0.0 ? height_above_surface(i) / column : kNaN;
    };
    const double surface =
        mean_diameter_mm(particles, deposit, [&](std::size_t i) { return relative_height(i) >= 2.0 / 3.0; });
    const double bottom =
        mean_diameter_mm(particles, deposit, [&](std::size_t i) { return relative_height(i) <= 1.0 / 3.0; });
    set("mean_diameter_surface_mm", surface);
    set("mean_diameter_bottom_mm", bottom);
    set("surface_bottom_diameter_ratio", surface / bottom);

    auto is_coarse = [&](std::size_t i) { return 2.0 * particles.radius[i] >= g.coarse_min_diameter; };
    auto is_fine = [&](std::size_t i) { return 2.0 * particles.radius[i] <= g.fine_max_diameter; };
    double coarse_mass = 0.0, coarse_x = 0.0, coarse_h = 0.0;
    double fine_mass = 0.0, fine_x = 0.0, fine_h = 0.0;
    double middle_mass = 0.0, middle_coarse = 0.0;
    std::vector<double> cell_fine(grid.thickness.size(), 0.0);
    std::vector<double> cell_total(grid.thickness.size(), 0.0);
    for (const std::size_t i : deposit) {
      const double m = particle_mass(particles, i);
      const double x = state.position[i][0];
      if (is_coarse(i)) {
        coarse_mass += m;
        coarse_x += m * x;
        coarse_h += m * height_above_surface(i);
      }
      if (is_fine(i)) {
        fine_mass += m;
        fine_x += m * x;
        fine_h += m * height_above_surface(i);
        cell_fine[cell_index(i)] += m;
      }
      cell_total[cell_index(i)] += m;
      if (x > min_x + third && x < max_x - third) {
        middle_mass += m;
        if (is_coarse(i)) middle_coarse += m;
      }
    }
    if (coarse_mass > 0.0 && fine_mass > 0.0) {
      set("coarse_fine_separation_x", (coarse_x / coarse_mass - fine_x / fine_mass) / length);
      set("coarse_fine_separation_z", (coarse_h / coarse_mass - fine_h / fine_mass) / max_thickness);
    }
    set("coarse_share_middle_third", middle_mass > 0.0 ? middle_coarse / middle_mass : kNaN);
    int fine_cells = 0;
    for (std::size_t k = 0; k < cell_total.size(); ++k) {
      if (cell_total[k] > 0.0 && cell_fine[k] > 0.5 * cell_total[k]) ++fine_cells;
    }
    set("fine_zone_area_m2", fine_cells * grid.cell * grid.cell);
    set_resolution("fine_zone_area_m2", grid.cell * grid.cell);
    set("lacey_index", lacey_index(g, particles, state, deposit));
  }
  return result;
}

}  // namespace debrislab::report
