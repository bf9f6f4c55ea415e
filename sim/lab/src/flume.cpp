#include "debrislab/sim/flume.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"

namespace debrislab::sim {
namespace {

constexpr int landslide_group = 0;
constexpr int valley_group = 1;

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

using Vec2 = Eigen::Vector2d;  // a point of the bin's cross-section: (s along the slope, h normal to the bed)

/// Height [m] of the bin-frame point (s, h) (any y).
double section_z(const BinFrame& bin, const Vec2& p) {
  return bin.origin.z() + p.x() * bin.along.z() + p.y() * bin.normal.z();
}

/// The bin column's cross-section [0, length] x [0, column_height] below the level z = lid_z, as a polygon
/// (counter-clockwise from the gate's lower corner).
std::vector<Vec2> fill_section(const BinFrame& bin, double lid_z) {
  const std::vector<Vec2> box = {Vec2(0.0, 0.0), Vec2(bin.length, 0.0), Vec2(bin.length, bin.column_height),
                                 Vec2(0.0, bin.column_height)};
  std::vector<Vec2> out;
  for (std::size_t k = 0; k < box.size(); ++k) {
    const Vec2& a = box[k];
    const Vec2& b = box[(k + 1) % box.size()];
    const double za = section_z(bin, a) - lid_z, zb = section_z(bin, b) - lid_z;
    if (za <= 0.0) out.push_back(a);
    if ((za < 0.0) != (zb < 0.0) && za != 0.0 && zb != 0.0) out.push_back(a + (b - a) * (za / (za - zb)));
  }
  return out;
}

double polygon_area(const std::vector<Vec2>& polygon) {
  double twice = 0.0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2& a = polygon[k];
    const Vec2& b = polygon[(k + 1) % polygon.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

/// The level of a packed fill's lid: the bin column below it holds the fill's solid volume at
/// packed_fraction. InputError when the whole column cannot.
double packed_lid_z(const BinFrame& bin, const LabScene& lab) {
  const double needed =
      lab.fill_fraction * lab.bin_height * lab.bin_length / lab.packed_fraction;  // per width
  double low = section_z(bin, Vec2(0.0, 0.0));
  double high = section_z(bin, Vec2(bin.length, bin.column_height));
  if (polygon_area(fill_section(bin, high)) < needed) {
    throw InputError(fmt::format(
        "{}: [lab.bin] packed_fraction = {}: the fill ({} of the bin's volume as solid) does not fit in the "
        "bin's column ({} m high) at that solid fraction: expected a packed_fraction of at least {:.3g}",
        lab.source_path, lab.packed_fraction, lab.fill_fraction, bin.column_height,
        lab.packed_fraction * needed / polygon_area(fill_section(bin, high))));
  }
  for (int k = 0; k < 200 && high - low > 1e-12; ++k) {
    const double mid = 0.5 * (low + high);
    (polygon_area(fill_section(bin, mid)) < needed ? low : high) = mid;
  }
  return high;
}

/// The lid's edges in the cross-section: the sides of fill_section() that close it from above (on the
/// column's top or on the level), each from the gate's side to the back's.
std::vector<std::pair<Vec2, Vec2>> lid_edges(const BinFrame& bin) {
  const std::vector<Vec2> section = fill_section(bin, bin.lid_z);
  std::vector<std::pair<Vec2, Vec2>> edges;
  constexpr double eps = 1e-12;
  for (std::size_t k = 0; k < section.size(); ++k) {
    const Vec2& a = section[k];
    const Vec2& b = section[(k + 1) % section.size()];
    const bool bed = std::abs(a.y()) < eps && std::abs(b.y()) < eps;
    const bool gate = std::abs(a.x()) < eps && std::abs(b.x()) < eps;
    const bool back = std::abs(a.x() - bin.length) < eps && std::abs(b.x() - bin.length) < eps;
    if (bed || gate || back || (a - b).norm() < eps) continue;
    edges.emplace_back(a.x() < b.x() ? a : b, a.x() < b.x() ? b : a);
  }
  return edges;
}

}  // namespace

bool below_packed_lid(const BinFrame& bin, const Vec3& local, double margin) {
  return !std::isfinite(bin.lid_z) || section_z(bin, Vec2(local.x(), local.z())) <= bin.lid_z - margin;
}

namespace {

/// The flume's key points and directions, computed once so that every wall uses the same vertex bits.
struct FlumeFrame {
  double depth = 0.0;
  double crest = 0.0;  ///< crest_half_width
  Vec3 slide_up, slide_normal, start_up, start_normal;
  Vec3 outlet_xz, knee_xz;  ///< y = 0; points along the chute get their y set separately
  double chute_low_y = 0.0, chute_high_y = 0.0, bin_low_y = 0.0, bin_high_y = 0.0;
  double gate_s = 0.0;  ///< start-up coordinate of the gate (the bin's downslope side)
  BinFrame bin;

  explicit FlumeFrame(const LabScene& lab) {
    if (lab.bin_length > lab.startup_length || lab.bin_width > lab.chute_width) {
      throw InputError(
          fmt::format("{}: bin_length {} m and bin_width {} m: expected the bin to fit on the "
                      "start-up zone ({} m long, {} m wide)",
                      lab.source_path, lab.bin_length, lab.bin_width, lab.startup_length, lab.chute_width));
    }
    depth = lab.valley_depth;
    crest = crest_half_width(lab);
    const double slide = radians(lab.slide_angle_deg);
    const double start = radians(lab.start_angle_deg);
    slide_up = Vec3(-std::cos(slide), 0.0, std::sin(slide));
    slide_normal = Vec3(std::sin(slide), 0.0, std::cos(slide));
    start_up = Vec3(-std::cos(start), 0.0, std::sin(start));
    start_normal = Vec3(std::sin(start), 0.0, std::cos(start));
    outlet_xz = Vec3(-crest, 0.0, depth);
    knee_xz = outlet_xz + lab.slide_length * slide_up;
    const double centre = 0.5 * lab.valley_length;
    chute_low_y = centre - 0.5 * lab.chute_width;
    chute_high_y = centre + 0.5 * lab.chute_width;
    bin_low_y = centre - 0.5 * lab.bin_width;
    bin_high_y = centre + 0.5 * lab.bin_width;
    gate_s = lab.startup_length - lab.bin_length;

    bin.origin = startup_point(gate_s, bin_low_y, 0.0);
    bin.along = start_up;
    bin.across = Vec3::UnitY();
    bin.normal = start_normal;
    bin.length = lab.bin_length;
    bin.width = lab.bin_width;
    bin.height = lab.bin_height;
    bin.column_height =
        std::max(lab.bin_height, lab.fill_fraction * lab.bin_height / placement_solid_fraction);
    if (lab.fill == BinFill::packed) bin.lid_z = packed_lid_z(bin, lab);
  }

  static Vec3 at_y(Vec3 point, double y) {
    point.y() = y;
    return point;
  }
  /// A point `s` up the start-up zone from the knee, `h` off its bed, at `y`.
  Vec3 startup_point(double s, double y, double h) const {
    return at_y(knee_xz + s * start_up + h * start_normal, y);
  }
};

/// Adds a triangle wound so that its normal points to `inward` (the debris side).
void add_triangle(WallSpec& wall, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& inward) {
  if ((b - a).cross(c - a).dot(inward) >= 0.0) {
    wall.triangles.push_back({a, b, c});
  } else {
    wall.triangles.push_back({a, c, b});
  }
}

/// Adds the planar quad p0 p1 p2 p3 (in order round its edge) as two triangles facing `inward`.
void add_quad(WallSpec& wall, const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3,
              const Vec3& inward) {
  add_triangle(wall, p0, p1, p2, inward);
  add_triangle(wall, p0, p2, p3, inward);
}

/// `ys` (ascending) with each value once: a bin as wide as the chute shares the chute's side planes, and a
/// repeated y would split a strip into a piece of zero area.
std::vector<double> distinct(std::vector<double> ys) {
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  return ys;
}

/// A strip between two lines running along Y, split at every y in `ys` so neighbours share vertices.
template <class PointAt>
WallSpec strip(const std::string& name, int group, const std::vector<double>& ys, PointAt point_at,
               const Vec3& inward) {
  WallSpec wall;
  wall.name = name;
  wall.facet_group = group;
  for (std::size_t i = 0; i + 1 < ys.size(); ++i) {
    add_quad(wall, point_at(0, ys[i]), point_at(1, ys[i]), point_at(1, ys[i + 1]), point_at(0, ys[i + 1]),
             inward);
  }
  return wall;
}

}  // namespace

BinFrame bin_frame(const LabScene& lab) {
  return FlumeFrame(lab).bin;
}

Scene build_flume(const LabScene& lab) {
  const FlumeFrame f(lab);
  Scene scene;
  scene.source_path = lab.source_path;
  scene.source_text = lab.source_text;
  scene.particle_groups = {"debris"};
  scene.facet_groups = {"landslide", "valley"};
  scene.contacts = lab_contact_rules(lab);
  scene.time_step = lab.time_step;
  scene.safety_factor = lab.safety_factor;
  scene.neighbor_skin = lab.neighbor_skin;
  scene.duration = lab.duration;
  scene.output_interval = lab.output_interval;
  scene.high_speed = lab.high_speed;
  scene.seed = lab.seed;

  const double length = lab.valley_length;
  // The valley and ground are split at every y where the chute has a vertex, so the outlet edge has no
  // T-junctions.
  const std::vector<double> valley_ys =
      distinct({0.0, f.chute_low_y, f.bin_low_y, f.bin_high_y, f.chute_high_y, length});
  const std::vector<double> chute_ys = distinct({f.chute_low_y, f.bin_low_y, f.bin_high_y, f.chute_high_y});
  const Vec3 bottom(0.0, 0.0, 0.0);
  const Vec3 near_crest(-f.crest, 0.0, f.depth);
  const Vec3 far_crest(f.crest, 0.0, f.depth);
  const double bank = radians(lab.bank_angle_deg);

  // Valley: both banks, the end walls closing the trench's cross-section, the level ground.
  const auto line = [](const Vec3& first, const Vec3& second) {
    return [first, second](int which, double y) { return FlumeFrame::at_y(which == 0 ? first : second, y); };
  };
  scene.walls.push_back(strip("valley_near_bank", valley_group, valley_ys, line(bottom, near_crest),
                              Vec3(std::sin(bank), 0.0, std::cos(bank))));
  scene.walls.push_back(strip("valley_far_bank", valley_group, valley_ys, line(bottom, far_crest),
                              Vec3(-std::sin(bank), 0.0, std::cos(bank))));
  for (const double y : {0.0, length}) {
    WallSpec wall;
    wall.name = y == 0.0 ? "valley_end_y0" : "valley_end_y1";
    wall.facet_group = valley_group;
    add_triangle(wall, FlumeFrame::at_y(near_crest, y), FlumeFrame::at_y(bottom, y),
                 FlumeFrame::at_y(far_crest, y), Vec3(0.0, y == 0.0 ? 1.0 : -1.0, 0.0));
    scene.walls.push_back(wall);
  }
  scene.walls.push_back(strip("ground_far", valley_group, valley_ys,
                              line(far_crest, Vec3(lab.ground_far_x, 0.0, f.depth)), Vec3::UnitZ()));
  scene.walls.push_back(strip("ground_near", valley_group, valley_ys,
                              line(Vec3(lab.ground_near_x, 0.0, f.depth), near_crest), Vec3::UnitZ()));

  // A fence round the ground, so that debris that overshoots the trench or leaves it along the valley stays
  // on the floor of the lab and is counted, never lost: along the valley's ends (above the end walls and the
  // ground on both sides) and across the far and near ends of the ground. Where the chute passes over the
  // near end, that end stops 1 mm under the chute's bed; beside the chute it is as high as the rest (a
  // sphere thrown back out of the heap at the chute's foot cleared a fence cut to the bed's height there,
  // full-scale group 6).
  {
    WallSpec wall;
    wall.name = "boundary_fence";
    wall.facet_group = valley_group;
    const double top = f.depth + lab.ground_fence_height;
    const auto bed_z = [&](double x) {
      const Vec3 top_of_chute = f.startup_point(lab.startup_length, 0.0, 0.0);
      if (x >= f.knee_xz.x())
        return f.outlet_xz.z() + (f.outlet_xz.x() - x) * std::tan(radians(lab.slide_angle_deg));
      if (x >= top_of_chute.x())
        return f.knee_xz.z() + (f.knee_xz.x() - x) * std::tan(radians(lab.start_angle_deg));
      return std::numeric_limits<double>::infinity();
    };
    const double near_top = std::min(top, bed_z(lab.ground_near_x) - 0.001);
    const std::vector<double> xs = {lab.ground_near_x, -f.crest, f.crest, lab.ground_far_x};
    for (const double y : {0.0, length}) {
      const Vec3 inward(0.0, y == 0.0 ? 1.0 : -1.0, 0.0);
      for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
        add_quad(wall, Vec3(xs[i], y, f.depth), Vec3(xs[i + 1], y, f.depth), Vec3(xs[i + 1], y, top),
                 Vec3(xs[i], y, top), inward);
      }
    }
    const double far_x = lab.ground_far_x;
    add_quad(wall, Vec3(far_x, 0.0, f.depth), Vec3(far_x, length, f.depth), Vec3(far_x, length, top),
             Vec3(far_x, 0.0, top), -Vec3::UnitX());
    const double near_x = lab.ground_near_x;
    for (std::size_t i = 0; i + 1 < valley_ys.size(); ++i) {
      const double y0 = valley_ys[i], y1 = valley_ys[i + 1];
      const bool under_chute = y0 >= f.chute_low_y && y1 <= f.chute_high_y;
      const double z = under_chute ? near_top : top;
      add_quad(wall, Vec3(near_x, y0, f.depth), Vec3(near_x, y1, f.depth), Vec3(near_x, y1, z),
               Vec3(near_x, y0, z), Vec3::UnitX());
    }
    scene.walls.push_back(wall);
  }

  // Chute: the sliding zone from the outlet up to the knee, the start-up zone split where the bin stands.
  scene.walls.push_back(
      strip("sliding_zone", landslide_group, chute_ys, line(f.outlet_xz, f.knee_xz), f.slide_normal));
  {
    WallSpec wall;
    wall.name = "startup_zone";
    wall.facet_group = landslide_group;
    const std::vector<double> rows = {0.0, f.gate_s, lab.startup_length};
    for (std::size_t r = 0; r + 1 < rows.size(); ++r) {
      for (std::size_t i = 0; i + 1 < chute_ys.size(); ++i) {
        const Vec3 p0 =
            r == 0 ? FlumeFrame::at_y(f.knee_xz, chute_ys[i]) : f.startup_point(rows[r], chute_ys[i], 0);
        const Vec3 p3 = r == 0 ? FlumeFrame::at_y(f.knee_xz, chute_ys[i + 1])
                               : f.startup_point(rows[r], chute_ys[i + 1], 0);
        add_quad(wall, p0, f.startup_point(rows[r + 1], chute_ys[i], 0.0),
                 f.startup_point(rows[r + 1], chute_ys[i + 1], 0.0), p3, f.start_normal);
      }
    }
    scene.walls.push_back(wall);
  }

  // Side walls along both chute edges, side_wall_height normal to the bed; above the knee the two offsets
  // meet at their mitre point m with m . n_slide = m . n_start = height.
  const double wall_height = lab.side_wall_height;
  const Vec3 mitre =
      wall_height * (f.slide_normal + f.start_normal) / (1.0 + f.slide_normal.dot(f.start_normal));
  for (const double y : {f.chute_low_y, f.chute_high_y}) {
    WallSpec wall;
    wall.name = y == f.chute_low_y ? "side_wall_low_y" : "side_wall_high_y";
    wall.facet_group = landslide_group;
    const Vec3 inward(0.0, y == f.chute_low_y ? 1.0 : -1.0, 0.0);
    const Vec3 outlet = FlumeFrame::at_y(f.outlet_xz, y);
    const Vec3 knee = FlumeFrame::at_y(f.knee_xz, y);
    const Vec3 top = f.startup_point(lab.startup_length, y, 0.0);
    const Vec3 outlet_top = outlet + wall_height * f.slide_normal;
    const Vec3 knee_top = knee + mitre;
    const Vec3 top_top = f.startup_point(lab.startup_length, y, wall_height);
    add_quad(wall, outlet, knee, knee_top, outlet_top, inward);
    add_quad(wall, knee, top, top_top, knee_top, inward);
    scene.walls.push_back(wall);
  }

  // Bin: back wall at the upper end of the start-up zone, two sides, the gate downslope (removed at t = 0).
  const double column = f.bin.column_height;
  const auto bin_point = [&](double s, double y, double h) { return f.startup_point(s, y, h); };
  const double back_s = lab.startup_length;
  const auto bin_wall = [&](const std::string& name, double s0, double y0, double s1, double y1,
                            const Vec3& inward) {
    WallSpec wall;
    wall.name = name;
    wall.facet_group = landslide_group;
    add_quad(wall, bin_point(s0, y0, 0.0), bin_point(s1, y1, 0.0), bin_point(s1, y1, column),
             bin_point(s0, y0, column), inward);
    return wall;
  };
  scene.walls.push_back(bin_wall("bin_back", back_s, f.bin_low_y, back_s, f.bin_high_y, -f.start_up));
  scene.walls.push_back(
      bin_wall("bin_side_low_y", f.gate_s, f.bin_low_y, back_s, f.bin_low_y, Vec3::UnitY()));
  scene.walls.push_back(
      bin_wall("bin_side_high_y", f.gate_s, f.bin_high_y, back_s, f.bin_high_y, -Vec3::UnitY()));
  WallSpec gate = bin_wall("bin_gate", f.gate_s, f.bin_low_y, f.gate_s, f.bin_high_y, f.start_up);
  if (lab.gate_lift_speed > 0.0) {
    // Lifted in its own plane until its lower edge clears the top of the fill column, then gone.
    gate.motion.velocity = lab.gate_lift_speed * f.start_normal;
    gate.motion.start = 0.0;
    gate.motion.end = column / lab.gate_lift_speed;
    gate.removal_time = gate.motion.end;
  } else {
    gate.removal_time = 0.0;
  }
  scene.walls.push_back(gate);
  if (std::isfinite(f.bin.lid_z)) {
    // The packed fill's lid, removed with the gate at t = 0 (and kept while the fill settles).
    WallSpec lid;
    lid.name = "bin_lid";
    lid.facet_group = landslide_group;
    const Vec3 down(0.0, 0.0, -1.0);
    for (const auto& [a, b] : lid_edges(f.bin)) {
      const Vec3 inward =
          std::abs(a.y() - column) < 1e-12 && std::abs(b.y() - column) < 1e-12 ? -f.start_normal : down;
      add_quad(lid, bin_point(f.gate_s + a.x(), f.bin_low_y, a.y()),
               bin_point(f.gate_s + b.x(), f.bin_low_y, b.y()),
               bin_point(f.gate_s + b.x(), f.bin_high_y, b.y()),
               bin_point(f.gate_s + a.x(), f.bin_high_y, a.y()), inward);
    }
    lid.removal_time = 0.0;
    scene.walls.push_back(lid);
  }

  const double top_z = f.startup_point(lab.startup_length, 0.0, 0.0).z();
  scene.domain.lower =
      Vec3(std::min(lab.ground_near_x, f.startup_point(lab.startup_length, 0, 0).x()) - 1.0, -1.0, -1.0);
  scene.domain.upper = Vec3(lab.ground_far_x + 1.0, length + 1.0,
                            std::max(top_z + column, f.depth + lab.ground_fence_height) + 1.0);

  // The laboratory floor, at the ground's level under the chute and the bin (outside the fence), across the
  // domain's whole width: a sphere thrown over a side wall lands on it instead of falling out of the domain.
  // Last of the walls, so that the facets before it keep their indices (and runs that never reach it their
  // bits).
  {
    WallSpec floor;
    floor.name = "boundary_floor";
    floor.facet_group = valley_group;
    const double x0 = scene.domain.lower.x(), x1 = lab.ground_near_x;
    const double y0 = scene.domain.lower.y(), y1 = scene.domain.upper.y();
    add_quad(floor, Vec3(x0, y0, f.depth), Vec3(x1, y0, f.depth), Vec3(x1, y1, f.depth),
             Vec3(x0, y1, f.depth), Vec3::UnitZ());
    scene.walls.push_back(floor);
  }
  scene.domain.lost = lab.lost;
  return scene;
}

namespace {

/// The run file's geometry of the flume `f` builds, with its very bits.
FlumeGeometry geometry_of(const FlumeFrame& f, const LabScene& lab) {
  FlumeGeometry g;
  g.valley_depth = lab.valley_depth;
  g.bank_angle_deg = lab.bank_angle_deg;
  g.valley_length = lab.valley_length;
  g.crest_half_width = f.crest;
  g.ground_far_x = lab.ground_far_x;
  g.ground_near_x = lab.ground_near_x;
  g.chute_width = lab.chute_width;
  g.chute_centre_y = 0.5 * lab.valley_length;
  g.slide_angle_deg = lab.slide_angle_deg;
  g.slide_length = lab.slide_length;
  g.start_angle_deg = lab.start_angle_deg;
  g.startup_length = lab.startup_length;
  g.side_wall_height = lab.side_wall_height;
  const auto on_axis = [&](const Vec3& p) { return FlumeGeometry::Point{p.x(), g.chute_centre_y, p.z()}; };
  g.outlet = on_axis(f.outlet_xz);
  g.knee = on_axis(f.knee_xz);
  g.top = on_axis(f.startup_point(lab.startup_length, 0.0, 0.0));
  g.bin_length = lab.bin_length;
  g.bin_width = lab.bin_width;
  g.bin_height = lab.bin_height;
  g.bin_column_height = f.bin.column_height;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 point = f.bin.origin + ((corner & 1) ? lab.bin_length : 0.0) * f.bin.along +
                       ((corner & 2) ? lab.bin_width : 0.0) * f.bin.across +
                       ((corner & 4) ? lab.bin_height : 0.0) * f.bin.normal;
    g.bin_corner[corner] = {point.x(), point.y(), point.z()};
  }
  return g;
}

}  // namespace

FlumeGeometry flume_geometry(const LabScene& lab) {
  return geometry_of(FlumeFrame(lab), lab);
}

std::map<std::string, double> flume_parameters(const LabScene& lab) {
  const FlumeFrame f(lab);
  const FlumeGeometry g = geometry_of(f, lab);
  std::map<std::string, double> p = g.parameters();
  p["release_top_z"] = g.top[2];
  p["gate_lift_speed"] = lab.gate_lift_speed;
  p["bin_volume"] = lab.bin_length * lab.bin_width * lab.bin_height;
  // 0 for a poured fill; a packed one's solid fraction under its lid, and the lid's level.
  p["bin_packed_fraction"] = lab.fill == BinFill::packed ? lab.packed_fraction : 0.0;
  if (std::isfinite(f.bin.lid_z)) p["bin_lid_z"] = f.bin.lid_z;
  return p;
}

std::vector<ParticleSpec> place_in_bin(const LabScene& lab, const std::vector<double>& diameters,
                                       std::uint64_t seed) {
  const BinFrame bin = bin_frame(lab);
  if (diameters.empty()) return {};
  std::vector<std::size_t> order(diameters.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return diameters[a] > diameters[b]; });
  const double smallest_radius = 0.5 * diameters[order.back()];
  const double largest_radius = 0.5 * diameters[order.front()];
  const double gap = fill_clearance * smallest_radius;  // clearance to walls and between spheres

  double solid = 0.0;
  for (const double d : diameters) solid += std::numbers::pi / 6.0 * d * d * d;
  // A packed fill spreads over the column below its lid; a poured one over the height it needs.
  const double fill_height =
      std::isfinite(bin.lid_z)
          ? bin.column_height
          : std::min(bin.column_height,
                     std::max(2.0 * largest_radius + 2.0 * gap,
                              solid / (placement_solid_fraction * bin.length * bin.width)));
  if (2.0 * (largest_radius + gap) > std::min({bin.length, bin.width, fill_height})) {
    throw RunError(
        fmt::format("{}: a sphere of {} m diameter does not fit in the bin's column ({} x {} x {} m)",
                    lab.source_path, 2.0 * largest_radius, bin.length, bin.width, fill_height));
  }

  // Cell grid in the bin frame; a sphere is listed in every cell its bounding box touches.
  const Vec3 extent(bin.length, bin.width, fill_height);
  const double cell = std::max(2.0 * smallest_radius, std::cbrt(extent.prod() / 4.0e6));
  const Eigen::Vector3i cells = (extent / cell).array().ceil().cast<int>().max(1);
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(cells.prod()));
  const auto cell_range = [&](const Vec3& centre, double radius, Eigen::Vector3i& low,
                              Eigen::Vector3i& high) {
    for (int k = 0; k < 3; ++k) {
      low[k] = std::clamp(static_cast<int>(std::floor((centre[k] - radius) / cell)), 0, cells[k] - 1);
      high[k] = std::clamp(static_cast<int>(std::floor((centre[k] + radius) / cell)), 0, cells[k] - 1);
    }
  };
  const auto cell_index = [&](int i, int j, int k) {
    return static_cast<std::size_t>((k * cells[1] + j) * cells[0] + i);
  };

  std::mt19937_64 generator(seed);
  const auto uniform = [&]() { return static_cast<double>(generator() >> 11) * 0x1.0p-53; };
  constexpr int attempts_per_sphere = 20000;
  std::vector<Vec3> local(diameters.size());
  std::vector<double> radius(diameters.size());
  for (const std::size_t index : order) {
    const double r = 0.5 * diameters[index];
    const double margin = r + gap;
    bool placed = false;
    for (int attempt = 0; attempt < attempts_per_sphere && !placed; ++attempt) {
      const Vec3 candidate(margin + uniform() * (extent.x() - 2.0 * margin),
                           margin + uniform() * (extent.y() - 2.0 * margin),
                           margin + uniform() * (extent.z() - 2.0 * margin));
      if (!below_packed_lid(bin, candidate, margin)) continue;
      Eigen::Vector3i low, high;
      cell_range(candidate, r, low, high);
      bool free = true;
      for (int k = low.z(); k <= high.z() && free; ++k) {
        for (int j = low.y(); j <= high.y() && free; ++j) {
          for (int i = low.x(); i <= high.x() && free; ++i) {
            for (const int other : grid[cell_index(i, j, k)]) {
              const auto o = static_cast<std::size_t>(other);
              const double reach = r + radius[o] + gap;
              if ((candidate - local[o]).squaredNorm() < reach * reach) {
                free = false;
                break;
              }
            }
          }
        }
      }
      if (!free) continue;
      local[index] = candidate;
      radius[index] = r;
      cell_range(candidate, r, low, high);
      for (int k = low.z(); k <= high.z(); ++k)
        for (int j = low.y(); j <= high.y(); ++j)
          for (int i = low.x(); i <= high.x(); ++i)
            grid[cell_index(i, j, k)].push_back(static_cast<int>(index));
      placed = true;
    }
    if (!placed) {
      throw RunError(
          fmt::format("{}: no free place for a sphere of {} m diameter in the bin's column after {} "
                      "attempts ({} spheres, {} m^3 solid in {} x {} x {} m)",
                      lab.source_path, 2.0 * r, attempts_per_sphere, diameters.size(), solid, bin.length,
                      bin.width, fill_height));
    }
  }

  std::vector<ParticleSpec> particles(diameters.size());
  for (std::size_t i = 0; i < diameters.size(); ++i) {
    ParticleSpec& particle = particles[i];
    particle.position =
        bin.origin + local[i].x() * bin.along + local[i].y() * bin.across + local[i].z() * bin.normal;
    particle.radius = radius[i];
    particle.density = lab.density;
    particle.group = 0;
  }
  return particles;
}

double packed_start_factor(const LabScene& lab) {
  return lab.fill == BinFill::packed ? std::cbrt(placement_solid_fraction / lab.packed_fraction) : 1.0;
}

std::vector<ParticleSpec> fill_bin(const LabScene& lab, const GradationCurve& curve, std::uint64_t seed) {
  const double solid = lab.fill_fraction * lab.bin_length * lab.bin_width * lab.bin_height;
  std::vector<double> diameters = sample_diameters(curve, solid, lab.scale, seed);
  // A packed fill is placed at the smaller diameters that fill the lidded bin at placement_solid_fraction;
  // the spheres keep their own radii (the lab run grows them into place before it settles the fill).
  const double factor = packed_start_factor(lab);
  for (double& d : diameters) d *= factor;
  std::vector<ParticleSpec> particles = place_in_bin(lab, diameters, seed + 1);
  for (ParticleSpec& particle : particles) {
    particle.radius /= factor;
    particle.size_class = size_class(curve, 2.0 * particle.radius, lab.scale);
  }
  return particles;
}

}  // namespace debrislab::sim
