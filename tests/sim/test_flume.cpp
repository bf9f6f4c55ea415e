// The lab flume's walls (docs/design.md "The lab scene", paper section 2.2), the bin fill's placement, and a
// short settling run in the closed bin.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <tuple>

#include "debrislab/sim/engine.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/gradation.hpp"
#include "debrislab/sim/lab.hpp"

using namespace debrislab;
using namespace debrislab::sim;

namespace {

double radians(double degrees) {
  return degrees * std::numbers::pi / 180.0;
}

LabScene paper_lab(Gradation gradation = Gradation::even) {
  LabScene lab;
  lab.gradation = gradation;
  lab.friction = paper_friction(gradation);
  lab.rolling_friction = calibrated_rolling_friction(gradation);
  return lab;
}

const WallSpec& wall_named(const Scene& scene, const std::string& name) {
  const auto found = std::find_if(scene.walls.begin(), scene.walls.end(),
                                  [&](const WallSpec& wall) { return wall.name == name; });
  REQUIRE(found != scene.walls.end());
  return *found;
}

Vec3 unit_normal(const Triangle& t) {
  return (t.b - t.a).cross(t.c - t.a).normalized();
}

std::vector<Vec3> vertices(const WallSpec& wall) {
  std::vector<Vec3> result;
  for (const Triangle& t : wall.triangles) {
    result.push_back(t.a);
    result.push_back(t.b);
    result.push_back(t.c);
  }
  return result;
}

/// Bit-exact vertex set, for the shared-edge checks.
std::set<std::tuple<double, double, double>> vertex_set(const WallSpec& wall) {
  std::set<std::tuple<double, double, double>> result;
  for (const Vec3& v : vertices(wall)) result.insert({v.x(), v.y(), v.z()});
  return result;
}

bool has_vertex(const std::set<std::tuple<double, double, double>>& set, const Vec3& v) {
  return set.count({v.x(), v.y(), v.z()}) == 1;
}

/// A point in the bin frame: (along, across, normal) from the frame's origin.
Vec3 to_bin(const BinFrame& bin, const Vec3& point) {
  const Vec3 d = point - bin.origin;
  return Vec3(d.dot(bin.along), d.dot(bin.across), d.dot(bin.normal));
}

}  // namespace

TEST_CASE("every flume facet faces the debris side", "[flume]") {
  const LabScene lab = paper_lab();
  const Scene scene = build_flume(lab);
  const double bank = radians(45.0), slide = radians(40.0), start = radians(60.0);
  const Vec3 start_up(-std::cos(start), 0.0, std::sin(start));
  const std::vector<std::tuple<std::string, int, Vec3>> expected = {
      {"valley_near_bank", 1, Vec3(std::sin(bank), 0.0, std::cos(bank))},
      {"valley_far_bank", 1, Vec3(-std::sin(bank), 0.0, std::cos(bank))},
      {"valley_end_y0", 1, Vec3::UnitY()},
      {"valley_end_y1", 1, -Vec3::UnitY()},
      {"ground_far", 1, Vec3::UnitZ()},
      {"ground_near", 1, Vec3::UnitZ()},
      {"sliding_zone", 0, Vec3(std::sin(slide), 0.0, std::cos(slide))},
      {"startup_zone", 0, Vec3(std::sin(start), 0.0, std::cos(start))},
      {"side_wall_low_y", 0, Vec3::UnitY()},
      {"side_wall_high_y", 0, -Vec3::UnitY()},
      {"bin_back", 0, -start_up},
      {"bin_side_low_y", 0, Vec3::UnitY()},
      {"bin_side_high_y", 0, -Vec3::UnitY()},
      {"bin_gate", 0, start_up},
      {"boundary_floor", 1, Vec3::UnitZ()},
  };
  CHECK(scene.walls.size() == expected.size() + 1);  // and the boundary fence (next test)
  for (const auto& [name, group, normal] : expected) {
    const WallSpec& wall = wall_named(scene, name);
    INFO(name);
    CHECK(wall.facet_group == group);
    REQUIRE(!wall.triangles.empty());
    for (const Triangle& t : wall.triangles) {
      CHECK((t.b - t.a).cross(t.c - t.a).norm() > 1e-6);  // no degenerate facets
      CHECK((unit_normal(t) - normal).norm() < 1e-12);
    }
  }
  CHECK(scene.facet_groups == std::vector<std::string>{"landslide", "valley"});
  CHECK(scene.particle_groups == std::vector<std::string>{"debris"});
  REQUIRE(scene.contacts.size() == 3);
  CHECK(scene.contacts[1].params.friction == lab.friction.ball_landslide);
  CHECK(scene.contacts[2].params.friction == lab.friction.ball_valley);
}

TEST_CASE("a bin as wide as the chute gives no facet of zero area", "[flume]") {
  LabScene lab = paper_lab();
  lab.bin_width = lab.chute_width;
  const Scene scene = build_flume(lab);
  std::size_t facets = 0;
  for (const WallSpec& wall : scene.walls) {
    INFO(wall.name);
    for (const Triangle& t : wall.triangles) {
      CHECK((t.b - t.a).cross(t.c - t.a).norm() > 1e-6);
      ++facets;
    }
  }
  CHECK(facets > 0);
}

TEST_CASE("a fence round the ground keeps overshooting debris in the lab, under the chute's bed", "[flume]") {
  const LabScene lab = paper_lab();
  const Scene scene = build_flume(lab);
  const WallSpec& fence = wall_named(scene, "boundary_fence");
  CHECK(fence.facet_group == 1);
  const double ground = lab.valley_depth;
  // The chute's bed above the near end of the ground (x = -1 lies under the 40 deg sliding zone).
  const double bed_at_near_end = ground + (1.0 - 0.32) * std::tan(radians(40.0));
  for (const Triangle& t : fence.triangles) {
    const Vec3 n = unit_normal(t);
    CHECK(n.z() == Approx(0.0).margin(1e-12));  // vertical
    for (const Vec3& v : {t.a, t.b, t.c}) {
      CHECK(v.z() >= ground - 1e-12);
      CHECK(v.x() >= lab.ground_near_x - 1e-12);
      CHECK(v.x() <= lab.ground_far_x + 1e-12);
      CHECK(v.y() >= -1e-12);
      CHECK(v.y() <= lab.valley_length + 1e-12);
      const bool x_end = std::abs(n.x()) == 1.0;
      // The near end stops under the chute's bed where the chute passes over it, and is full height beside.
      const double centre_y = (t.a.y() + t.b.y() + t.c.y()) / 3.0;
      const bool under_chute = std::abs(centre_y - 0.5 * lab.valley_length) < 0.5 * lab.chute_width;
      const double near_top = under_chute ? bed_at_near_end - 0.001 : ground + lab.ground_fence_height;
      if (x_end && v.x() == lab.ground_near_x && v.z() > ground) CHECK(v.z() == Approx(near_top));
      if (x_end && v.x() == lab.ground_far_x && v.z() > ground)
        CHECK(v.z() == Approx(ground + lab.ground_fence_height));
    }
    // Every facet faces the inside of the ground's rectangle.
    const Vec3 centroid = (t.a + t.b + t.c) / 3.0;
    const Vec3 inside(0.5 * (lab.ground_near_x + lab.ground_far_x), 0.5 * lab.valley_length, centroid.z());
    CHECK(n.dot(inside - centroid) > 0.0);
  }
  // Both valley ends in three pieces, the far end in one, the near end in five (beside the chute, under it
  // split where the bin's sides stand, beside it).
  CHECK(fence.triangles.size() == 2 * (2 * 3 + 1 + 5));
  CHECK(scene.domain.upper.z() > ground + lab.ground_fence_height);
}

TEST_CASE("the valley is a 90 degree V, 0.32 m deep, closed at both ends, in level ground", "[flume]") {
  const Scene scene = build_flume(paper_lab());
  for (const std::string name : {"valley_near_bank", "valley_far_bank"}) {
    for (const Vec3& v : vertices(wall_named(scene, name))) {
      CHECK(v.z() == Approx(std::abs(v.x())).margin(1e-12));  // 45 deg banks
      CHECK(v.z() >= 0.0);
      CHECK(v.z() <= 0.32 + 1e-12);
      CHECK(v.y() >= 0.0);
      CHECK(v.y() <= 2.5);
      CHECK((name == "valley_near_bank" ? -v.x() : v.x()) >= 0.0);
    }
  }
  for (const std::string name : {"valley_end_y0", "valley_end_y1"}) {
    const WallSpec& end = wall_named(scene, name);
    REQUIRE(end.triangles.size() == 1);
    const Triangle& t = end.triangles[0];
    CHECK(0.5 * (t.b - t.a).cross(t.c - t.a).norm() == Approx(0.32 * 0.32).epsilon(1e-12));  // the V's area
  }
  double far_x = 0.0, near_x = 0.0;
  for (const Vec3& v : vertices(wall_named(scene, "ground_far"))) {
    CHECK(v.z() == Approx(0.32).margin(1e-12));
    far_x = std::max(far_x, v.x());
  }
  for (const Vec3& v : vertices(wall_named(scene, "ground_near"))) {
    CHECK(v.z() == Approx(0.32).margin(1e-12));
    near_x = std::min(near_x, v.x());
  }
  CHECK(far_x == 2.0);
  CHECK(near_x == -1.0);

  // Seams: the crests are vertices of the ground, the bank corners vertices of the end walls.
  const auto far_ground = vertex_set(wall_named(scene, "ground_far"));
  const auto near_ground = vertex_set(wall_named(scene, "ground_near"));
  for (const Vec3& v : vertices(wall_named(scene, "valley_far_bank")))
    if (v.z() > 0.3) CHECK(has_vertex(far_ground, v));
  for (const Vec3& v : vertices(wall_named(scene, "valley_near_bank")))
    if (v.z() > 0.3) CHECK(has_vertex(near_ground, v));
  const auto near_bank = vertex_set(wall_named(scene, "valley_near_bank"));
  const auto far_bank = vertex_set(wall_named(scene, "valley_far_bank"));
  for (const Vec3& v : vertices(wall_named(scene, "valley_end_y0")))
    CHECK((has_vertex(near_bank, v) || has_vertex(far_bank, v)));
}

TEST_CASE("the chute: outlet at the near crest, 40 and 60 degree zones, side walls, seams", "[flume]") {
  const LabScene lab = paper_lab();
  const Scene scene = build_flume(lab);
  const auto p = flume_parameters(lab);
  CHECK(p.at("outlet_x") == Approx(-0.32).margin(1e-12));
  CHECK(p.at("outlet_z") == Approx(0.32).margin(1e-12));
  CHECK(p.at("chute_centre_y") == 1.25);
  const double slide = radians(40.0), start = radians(60.0);
  CHECK(p.at("knee_x") == Approx(-0.32 - 2.0 * std::cos(slide)).margin(1e-12));
  CHECK(p.at("knee_z") == Approx(0.32 + 2.0 * std::sin(slide)).margin(1e-12));
  CHECK(p.at("top_z") == Approx(p.at("knee_z") + 0.6 * std::sin(start)).margin(1e-12));
  CHECK(p.at("release_top_z") == p.at("top_z"));

  const WallSpec& sliding = wall_named(scene, "sliding_zone");
  double low_z = 1e9, low_x = 0.0, y_min = 1e9, y_max = -1e9;
  for (const Vec3& v : vertices(sliding)) {
    if (v.z() < low_z) std::tie(low_z, low_x) = std::make_tuple(v.z(), v.x());
    y_min = std::min(y_min, v.y());
    y_max = std::max(y_max, v.y());
  }
  CHECK(low_z == Approx(0.32).margin(1e-12));
  CHECK(low_x == Approx(-0.32).margin(1e-12));
  CHECK(y_min == Approx(1.0).margin(1e-12));
  CHECK(y_max == Approx(1.5).margin(1e-12));
  // The slope angle: the facet normal's tilt from vertical.
  CHECK(std::acos(unit_normal(sliding.triangles[0]).z()) == Approx(slide).margin(1e-12));
  CHECK(std::acos(unit_normal(wall_named(scene, "startup_zone").triangles[0]).z()) ==
        Approx(start).margin(1e-12));

  // The outlet edge lies on the near crest: its vertices are vertices of the near bank and ground.
  const auto near_bank = vertex_set(wall_named(scene, "valley_near_bank"));
  const auto startup = vertex_set(wall_named(scene, "startup_zone"));
  for (const Vec3& v : vertices(sliding)) {
    if (v.z() < 0.33) CHECK(has_vertex(near_bank, v));
    if (v.z() > 1.0) CHECK(has_vertex(startup, v));  // the knee
  }
  // Side walls: in the planes y = 1.0 and y = 1.5, reaching 0.3 m normal to the bed, standing on bed
  // vertices.
  const auto slide_set = vertex_set(sliding);
  const Vec3 outlet(-0.32, 0.0, 0.32), knee(p.at("knee_x"), 0.0, p.at("knee_z"));
  const Vec3 slide_up(-std::cos(slide), 0, std::sin(slide)),
      slide_normal(std::sin(slide), 0, std::cos(slide));
  const Vec3 start_normal(std::sin(start), 0, std::cos(start));
  for (const std::string name : {"side_wall_low_y", "side_wall_high_y"}) {
    double reach = 0.0;
    for (const Vec3& v : vertices(wall_named(scene, name))) {
      CHECK(v.y() == (name == "side_wall_low_y" ? 1.0 : 1.5));
      const Vec3 in_plane(v.x(), 0.0, v.z());
      // Height over the zone the vertex stands on: the sliding zone up to 2.0 m from the outlet, then the
      // start-up zone.
      const bool over_slide = (in_plane - outlet).dot(slide_up) <= 2.0 + 1e-12;
      const double height =
          over_slide ? (in_plane - outlet).dot(slide_normal) : (in_plane - knee).dot(start_normal);
      CHECK(height >= -1e-12);
      CHECK(height <= 0.3 + 1e-12);
      reach = std::max(reach, height);
      if (std::abs(height) < 1e-12) CHECK((has_vertex(slide_set, v) || has_vertex(startup, v)));
    }
    CHECK(reach == Approx(0.3).margin(1e-12));
  }
}

TEST_CASE("the bin: 0.5 x 0.4 x 0.3 m on the start-up zone's upper end, its gate removed at t = 0",
          "[flume]") {
  const LabScene lab = paper_lab();
  const Scene scene = build_flume(lab);
  const auto p = flume_parameters(lab);
  const auto corner = [&](int i) {
    return Vec3(p.at("bin_corner_" + std::to_string(i) + "_x"),
                p.at("bin_corner_" + std::to_string(i) + "_y"),
                p.at("bin_corner_" + std::to_string(i) + "_z"));
  };
  const Vec3 along = corner(1) - corner(0), across = corner(2) - corner(0), normal = corner(4) - corner(0);
  CHECK(along.norm() == Approx(0.5).epsilon(1e-12));
  CHECK(across.norm() == Approx(0.4).epsilon(1e-12));
  CHECK(normal.norm() == Approx(0.3).epsilon(1e-12));
  CHECK(std::abs(along.dot(across)) + std::abs(along.dot(normal)) + std::abs(across.dot(normal)) < 1e-12);
  CHECK(std::abs(along.cross(across).dot(normal)) == Approx(0.06).epsilon(1e-12));  // the bin volume
  CHECK(p.at("bin_volume") == Approx(0.06).epsilon(1e-12));
  CHECK(corner(1).z() == Approx(p.at("top_z")).margin(1e-12));  // the back wall at the upper end
  CHECK(corner(0).y() == Approx(1.05).margin(1e-12));
  CHECK(corner(3).y() == Approx(1.45).margin(1e-12));

  // Only the gate goes at release.
  for (const WallSpec& wall : scene.walls) {
    INFO(wall.name);
    if (wall.name == "bin_gate") {
      CHECK(wall.removal_time == 0.0);
    } else {
      CHECK(std::isinf(wall.removal_time));
    }
  }
  // Bin walls stand on vertices of the start-up zone, and the gate shares its edges with the sides.
  const auto startup = vertex_set(wall_named(scene, "startup_zone"));
  const BinFrame bin = bin_frame(lab);
  CHECK(bin.column_height >= bin.height);
  for (const std::string name : {"bin_back", "bin_side_low_y", "bin_side_high_y", "bin_gate"}) {
    for (const Vec3& v : vertices(wall_named(scene, name))) {
      const Vec3 local = to_bin(bin, v);
      if (std::abs(local.z()) < 1e-12) CHECK(has_vertex(startup, v));
      CHECK(local.z() <= bin.column_height + 1e-12);
    }
  }
  const auto low_side = vertex_set(wall_named(scene, "bin_side_low_y"));
  const auto high_side = vertex_set(wall_named(scene, "bin_side_high_y"));
  for (const Vec3& v : vertices(wall_named(scene, "bin_gate")))
    CHECK((has_vertex(low_side, v) || has_vertex(high_side, v)));
}

TEST_CASE("a packed fill: a lid over the bin at the packed height, the fill placed under it at smaller radii",
          "[flume]") {
  LabScene lab = paper_lab(Gradation::coarse);
  lab.scale = 2.0;
  lab.fill = BinFill::packed;
  lab.packed_fraction = 0.6;
  const Scene scene = build_flume(lab);
  const BinFrame bin = bin_frame(lab);
  // The column is the poured fill's; the lid closes the part of it below a level, which holds the fill at
  // packed_fraction: its cross-section (the bin's width times it) is 0.65 x 0.06 m^3 / 0.6.
  LabScene poured = lab;
  poured.fill = BinFill::poured;
  CHECK(bin.column_height == bin_frame(poured).column_height);
  REQUIRE(std::isfinite(bin.lid_z));
  CHECK(!std::isfinite(bin_frame(poured).lid_z));
  const WallSpec& lid = wall_named(scene, "bin_lid");
  CHECK(lid.removal_time == 0.0);  // it goes with the gate
  CHECK(scene.walls.back().name == "boundary_floor");
  double area_below = 0.0;  // of the region under the lid, by a grid over the cross-section
  const int n = 1000;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const Vec3 local((a + 0.5) * bin.length / n, 0.0, (b + 0.5) * bin.column_height / n);
      if (below_packed_lid(bin, local)) area_below += bin.length * bin.column_height / (n * n);
    }
  }
  CHECK(area_below * bin.width * 0.6 == Approx(0.65 * 0.06).epsilon(2e-3));
  std::size_t on_top = 0, on_level = 0;
  for (const Vec3& v : vertices(lid)) {
    const Vec3 local = to_bin(bin, v);
    INFO(local.transpose());
    const bool top = std::abs(local.z() - bin.column_height) < 1e-9;
    const bool level = std::abs(v.z() - bin.lid_z) < 1e-9;
    CHECK((top || level));
    on_top += top ? 1 : 0;
    on_level += level ? 1 : 0;
  }
  CHECK(on_top > 0);
  CHECK(on_level > 0);
  for (const auto& t : lid.triangles)
    CHECK((t.b - t.a).cross(t.c - t.a).z() < 0.0);  // faces down, into the bin

  // The same spheres as a poured fill of the seed, at their own radii; placed apart at the smaller radii
  // packed_start_factor() gives, all under the lid.
  const auto packed = fill_bin(lab, load_gradation(lab), 7);
  const auto loose = fill_bin(poured, load_gradation(poured), 7);
  REQUIRE(packed.size() == loose.size());
  const double factor = packed_start_factor(lab);
  CHECK(factor == Approx(std::cbrt(placement_solid_fraction / 0.6)).epsilon(1e-12));
  std::size_t overlaps_at_start = 0, outside = 0, same_radius = 0;
  for (std::size_t i = 0; i < packed.size(); ++i) {
    same_radius += packed[i].radius == Approx(loose[i].radius).epsilon(1e-12) ? 1 : 0;
    const Vec3 local = to_bin(bin, packed[i].position);
    const double r = factor * packed[i].radius;
    if (local.x() < r || local.x() > bin.length - r || local.y() < r || local.y() > bin.width - r ||
        local.z() < r || local.z() > bin.column_height - r || !below_packed_lid(bin, local, r))
      ++outside;
    for (std::size_t j = i + 1; j < packed.size(); ++j) {
      if ((packed[i].position - packed[j].position).norm() < r + factor * packed[j].radius)
        ++overlaps_at_start;
    }
  }
  CHECK(same_radius == packed.size());
  CHECK(overlaps_at_start == 0);
  CHECK(outside == 0);

  // A poured fill has no lid.
  for (const WallSpec& wall : build_flume(poured).walls) CHECK(wall.name != "bin_lid");
}

TEST_CASE("the fill is placed without overlaps inside the bin's column, the same for a seed", "[flume]") {
  LabScene lab = paper_lab(Gradation::coarse);
  lab.scale = 2.0;
  const GradationCurve curve = load_gradation(lab);
  const double solid = lab.fill_fraction * lab.bin_length * lab.bin_width * lab.bin_height;
  const auto diameters = sample_diameters(curve, solid, lab.scale, 11);
  const auto particles = place_in_bin(lab, diameters, 3);
  REQUIRE(particles.size() == diameters.size());
  INFO(particles.size() << " particles");
  const BinFrame bin = bin_frame(lab);
  std::size_t overlaps = 0, outside = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const Vec3 local = to_bin(bin, particles[i].position);
    const double r = particles[i].radius;
    CHECK(r == Approx(0.5 * diameters[i]).epsilon(1e-15));
    if (local.x() < r || local.x() > bin.length - r || local.y() < r || local.y() > bin.width - r ||
        local.z() < r || local.z() > bin.column_height - r)
      ++outside;
    for (std::size_t j = i + 1; j < particles.size(); ++j) {
      if ((particles[i].position - particles[j].position).norm() < r + particles[j].radius) ++overlaps;
    }
  }
  CHECK(overlaps == 0);
  CHECK(outside == 0);
  const auto again = place_in_bin(lab, diameters, 3);
  bool same = true;
  for (std::size_t i = 0; i < particles.size(); ++i)
    same = same && again[i].position == particles[i].position;
  CHECK(same);
  CHECK(place_in_bin(lab, diameters, 4)[0].position != particles[0].position);
}

TEST_CASE("the full even fill fits in the bin's column", "[flume]") {
  const LabScene lab = paper_lab(Gradation::even);
  const double solid = lab.fill_fraction * lab.bin_length * lab.bin_width * lab.bin_height;
  const auto diameters = sample_diameters(load_gradation(lab), solid, 1.0, 1);
  const auto particles = place_in_bin(lab, diameters, 1);
  REQUIRE(particles.size() == diameters.size());
  // Overlaps by a sweep along x: only pairs closer in x than the sum of the radii are compared.
  std::vector<std::size_t> order(particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return particles[a].position.x() < particles[b].position.x();
  });
  const double largest = 0.5 * *std::max_element(diameters.begin(), diameters.end());
  std::size_t overlaps = 0;
  for (std::size_t a = 0; a < order.size(); ++a) {
    const ParticleSpec& pa = particles[order[a]];
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const ParticleSpec& pb = particles[order[b]];
      if (pb.position.x() - pa.position.x() > pa.radius + largest) break;
      if ((pa.position - pb.position).norm() < pa.radius + pb.radius) ++overlaps;
    }
  }
  CHECK(overlaps == 0);
}

TEST_CASE("no particle leaves the closed bin while settling", "[flume][engine]") {
  LabScene lab = paper_lab(Gradation::coarse);
  lab.scale = 2.0;
  lab.fill_fraction = 0.2;  // a few hundred spheres
  const GradationCurve curve = load_gradation(lab);
  Scene scene = build_flume(lab);
  scene.particles = fill_bin(lab, curve, 2);
  for (const ParticleSpec& particle : scene.particles) {
    CHECK(particle.size_class >= 0);
    CHECK(particle.size_class < curve.segment_count());
    CHECK(particle.radius >=
          0.5 * lab.scale * curve.diameters[static_cast<std::size_t>(particle.size_class)] * (1 - 1e-12));
  }
  for (WallSpec& wall : scene.walls)
    if (wall.name == "bin_gate") wall.removal_time = std::numeric_limits<double>::infinity();  // settling
  INFO(scene.particles.size() << " particles");
  REQUIRE(scene.particles.size() > 200);

  Engine engine(scene);
  engine.set_local_damping(0.7);
  engine.advance_to(0.1);
  const BinFrame bin = bin_frame(lab);
  std::size_t outside = 0;
  double largest_speed = 0.0;
  for (std::size_t i = 0; i < engine.particle_count(); ++i) {
    const Vec3 local = to_bin(bin, engine.positions()[i]);
    if (local.x() < 0.0 || local.x() > bin.length || local.y() < 0.0 || local.y() > bin.width ||
        local.z() < 0.0 || local.z() > bin.column_height)
      ++outside;
    largest_speed = std::max(largest_speed, engine.velocities()[i].norm());
  }
  CHECK(outside == 0);
  CHECK(largest_speed < 2.0);  // 0.1 s of free fall is 1 m/s: anything faster is an explosion
}

TEST_CASE("with the gate removed the fill leaves the bin downslope, through the gate only",
          "[flume][engine]") {
  LabScene lab = paper_lab(Gradation::coarse);
  lab.scale = 2.0;
  lab.fill_fraction = 0.2;
  Scene scene = build_flume(lab);
  scene.particles = fill_bin(lab, load_gradation(lab), 2);
  Engine engine(scene);  // the gate's removal_time is 0: open from the start
  engine.advance_to(0.15);
  const BinFrame bin = bin_frame(lab);
  std::size_t through_gate = 0, elsewhere = 0;
  for (std::size_t i = 0; i < engine.particle_count(); ++i) {
    const Vec3 local = to_bin(bin, engine.positions()[i]);
    // Downslope of the gate's plane and on the chute bed: out through the gate (it may then spread
    // across the chute, which is wider than the bin). Anywhere else outside the bin's column: a leak.
    const bool on_chute = local.z() > 0.0 && local.y() > -0.05 && local.y() < bin.width + 0.05;
    const bool in_column = local.x() >= 0.0 && local.x() <= bin.length && local.y() > 0.0 &&
                           local.y() < bin.width && local.z() > 0.0 && local.z() < bin.column_height;
    if (local.x() < 0.0 && on_chute) {
      ++through_gate;
    } else if (!in_column) {
      ++elsewhere;
    }
  }
  INFO(engine.particle_count() << " particles, " << through_gate << " through the gate");
  CHECK(through_gate > 0);
  CHECK(elsewhere == 0);
}
