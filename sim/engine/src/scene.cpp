#include "debrislab/sim/scene.hpp"

#include <algorithm>

namespace debrislab::sim {

const std::string& GroupPair::first_name(const Scene& scene) const {
  return scene.particle_groups.at(static_cast<std::size_t>(first_group));
}

const std::string& GroupPair::second_name(const Scene& scene) const {
  const std::vector<std::string>& names = second_is_facet_group ? scene.facet_groups : scene.particle_groups;
  return names.at(static_cast<std::size_t>(second_group));
}

std::vector<GroupPair> uncovered_group_pairs(const Scene& scene) {
  std::vector<std::size_t> members(scene.particle_groups.size(), 0);
  for (const ParticleSpec& p : scene.particles) ++members.at(static_cast<std::size_t>(p.group));
  std::vector<bool> facet_used(scene.facet_groups.size(), false);
  for (const WallSpec& w : scene.walls) {
    if (!w.triangles.empty()) facet_used.at(static_cast<std::size_t>(w.facet_group)) = true;
  }
  const auto has_rule = [&](int first, int second, bool second_is_facet) {
    return std::any_of(scene.contacts.begin(), scene.contacts.end(), [&](const ContactRule& rule) {
      if (rule.second_is_facet_group != second_is_facet) return false;
      if (rule.first_group == first && rule.second_group == second) return true;
      return !second_is_facet && rule.first_group == second &&
             rule.second_group == first;  // ball-ball: either order
    });
  };
  std::vector<GroupPair> uncovered;
  const int particle_groups = static_cast<int>(scene.particle_groups.size());
  for (int first = 0; first < particle_groups; ++first) {
    if (members[static_cast<std::size_t>(first)] == 0) continue;
    for (int second = first; second < particle_groups; ++second) {
      const std::size_t needed = second == first ? 2 : 1;
      if (members[static_cast<std::size_t>(second)] >= needed && !has_rule(first, second, false)) {
        uncovered.push_back({first, second, false});
      }
    }
    for (int facet = 0; facet < static_cast<int>(scene.facet_groups.size()); ++facet) {
      if (facet_used[static_cast<std::size_t>(facet)] && !has_rule(first, facet, true)) {
        uncovered.push_back({first, facet, true});
      }
    }
  }
  return uncovered;
}

}  // namespace debrislab::sim
