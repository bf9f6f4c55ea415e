// Deposit metrics of one run, computed from plain data (definitions: report/README.md).
//
// Input: per-particle constants, the state at release and at the end of the run, a per-frame summary of the
// regular frames (front position, kinetic energy, extent of the debris in the valley) and the run's named
// events. Output: a table of metric descriptors (id, name, unit, one-line definition, value), each metric
// defined once in metric_definitions(), plus the fields the figures are drawn from: the thickness grid
// (contour map), the profile along the chute centre line and the plan outline.
//
// Conventions: "deposit" = particles at rest (speed below LabGeometry::rest_speed) whose centre lies over
// the valley (|x| <= crest half width, 0 <= y <= valley length). Masses are sphere masses 4/3 pi r^3 rho.
// Thickness is VERTICAL: height of the debris top above the valley surface (banks and ground) at a plan
// point. Elevations are measured above the valley bottom line (z = 0). Diameters are reported in mm.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "debrislab/report/lab_geometry.hpp"

namespace debrislab::report {

using Vec3 = std::array<double, 3>;
using Point2 = std::array<double, 2>;

/// Per-particle constants (index = particle id).
struct ParticleConstants {
  std::vector<double> radius;   ///< m
  std::vector<double> density;  ///< kg/m3
};

/// Positions and velocities of every particle at one time.
struct ParticleState {
  double time = 0.0;
  std::vector<Vec3> position;
  std::vector<Vec3> velocity;
};

/// What the metrics keep of one regular frame (computed by summarize_frame while frames are streamed).
struct FrameSummary {
  double time = 0.0;
  double front_x = 0.0;            ///< m, the flow front: x beyond which front_mass_share of the mass lies
  double half_mass_x = 0.0;        ///< m, the x beyond which half the mass lies (the bulk of the flow)
  double kinetic_energy = 0.0;     ///< J, translational, all particles
  double valley_mass = 0.0;        ///< kg, particles whose centre lies over the valley (moving or not)
  double valley_width = 0.0;       ///< m, span along Y between the 5% and 95% mass quantiles of those
  double valley_centroid_y = 0.0;  ///< m, their mass-weighted mean y
};

/// One run's data, as the metrics need it.
struct RunInput {
  std::string name;
  LabGeometry geometry;
  ParticleConstants particles;
  ParticleState initial;  ///< at release (may be empty: the centre-of-mass Heim ratio is then NaN)
  ParticleState final;    ///< end of the run
  std::vector<FrameSummary> history;  ///< regular frames, ascending time
  /// High-speed frames inside the windows of `crossing_windows` (the crossings the metrics time from frames),
  /// ascending time: they time those crossings at the high-speed rate (179 Hz in the lab) where they cover
  /// them. May be empty.
  std::vector<FrameSummary> high_speed;
  std::map<std::string, double> events;  ///< run-file events (front_at_outlet, accumulation_complete, ...)
  /// Particles the run deleted as they left the domain: left out of `particles` and every state above.
  std::size_t lost_count = 0;
  double lost_mass = 0.0;   ///< kg
  double total_mass = 0.0;  ///< kg, of every particle the run started with, the lost ones included
};

/// One metric: what it is, its unit, a one-line definition and its value (NaN when it cannot be computed).
struct Metric {
  std::string id;
  std::string name;
  std::string unit;
  std::string definition;
  double value = 0.0;
  /// The smallest difference the metric tells apart [its unit]: its own step (one cell of the thickness
  /// grid, the interval at which the run looked for an event); 0 when it has none. Two runs whose values
  /// differ by no more than this are too close to tell apart (claims.hpp).
  double resolution = 0.0;
};

/// Vertical deposit thickness on a regular plan grid over the valley. Cell (ix, iy) covers
/// [x0 + ix cell, x0 + (ix+1) cell) x [y0 + iy cell, ...); thickness NaN where no deposit particle reaches.
struct ThicknessGrid {
  double x0 = 0.0;
  double y0 = 0.0;
  double cell = 0.0;
  int nx = 0;
  int ny = 0;
  std::vector<double> thickness;  ///< m, row-major: index iy * nx + ix

  double at(int ix, int iy) const { return thickness[static_cast<std::size_t>(iy) * nx + ix]; }
  double x_centre(int ix) const { return x0 + (ix + 0.5) * cell; }
  double y_centre(int iy) const { return y0 + (iy + 0.5) * cell; }
};

/// Deposit surface along the chute centre line (side view, Fig. 8a) and its least-squares line.
struct Profile {
  std::vector<double> x;          ///< m, sample positions across the valley
  std::vector<double> surface_z;  ///< m, top of the deposit in the band around the centre line (NaN: none)
  std::vector<double> valley_z;   ///< m, valley surface under each sample
  double fit_intercept = 0.0;     ///< m, z = intercept + slope x over the samples with deposit
  double fit_slope = 0.0;
  double fit_rms_residual = 0.0;  ///< m
};

/// Plan outline of the deposit from a 2D alpha shape of its footprint.
struct PlanOutline {
  std::vector<std::vector<Point2>> loops;  ///< boundary polylines, each closed (last point joins the first)
  double area = 0.0;                       ///< m2, all components
  double convex_hull_area = 0.0;           ///< m2
  double outer_perimeter = 0.0;            ///< m, of outer_loop()
  double outer_hull_perimeter = 0.0;       ///< m, of the convex hull of outer_loop()
  double main_min_x = 0.0, main_max_x = 0.0, main_min_y = 0.0, main_max_y = 0.0;  ///< largest component

  /// The loop that encloses the largest area (the outer boundary of the largest component, whose extents
  /// are main_*): what a plan figure draws. Null when there is no outline.
  const std::vector<Point2>* outer_loop() const;
};

/// Everything computed for one run.
struct RunMetrics {
  std::string name;
  std::vector<Metric> metrics;
  ThicknessGrid thickness;
  Profile profile;
  PlanOutline outline;
  std::vector<Point2>
      gradation_curve;  ///< (diameter mm, % of the mass finer or equal), every particle, by diameter

  /// The value of metric `id`, NaN if absent.
  double value(const std::string& id) const;
};

/// The metric table with every descriptor (values NaN): the one place each metric is defined.
std::vector<Metric> metric_definitions();

/// Sphere mass of particle i (kg).
double particle_mass(const ParticleConstants& particles, std::size_t i);

/// Summary of one frame for the history (see FrameSummary).
FrameSummary summarize_frame(const LabGeometry& geometry, const ParticleConstants& particles,
                             const ParticleState& state);

/// A span of time [from, to] in seconds.
struct TimeWindow {
  double from = 0.0;
  double to = 0.0;
};

/// The intervals between two regular frames (run.history) in which the crossings that the metrics time from
/// frames happen: half the mass past the outlet, and the front when the run has no front_at_outlet event.
/// The reader summarizes the high-speed frames inside them into run.high_speed.
std::vector<TimeWindow> crossing_windows(const RunInput& run);

/// Indices of the deposit particles (at rest over the valley), ascending.
std::vector<std::size_t> select_deposit(const LabGeometry& geometry, const ParticleConstants& particles,
                                        const ParticleState& state);

/// Vertical thickness grid over the valley (cells of geometry.grid_cell) of the given particles: each sphere
/// raises the cells whose centre it covers in plan to its cap height there, and its own cell to its top.
ThicknessGrid thickness_grid(const LabGeometry& geometry, const ParticleConstants& particles,
                             const ParticleState& state, const std::vector<std::size_t>& selection);

/// Surface profile in the band |y - chute_centre_y| <= profile_half_width, with its least-squares line
/// (Eigen, over the samples that have deposit).
Profile centreline_profile(const LabGeometry& geometry, const ParticleConstants& particles,
                           const ParticleState& state, const std::vector<std::size_t>& selection);

/// Plan outline: regularized alpha shape (radius alpha_radius, on CGAL's Delaunay triangulation) of each
/// particle's centre and six points on its rim, so that the area approaches the area of the union of the
/// particles' plan discs.
PlanOutline plan_outline(const ParticleConstants& particles, const ParticleState& state,
                         const std::vector<std::size_t>& selection, double alpha_radius);

/// Lacey mixing index of the coarse class (diameter >= coarse_min_diameter) against the rest, on cubes of
/// edge lacey_cell aligned with the origin, over cubes holding at least lacey_min_particles particles:
/// M = (s0^2 - s^2) / (s0^2 - sr^2), s0^2 = p(1-p), sr^2 = p(1-p)/n (Lacey 1954, "Developments in the theory
/// of particle mixing", J. Appl. Chem. 4). 0: fully segregated, 1: random mixture. NaN if undefined.
double lacey_index(const LabGeometry& geometry, const ParticleConstants& particles,
                   const ParticleState& state, const std::vector<std::size_t>& selection);

/// Every metric of one run.
RunMetrics compute_metrics(const RunInput& run);

}  // namespace debrislab::report
