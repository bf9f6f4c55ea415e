// The generic scene file (schema and examples: scenes/README.md).
#include "debrislab/sim/scene_file.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <tuple>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "scene_toml.hpp"

namespace debrislab::sim {

namespace {

using detail::TableReader;
namespace rules = detail::rules;

/// Looks a group name up among the declared names of one kind.
int find_group(const std::vector<std::string>& names, const std::string& name) {
  const auto found = std::find(names.begin(), names.end(), name);
  return found == names.end() ? -1 : static_cast<int>(found - names.begin());
}

std::string join_names(const std::vector<std::string>& names) {
  if (names.empty()) return "none";
  std::string joined;
  for (const std::string& name : names) joined += (joined.empty() ? "\"" : ", \"") + name + "\"";
  return joined;
}

/// The group a [[particle]], [[particle_file]] or [[wall]] belongs to: its `group` key, or the only declared
/// group of that kind when there is exactly one.
int read_group(TableReader& table, const std::vector<std::string>& names, std::string_view kind) {
  if (!table.has("group")) {
    if (names.size() == 1) return 0;
    table.fail(
        fmt::format("missing key 'group': expected the name of one of the {} groups declared in "
                    "[groups] ({})",
                    kind, join_names(names)));
  }
  const std::string name = table.string("group", "a group name (a string)");
  const int index = find_group(names, name);
  if (index < 0) {
    table.fail_value("group", fmt::format("one of the {} groups declared in [groups] {}s = [{}]", kind,
                                          kind == "particle" ? "particle" : "facet", join_names(names)));
  }
  return index;
}

/// The rectangle a-b-c-d as two triangles whose right-hand normal points along `contact_side`.
void add_quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& contact_side,
              std::vector<Triangle>& out) {
  Triangle first{a, b, c};
  Triangle second{a, c, d};
  if ((b - a).cross(c - a).dot(contact_side) < 0.0) {
    std::swap(first.b, first.c);
    std::swap(second.b, second.c);
  }
  out.push_back(first);
  out.push_back(second);
}

std::vector<Triangle> plane_triangles(TableReader& wall) {
  const Vec3 point = wall.vec3("point", "a point [x, y, z] in metres at the centre of the rectangle");
  const Vec3 normal_raw = wall.vec3("normal", "a non-zero normal vector [nx, ny, nz]");
  if (!(normal_raw.norm() > 0.0)) wall.fail_value("normal", "a non-zero normal vector [nx, ny, nz]");
  const Vec3 normal = normal_raw.normalized();
  const std::vector<double> size = wall.numbers("size", 2, rules::positive_length);

  // In-plane axes: `along` (projected onto the plane) gives the direction of the first side; without it the
  // second side runs along normal x X (or normal x Y for a normal along X), so that a floor with normal +Z
  // has its first side along X and its second along Y, and an incline tilted about Y has its first side
  // down the slope.
  Vec3 first_axis;
  Vec3 second_axis;
  if (wall.has("along")) {
    const Vec3 along = wall.vec3("along", "a direction [x, y, z] not parallel to the normal");
    const Vec3 projected = along - along.dot(normal) * normal;
    if (!(projected.norm() > 1e-9 * along.norm())) {
      wall.fail_value("along", "a direction [x, y, z] not parallel to the normal");
    }
    first_axis = projected.normalized();
    second_axis = normal.cross(first_axis);
  } else {
    second_axis = normal.cross(Vec3::UnitX());
    if (second_axis.norm() < 1e-6) second_axis = normal.cross(Vec3::UnitY());
    second_axis.normalize();
    first_axis = second_axis.cross(normal);
  }
  const Vec3 half_first = 0.5 * size[0] * first_axis;
  const Vec3 half_second = 0.5 * size[1] * second_axis;
  std::vector<Triangle> triangles;
  add_quad(point - half_first - half_second, point + half_first - half_second,
           point + half_first + half_second, point - half_first + half_second, normal, triangles);
  return triangles;
}

std::vector<Triangle> box_triangles(TableReader& wall) {
  const Vec3 lower = wall.vec3("lower", "the lower corner [x, y, z] in metres");
  const Vec3 upper = wall.vec3("upper", "the upper corner [x, y, z] in metres");
  for (int axis = 0; axis < 3; ++axis) {
    if (!(upper[axis] > lower[axis])) {
      wall.fail_value("upper", fmt::format("an upper corner above 'lower' = [{}, {}, {}] on every axis",
                                           lower.x(), lower.y(), lower.z()));
    }
  }
  const std::vector<std::string> face_names{"-x", "+x", "-y", "+y", "-z", "+z"};
  std::vector<bool> open(6, false);
  if (wall.has("open")) {
    for (const std::string& face : wall.strings("open",
                                                "a list of faces among \"-x\", \"+x\", \"-y\", "
                                                "\"+y\", \"-z\", \"+z\"")) {
      const int index = find_group(face_names, face);
      if (index < 0) {
        wall.fail_value("open", "a list of faces among \"-x\", \"+x\", \"-y\", \"+y\", \"-z\", \"+z\"");
      }
      open[static_cast<std::size_t>(index)] = true;
    }
  }
  std::vector<Triangle> triangles;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      if (open[static_cast<std::size_t>(2 * axis + side)]) continue;
      const double level = side == 0 ? lower[axis] : upper[axis];
      const auto corner = [&](double cu, double cv) {
        Vec3 p;
        p[axis] = level;
        p[u] = cu;
        p[v] = cv;
        return p;
      };
      // The contact side of a box face is the inside: a box is a container.
      Vec3 inward = Vec3::Zero();
      inward[axis] = side == 0 ? 1.0 : -1.0;
      add_quad(corner(lower[u], lower[v]), corner(upper[u], lower[v]), corner(upper[u], upper[v]),
               corner(lower[u], upper[v]), inward, triangles);
    }
  }
  if (triangles.empty()) wall.fail_value("open", "at least one face left closed");
  return triangles;
}

WallSpec read_wall(TableReader& wall, int index, Scene& scene) {
  WallSpec spec;
  spec.name = wall.string_or("name", fmt::format("wall{}", index), "a wall name (a string)");
  const std::string type = wall.string("type", "the wall type: \"plane\", \"triangle\", \"box\" or \"stl\"");
  spec.facet_group = read_group(wall, scene.facet_groups, "facet");
  if (const auto removal = wall.optional_number("remove_at", rules::non_negative_time)) {
    spec.removal_time = *removal;
  }
  if (auto motion = wall.table("motion")) {
    // A prescribed translation: velocity from start to end (scenes/README.md, "Moving walls").
    spec.motion.velocity = motion->vec3("velocity", "a velocity [vx, vy, vz] in m/s");
    spec.motion.start = motion->number_or("start", 0.0, rules::non_negative_time);
    spec.motion.end = motion->number("end", rules::positive_time);
    if (!(spec.motion.end > spec.motion.start)) {
      motion->fail_value("end", fmt::format("an end time after start = {} s", spec.motion.start));
    }
    if (!spec.motion.velocity.allFinite()) motion->fail_value("velocity", "finite components in m/s");
    motion->reject_unknown_keys();
  }
  if (type == "plane") {
    spec.triangles = plane_triangles(wall);
  } else if (type == "triangle") {
    const std::vector<Vec3> corners =
        wall.vec3_list("vertices", 3, "three corners [[x, y, z], [x, y, z], [x, y, z]] in metres");
    const Triangle triangle{corners[0], corners[1], corners[2]};
    if (detail::is_degenerate_triangle(triangle))
      wall.fail_value("vertices", "three distinct, non-collinear corners");
    spec.triangles.push_back(triangle);
  } else if (type == "box") {
    spec.triangles = box_triangles(wall);
  } else if (type == "stl") {
    const std::string file = wall.string("path", "the STL file's path, relative to the scene file");
    const double scale = wall.number_or("scale", 1.0, rules::positive_scale);
    const Vec3 translate = wall.vec3_or("translate", Vec3::Zero(), "an offset [x, y, z] in metres");
    const std::string stl = detail::resolve_relative(wall.path(), file);
    spec.triangles = read_stl_file(stl, scale);
    scene.input_files.push_back(stl);
    for (Triangle& triangle : spec.triangles) {
      triangle.a += translate;
      triangle.b += translate;
      triangle.c += translate;
    }
  } else {
    wall.fail_value("type", "\"plane\", \"triangle\", \"box\" or \"stl\"");
  }
  wall.reject_unknown_keys();
  return spec;
}

ParticleSpec read_particle(TableReader& particle, const Scene& scene) {
  ParticleSpec spec;
  spec.position = particle.vec3("position", "a position [x, y, z] in metres");
  spec.velocity = particle.vec3_or("velocity", Vec3::Zero(), "a velocity [vx, vy, vz] in m/s");
  spec.angular_velocity =
      particle.vec3_or("angular_velocity", Vec3::Zero(), "an angular velocity [wx, wy, wz] in rad/s");
  spec.radius = particle.number("radius", rules::positive_length);
  spec.density = particle.number_or("density", spec.density, rules::density);
  spec.group = read_group(particle, scene.particle_groups, "particle");
  particle.reject_unknown_keys();
  return spec;
}

void read_particle_file(TableReader& entry, Scene& scene) {
  const std::string file = entry.string("path", "the data file's path, relative to the scene file");
  const std::string format = entry.string("format", "the data file format: \"lammps\"");
  if (format != "lammps") {
    entry.fail_value("format",
                     "\"lammps\" (a LAMMPS data file, atom_style sphere: id type diameter density x y z)");
  }
  const int group = read_group(entry, scene.particle_groups, "particle");
  entry.reject_unknown_keys();
  const std::string data = detail::resolve_relative(entry.path(), file);
  const std::vector<ParticleSpec> particles = read_lammps_data_file(data, group);
  scene.input_files.push_back(data);
  scene.particles.insert(scene.particles.end(), particles.begin(), particles.end());
}

ContactParams read_contact_params(TableReader& contact) {
  ContactParams params;
  params.modulus = contact.number_or("modulus", params.modulus, rules::modulus);
  params.stiffness_ratio =
      contact.number_or("stiffness_ratio", params.stiffness_ratio, rules::positive_ratio);
  params.normal_damping = contact.number_or("normal_damping", params.normal_damping, rules::damping_ratio);
  params.shear_damping = contact.number_or("shear_damping", params.shear_damping, rules::damping_ratio);
  params.friction = contact.number_or("friction", params.friction, rules::friction);
  params.rolling_friction = contact.number_or("rolling_friction", params.rolling_friction, rules::friction);
  params.dashpot_mode = static_cast<DashpotMode>(contact.integer_or(
      "dashpot_mode", static_cast<int>(params.dashpot_mode), 0, 3,
      "a dashpot mode 0..3 (0 full, 1 no tension, 2 no shear dashpot while sliding, 3 both)"));
  return params;
}

ContactRule read_contact(TableReader& contact, const Scene& scene) {
  const char* expected = "two group names [\"a\", \"b\"]: particle-particle or particle-facet";
  const std::vector<std::string> between = contact.strings("between", expected);
  if (between.size() != 2) contact.fail_value("between", expected);
  const auto classify = [&](const std::string& name, int& index, bool& is_facet) {
    index = find_group(scene.particle_groups, name);
    is_facet = false;
    if (index >= 0) return;
    index = find_group(scene.facet_groups, name);
    is_facet = true;
    if (index < 0) {
      contact.fail_key("between",
                       fmt::format("group \"{}\" is not declared in [groups] (particles = [{}], "
                                   "facets = [{}])",
                                   name, join_names(scene.particle_groups), join_names(scene.facet_groups)));
    }
  };
  int first = 0;
  int second = 0;
  bool first_is_facet = false;
  bool second_is_facet = false;
  classify(between[0], first, first_is_facet);
  classify(between[1], second, second_is_facet);
  if (first_is_facet && second_is_facet) {
    contact.fail_value("between", "at least one particle group: facets do not touch each other");
  }
  ContactRule rule;
  if (first_is_facet) {
    std::swap(first, second);
    std::swap(first_is_facet, second_is_facet);
  }
  // A ball-ball rule is symmetric; store it with the lower index first so that duplicates are found.
  if (!second_is_facet && second < first) std::swap(first, second);
  rule.first_group = first;
  rule.second_group = second;
  rule.second_is_facet_group = second_is_facet;
  rule.params = read_contact_params(contact);
  contact.reject_unknown_keys();
  return rule;
}

std::string rule_name(const Scene& scene, int first, int second, bool second_is_facet) {
  const std::string& second_name = second_is_facet ? scene.facet_groups[static_cast<std::size_t>(second)]
                                                   : scene.particle_groups[static_cast<std::size_t>(second)];
  return fmt::format("\"{}\" and \"{}\"", scene.particle_groups[static_cast<std::size_t>(first)],
                     second_name);
}

void read_simulation(TableReader& simulation, Scene& scene) {
  scene.duration = simulation.number("duration", rules::positive_time);
  scene.time_step = simulation.number_or("time_step", 0.0, rules::positive_time);
  scene.safety_factor = simulation.number_or("safety_factor", scene.safety_factor, rules::safety_factor);
  scene.output_interval = simulation.number_or("output_interval", 0.0, rules::non_negative_time);
  scene.seed = static_cast<std::uint64_t>(simulation.integer_or(
      "seed", 0, 0, std::numeric_limits<std::int64_t>::max(), "a seed, an integer zero or more"));
  scene.gravity = simulation.vec3_or("gravity", scene.gravity, "an acceleration [gx, gy, gz] in m/s^2");
  scene.local_damping = simulation.number_or("local_damping", 0.0, rules::local_damping);
  scene.neighbor_skin = simulation.number_or("neighbor_skin", 0.0, rules::non_negative_length);
  if (auto high_speed = simulation.table("high_speed")) {
    HighSpeedWindow window;
    window.start = high_speed->number_or("start", 0.0, rules::non_negative_time);
    window.end = high_speed->number("end", rules::positive_time);
    window.rate = high_speed->number_or("rate", window.rate, rules::positive_rate);
    if (!(window.end > window.start)) {
      high_speed->fail_value("end", fmt::format("an end time after 'start' = {} s", window.start));
    }
    high_speed->reject_unknown_keys();
    scene.high_speed = window;
  }
  if (auto domain = simulation.table("domain")) {
    scene.domain.lower = domain->vec3_or("lower", scene.domain.lower, "the lower corner [x, y, z] in metres");
    scene.domain.upper = domain->vec3_or("upper", scene.domain.upper, "the upper corner [x, y, z] in metres");
    scene.domain.lost = read_lost_particles(*domain, "lost", scene.domain.lost);
    for (int axis = 0; axis < 3; ++axis) {
      if (!(scene.domain.upper[axis] > scene.domain.lower[axis])) {
        domain->fail_value("upper", "an upper corner above 'lower' on every axis");
      }
    }
    domain->reject_unknown_keys();
  }
  simulation.reject_unknown_keys();
}

void read_groups(TableReader& groups, Scene& scene) {
  scene.particle_groups = groups.strings("particles", "a list of particle group names [\"grain\", ...]");
  if (groups.has("facets")) {
    scene.facet_groups = groups.strings("facets", "a list of facet group names [\"floor\", ...]");
  }
  if (scene.particle_groups.empty()) groups.fail_value("particles", "at least one particle group name");
  std::vector<std::string> all = scene.particle_groups;
  all.insert(all.end(), scene.facet_groups.begin(), scene.facet_groups.end());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const std::string_view key = i < scene.particle_groups.size() ? "particles" : "facets";
    if (all[i].empty() || all[i].find_first_of(" \t\r\n") != std::string::npos) {
      groups.fail_value(key, "group names that are non-empty and contain no white space");
    }
    if (std::find(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(i), all[i]) !=
        all.begin() + static_cast<std::ptrdiff_t>(i)) {
      groups.fail_key(key, fmt::format("group name \"{}\" is declared twice: particle and facet group names "
                                       "must all differ",
                                       all[i]));
    }
  }
  groups.reject_unknown_keys();
}

/// Every pair of groups that can touch needs a rule (uncovered_group_pairs); names the first without one.
void check_contact_coverage(const Scene& scene, const TableReader& groups) {
  const std::vector<GroupPair> uncovered = uncovered_group_pairs(scene);
  if (uncovered.empty()) return;
  const std::string& first = uncovered.front().first_name(scene);
  const std::string& second = uncovered.front().second_name(scene);
  groups.fail(
      fmt::format("no [[contact]] rule for groups \"{}\" and \"{}\", which can touch: add a [[contact]] "
                  "with between = [\"{}\", \"{}\"]",
                  first, second, first, second));
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& path_for_messages,
                  const SceneOverrides& overrides) {
  const std::string& path = path_for_messages;
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw InputError(
        fmt::format("{}:1: the scene file is empty: expected at least [simulation], [groups] "
                    "and particles (see scenes/README.md)",
                    path));
  }
  const toml::table root = detail::parse_toml(text, path, overrides);
  TableReader top(root, "top level", path);
  if (top.has("lab")) {
    top.fail_key("lab",
                 "this is a lab scene ([lab] table), not a generic DEM scene: read it with "
                 "parse_lab_scene");
  }

  Scene scene;
  scene.source_path = path;
  scene.source_text = detail::scene_text_after(text, path, overrides, root);

  auto simulation = top.table("simulation");
  if (!simulation) top.fail("missing table [simulation]: expected at least its key 'duration'");
  read_simulation(*simulation, scene);

  auto groups = top.table("groups");
  if (!groups) top.fail("missing table [groups]: expected particles = [\"name\", ...] (and facets = [...])");
  read_groups(*groups, scene);

  for (TableReader& particle : top.array_of_tables("particle", "particle")) {
    scene.particles.push_back(read_particle(particle, scene));
  }
  for (TableReader& entry : top.array_of_tables("particle_file", "particle_file")) {
    read_particle_file(entry, scene);
  }
  int wall_index = 1;
  for (TableReader& wall : top.array_of_tables("wall", "wall")) {
    scene.walls.push_back(read_wall(wall, wall_index++, scene));
    const std::string& name = scene.walls.back().name;
    if (std::count_if(scene.walls.begin(), scene.walls.end(),
                      [&](const WallSpec& w) { return w.name == name; }) > 1) {
      wall.fail_value("name", "a wall name used by no other wall");
    }
  }
  std::map<std::tuple<int, int, bool>, int> rule_lines;  // (first group, second group, second is facets)
  for (TableReader& contact : top.array_of_tables("contact", "contact")) {
    const ContactRule rule = read_contact(contact, scene);
    const std::tuple<int, int, bool> pair{rule.first_group, rule.second_group, rule.second_is_facet_group};
    if (const auto earlier = rule_lines.find(pair); earlier != rule_lines.end()) {
      contact.fail_key("between", fmt::format("a second rule for the pair {}: the first is at line {}",
                                              rule_name(scene, rule.first_group, rule.second_group,
                                                        rule.second_is_facet_group),
                                              earlier->second));
    }
    rule_lines.emplace(pair, contact.line());
    scene.contacts.push_back(rule);
  }
  top.reject_unknown_keys();

  if (scene.particles.empty()) {
    top.fail("the scene has no particles: expected [[particle]] entries or a [[particle_file]]");
  }
  for (std::size_t i = 0; i < scene.particles.size(); ++i) {
    const Vec3& position = scene.particles[i].position;
    if ((position.array() < scene.domain.lower.array()).any() ||
        (position.array() > scene.domain.upper.array()).any()) {
      throw InputError(
          fmt::format("{}: particle #{} at [{}, {}, {}] lies outside [simulation.domain] "
                      "[{}, {}, {}] .. [{}, {}, {}]: widen the domain or move the particle",
                      path, i + 1, position.x(), position.y(), position.z(), scene.domain.lower.x(),
                      scene.domain.lower.y(), scene.domain.lower.z(), scene.domain.upper.x(),
                      scene.domain.upper.y(), scene.domain.upper.z()));
    }
  }
  // Two particles at one place have no contact normal: the first step would blow up and blame the time step.
  std::vector<std::size_t> order(scene.particles.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto position_of = [&](std::size_t i) {
    const Vec3& p = scene.particles[i].position;
    return std::tuple(p.x(), p.y(), p.z());
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return position_of(a) < position_of(b) || (position_of(a) == position_of(b) && a < b);
  });
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (position_of(order[k]) == position_of(order[k - 1])) {
      const Vec3& p = scene.particles[order[k]].position;
      throw InputError(
          fmt::format("{}: particles #{} and #{} are both at [{}, {}, {}]: expected every particle at "
                      "a place of its own (two centres at one point have no contact normal)",
                      path, order[k - 1] + 1, order[k] + 1, p.x(), p.y(), p.z()));
    }
  }
  check_contact_coverage(scene, *groups);
  return scene;
}

Scene read_scene_file(const std::string& path, const SceneOverrides& overrides) {
  return parse_scene(detail::read_text_file(path, "scene file"), path, overrides);
}

FrameCounts count_frames(const Scene& scene) {
  // A small relative slack so that an interval dividing the duration exactly counts its last frame.
  constexpr double slack = 1e-9;
  FrameCounts counts;
  counts.regular = 2;
  if (scene.output_interval > 0.0) {
    // Frames at every multiple of the interval, and one at the end when the interval does not divide it.
    const double intervals = scene.duration / scene.output_interval;
    const double whole = std::floor(intervals + slack);
    counts.regular = static_cast<std::int64_t>(whole) + 1 + (intervals - whole > slack ? 1 : 0);
  }
  if (scene.high_speed && scene.high_speed->start <= scene.duration) {
    const double end = std::min(scene.high_speed->end, scene.duration);
    counts.high_speed = static_cast<std::int64_t>(
                            std::floor((end - scene.high_speed->start) * scene.high_speed->rate + slack)) +
                        1;
  }
  return counts;
}

}  // namespace debrislab::sim
