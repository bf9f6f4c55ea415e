#include "debrislab/render/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "debrislab/sim/flume.hpp"

namespace debrislab::render::synthetic {
namespace {

constexpr double pi = 3.14159265358979323846;

/// Uniform in [0, 1) from the top 53 bits (the same on every library, unlike std distributions).
class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  double log_uniform(double low, double high) { return low * std::pow(high / low, uniform()); }

 private:
  std::mt19937_64 engine_;
};

Point3 add(const Point3& a, const Point3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Point3 scale(const Point3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}

void add_quad(FacetSet& set, int group, const Point3& a, const Point3& b, const Point3& c, const Point3& d) {
  set.triangles.push_back({a, b, c});
  set.triangles.push_back({a, c, d});
  set.group.push_back(group);
  set.group.push_back(group);
}

/// The frame of the start-up zone: origin at the slope break on the centre line, `along` up the slope,
/// `across` = +Y, `normal` out of the surface.
struct SlopeFrame {
  Point3 origin, along, across, normal;
  Point3 at(double s, double w, double n) const {
    return add(origin, add(scale(along, s), add(scale(across, w), scale(normal, n))));
  }
};

SlopeFrame start_zone_frame(const FlumeGeometry& lab) {
  const double b = lab.start_angle_deg * pi / 180.0;
  return {lab.knee, {-std::cos(b), 0, std::sin(b)}, {0, 1, 0}, {std::sin(b), 0, std::cos(b)}};
}

/// A point on the chute centre line at path distance `s` down from the top, and the surface normal there.
std::pair<Point3, Point3> chute_point(const FlumeGeometry& lab, double s) {
  const double a = lab.slide_angle_deg * pi / 180.0;
  const double b = lab.start_angle_deg * pi / 180.0;
  if (s < lab.startup_length) {
    const Point3 top = lab.top;
    return {add(top, scale({std::cos(b), 0, -std::sin(b)}, s)), {std::sin(b), 0, std::cos(b)}};
  }
  const Point3 kink = lab.knee;
  const double t = s - lab.startup_length;
  if (t < lab.slide_length) {
    return {add(kink, scale({std::cos(a), 0, -std::sin(a)}, t)), {std::sin(a), 0, std::cos(a)}};
  }
  // Beyond the outlet: down the near bank (45 deg).
  const Point3 outlet = lab.outlet;
  const double u = std::min(t - lab.slide_length, lab.valley_depth * std::sqrt(2.0));
  const double h = 1.0 / std::sqrt(2.0);
  return {add(outlet, scale({h, 0, -h}, u)), {h, 0, h}};
}

}  // namespace

FlumeGeometry paper_flume() {
  return sim::flume_geometry(sim::LabScene{});
}

FacetSet lab_flume(const FlumeGeometry& lab, bool with_gate) {
  FacetSet set;
  set.group_names = {"landslide", "valley"};
  constexpr int landslide = 0;
  constexpr int valley = 1;
  const double d = lab.valley_depth;
  const double length = lab.valley_length;
  // Valley: banks, level ground on both sides, end walls.
  add_quad(set, valley, {0, 0, 0}, {0, length, 0}, {-d, length, d}, {-d, 0, d});
  add_quad(set, valley, {0, 0, 0}, {d, 0, d}, {d, length, d}, {0, length, 0});
  add_quad(set, valley, {d, 0, d}, {lab.ground_far_x, 0, d}, {lab.ground_far_x, length, d}, {d, length, d});
  add_quad(set, valley, {-d - 0.5, 0, d}, {-d, 0, d}, {-d, length, d}, {-d - 0.5, length, d});
  for (double y : {0.0, length}) {
    set.triangles.push_back({Point3{0, y, 0}, Point3{-d, y, d}, Point3{d, y, d}});
    set.group.push_back(valley);
  }
  // Sliding and start-up zones with their vertical side walls.
  const double half = lab.chute_width / 2.0;
  const double y0 = lab.chute_centre_y - half;
  const double y1 = lab.chute_centre_y + half;
  const Point3 outlet = lab.outlet;
  const Point3 kink = lab.knee;
  const Point3 top = lab.top;
  const Point3 rise = {0, 0, lab.side_wall_height};
  for (const auto& [lower, upper] : {std::pair{outlet, kink}, std::pair{kink, top}}) {
    const Point3 l0 = {lower[0], y0, lower[2]};
    const Point3 l1 = {lower[0], y1, lower[2]};
    const Point3 u0 = {upper[0], y0, upper[2]};
    const Point3 u1 = {upper[0], y1, upper[2]};
    add_quad(set, landslide, l0, l1, u1, u0);
    add_quad(set, landslide, l0, u0, add(u0, rise), add(l0, rise));
    add_quad(set, landslide, l1, add(l1, rise), add(u1, rise), u1);
  }
  // Bin: resting on the start-up zone against its upper end, gate on the downslope side.
  const SlopeFrame f = start_zone_frame(lab);
  const double s0 = lab.startup_length - lab.bin_length;
  const double s1 = lab.startup_length;
  const double w = lab.bin_width / 2.0;
  const double h = lab.bin_height;
  add_quad(set, landslide, f.at(s1, -w, 0), f.at(s1, w, 0), f.at(s1, w, h), f.at(s1, -w, h));  // back
  add_quad(set, landslide, f.at(s0, -w, 0), f.at(s1, -w, 0), f.at(s1, -w, h), f.at(s0, -w, h));
  add_quad(set, landslide, f.at(s0, w, 0), f.at(s0, w, h), f.at(s1, w, h), f.at(s1, w, 0));
  if (with_gate) {
    add_quad(set, landslide, f.at(s0, -w, 0), f.at(s0, -w, h), f.at(s0, w, h), f.at(s0, w, 0));
  }
  return set;
}

ParticleSet bin_fill(const FlumeGeometry& lab, int count, double min_diameter, double max_diameter,
                     std::uint64_t seed) {
  Sampler sampler(seed);
  const SlopeFrame f = start_zone_frame(lab);
  ParticleSet set;
  set.time = 0.0;
  const double spacing = max_diameter * 1.02;
  const int along = std::max(1, static_cast<int>(lab.bin_length / spacing));
  const int across = std::max(1, static_cast<int>(lab.bin_width / spacing));
  const double s0 = lab.startup_length - lab.bin_length;
  for (int k = 0; set.position.size() < static_cast<std::size_t>(count); ++k) {
    for (int j = 0; j < across && set.position.size() < static_cast<std::size_t>(count); ++j) {
      for (int i = 0; i < along && set.position.size() < static_cast<std::size_t>(count); ++i) {
        const double r = sampler.log_uniform(min_diameter, max_diameter) / 2.0;
        const double slack = spacing / 2.0 - r;
        const double s = s0 + (i + 0.5) * spacing + sampler.uniform(-slack, slack);
        const double w = -lab.bin_width / 2.0 + (j + 0.5) * spacing + sampler.uniform(-slack, slack);
        const double n = (k + 0.5) * spacing + sampler.uniform(-slack, slack);
        Point3 p = f.at(s, w, n);
        p[1] = lab.chute_centre_y + w;
        set.position.push_back(p);
        set.radius.push_back(r);
      }
    }
  }
  return set;
}

ParticleSet chute_flow(const FlumeGeometry& lab, int count, double tail, double front, double min_diameter,
                       double max_diameter, std::uint64_t seed, double time) {
  Sampler sampler(seed);
  ParticleSet set;
  set.time = time;
  const double half = lab.chute_width / 2.0;
  for (int i = 0; i < count; ++i) {
    const double s = sampler.uniform(tail, front);
    // Thicker near the kink, thinning towards the front and the tail.
    const double r = sampler.log_uniform(min_diameter, max_diameter) / 2.0;
    const double shape = std::sin(pi * (s - tail) / (front - tail));
    const double n = r + sampler.uniform() * (0.01 + 0.08 * shape);
    const double w = sampler.uniform(-half + r, half - r);
    const auto [centre, normal] = chute_point(lab, s);
    Point3 p = add(centre, scale(normal, n));
    p[1] = lab.chute_centre_y + w;
    set.position.push_back(p);
    set.radius.push_back(r);
  }
  return set;
}

ParticleSet valley_deposit(const FlumeGeometry& lab, int count, double min_diameter, double max_diameter,
                           std::uint64_t seed, double time) {
  Sampler sampler(seed);
  ParticleSet set;
  set.time = time;
  const double d = lab.valley_depth;
  const double centre_x = 0.05;
  const double half_x = 0.9 * d;
  const double half_y = 0.45;
  const double peak = 0.12;
  while (set.position.size() < static_cast<std::size_t>(count)) {
    const double x = sampler.uniform(-half_x, half_x) + centre_x;
    const double y = sampler.uniform(-half_y, half_y);
    const double q = std::pow((x - centre_x) / half_x, 2) + std::pow(y / half_y, 2);
    if (q >= 1.0 || std::abs(x) > d) continue;
    // Coarse grains towards the opposite bank (+x): the diameter's quantile follows x.
    const double bias =
        std::clamp(0.5 + (x - centre_x) / (2.0 * half_x) + sampler.uniform(-0.35, 0.35), 0.0, 1.0);
    const double r = min_diameter * std::pow(max_diameter / min_diameter, bias) / 2.0;
    const double thickness = peak * (1.0 - q);
    const double z = std::abs(x) + r * std::sqrt(2.0) + sampler.uniform() * thickness;
    set.position.push_back({x, lab.chute_centre_y + y, z});
    set.radius.push_back(r);
  }
  return set;
}

}  // namespace debrislab::render::synthetic
