// LAMMPS data files for [[particle_file]] format = "lammps": the start states people bring from LIGGGHTS and
// LAMMPS. Layout (LAMMPS manual, "read_data"): a title line, header lines ("N atoms", "xlo xhi", ...), then
// sections, each a keyword line, a blank line and one line per atom. atom_style sphere (LIGGGHTS: granular)
// writes Atoms as `id type diameter density x y z [ix iy iz]` and Velocities as `id vx vy vz wx wy wz`.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/scene_file.hpp"
#include "scene_toml.hpp"

namespace debrislab::sim {

namespace {

struct Line {
  int number = 0;
  std::string text;  ///< without its comment, trimmed
};

std::string strip(std::string text) {
  const std::size_t comment = text.find('#');
  if (comment != std::string::npos) text.erase(comment);
  const std::size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return {};
  const std::size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> split(const std::string& text) {
  std::istringstream words(text);
  std::vector<std::string> result;
  for (std::string word; words >> word;) result.push_back(word);
  return result;
}

bool ends_with(const std::string& text, std::string_view suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

class DataFile {
 public:
  DataFile(const std::string& text, const std::string& path) : path_(path) {
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) lines_.push_back({++number, number == 1 ? std::string() : strip(raw)});
  }

  [[noreturn]] void fail(int line, std::string_view message) const {
    throw InputError(fmt::format("{}:{}: LAMMPS data file: {}", path_, line, message));
  }

  double real(const Line& line, const std::string& token, std::string_view column) const {
    double value = 0.0;
    try {
      std::size_t used = 0;
      value = std::stod(token, &used);
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (const std::exception&) {
      fail(line.number, fmt::format("{} '{}' is not a number", column, token));
    }
    if (!std::isfinite(value)) fail(line.number, fmt::format("{} '{}' is not finite", column, token));
    return value;
  }

  long long integer(const Line& line, const std::string& token, std::string_view column) const {
    long long value = 0;
    try {
      std::size_t used = 0;
      value = std::stoll(token, &used);
      if (used != token.size()) throw std::invalid_argument(token);
    } catch (const std::exception&) {
      fail(line.number, fmt::format("{} '{}' is not an integer", column, token));
    }
    return value;
  }

  std::vector<ParticleSpec> read(int group) {
    std::size_t index = 1;  // line 1 is the title
    std::optional<long long> atom_count;
    std::array<double, 3> box_length{0.0, 0.0, 0.0};
    // Header: everything up to the first section keyword.
    for (; index < lines_.size(); ++index) {
      const Line& line = lines_[index];
      if (line.text.empty()) continue;
      const std::vector<std::string> words = split(line.text);
      if (std::isalpha(static_cast<unsigned char>(line.text.front()))) break;  // a section keyword
      if (words.size() == 2 && words[1] == "atoms") {
        atom_count = integer(line, words[0], "atom count");
        if (*atom_count <= 0) fail(line.number, "the atom count must be positive");
      } else if (words.size() == 4 && ends_with(words[3], "hi") && words[2].size() == 3) {
        const int axis = words[2][0] - 'x';
        if (axis < 0 || axis > 2) fail(line.number, fmt::format("unknown box bounds '{}'", line.text));
        box_length[static_cast<std::size_t>(axis)] =
            real(line, words[1], "box upper bound") - real(line, words[0], "box lower bound");
      }
      // Other header lines (atom types, tilt factors, bond counts) do not concern spheres.
    }
    if (!atom_count) fail(static_cast<int>(std::min(index, lines_.size())), "missing header line 'N atoms'");

    std::map<long long, ParticleSpec> by_id;
    bool have_atoms = false;
    while (index < lines_.size()) {
      const Line& keyword_line = lines_[index];
      if (keyword_line.text.empty()) {
        ++index;
        continue;
      }
      const std::string keyword = split(keyword_line.text).front();
      if (keyword != "Atoms" && keyword != "Velocities") {
        fail(keyword_line.number, fmt::format("section '{}' is not supported: expected Atoms (atom_style "
                                              "sphere: id type diameter density x y z) or Velocities",
                                              keyword_line.text));
      }
      if (keyword == "Velocities" && !have_atoms) {
        fail(keyword_line.number, "the Velocities section must follow the Atoms section");
      }
      ++index;
      long long read_count = 0;
      for (; index < lines_.size() && read_count < *atom_count; ++index) {
        const Line& line = lines_[index];
        if (line.text.empty()) continue;
        const std::vector<std::string> columns = split(line.text);
        if (std::isalpha(static_cast<unsigned char>(line.text.front()))) {
          fail(line.number, fmt::format("section {} has {} lines: expected {} (the header's atom count)",
                                        keyword, read_count, *atom_count));
        }
        ++read_count;
        if (keyword == "Atoms") {
          read_atom(line, columns, box_length, group, by_id);
        } else {
          read_velocity(line, columns, by_id);
        }
      }
      if (read_count < *atom_count) {
        fail(lines_.empty() ? 0 : lines_.back().number,
             fmt::format("section {} has {} lines: expected {} (the header's atom count)", keyword,
                         read_count, *atom_count));
      }
      if (keyword == "Atoms") have_atoms = true;
    }
    if (!have_atoms) fail(lines_.empty() ? 0 : lines_.back().number, "no Atoms section");

    std::vector<ParticleSpec> particles;
    particles.reserve(by_id.size());
    for (auto& [id, particle] : by_id) particles.push_back(particle);
    return particles;
  }

 private:
  void read_atom(const Line& line, const std::vector<std::string>& columns,
                 const std::array<double, 3>& box_length, int group,
                 std::map<long long, ParticleSpec>& by_id) {
    if (columns.size() != 7 && columns.size() != 10) {
      fail(line.number, fmt::format("Atoms line has {} columns: expected 7 (id type diameter density x y z) "
                                    "or 10 (with image flags), as atom_style sphere writes",
                                    columns.size()));
    }
    const long long id = integer(line, columns[0], "atom id");
    integer(line, columns[1], "atom type");
    ParticleSpec particle;
    const double diameter = real(line, columns[2], "diameter");
    if (!(diameter > 0.0))
      fail(line.number, fmt::format("diameter {} of atom {}: expected a positive "
                                    "diameter in metres",
                                    columns[2], id));
    particle.radius = 0.5 * diameter;
    particle.density = real(line, columns[3], "density");
    if (!(particle.density > 0.0)) {
      fail(line.number,
           fmt::format("density {} of atom {}: expected a positive density in kg/m^3", columns[3], id));
    }
    for (int axis = 0; axis < 3; ++axis) {
      particle.position[axis] = real(line, columns[static_cast<std::size_t>(4 + axis)], "coordinate");
      // Image flags count box crossings of a periodic run; unwrapping restores the continuous position.
      if (columns.size() == 10) {
        const long long image = integer(line, columns[static_cast<std::size_t>(7 + axis)], "image flag");
        particle.position[axis] += static_cast<double>(image) * box_length[static_cast<std::size_t>(axis)];
      }
    }
    particle.group = group;
    if (!by_id.emplace(id, particle).second) fail(line.number, fmt::format("atom id {} appears twice", id));
  }

  void read_velocity(const Line& line, const std::vector<std::string>& columns,
                     std::map<long long, ParticleSpec>& by_id) const {
    if (columns.size() != 7) {
      fail(line.number, fmt::format("Velocities line has {} columns: expected 7 (id vx vy vz wx wy wz), as "
                                    "atom_style sphere writes",
                                    columns.size()));
    }
    const long long id = integer(line, columns[0], "atom id");
    const auto found = by_id.find(id);
    if (found == by_id.end())
      fail(line.number, fmt::format("velocity of atom {}, which is not in Atoms", id));
    for (int axis = 0; axis < 3; ++axis) {
      found->second.velocity[axis] = real(line, columns[static_cast<std::size_t>(1 + axis)], "velocity");
      found->second.angular_velocity[axis] =
          real(line, columns[static_cast<std::size_t>(4 + axis)], "angular velocity");
    }
  }

  std::string path_;
  std::vector<Line> lines_;
};

}  // namespace

std::vector<ParticleSpec> read_lammps_data_file(const std::string& path, int group) {
  const std::string text = detail::read_text_file(path, "LAMMPS data file");
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw InputError(fmt::format("{}: LAMMPS data file is empty", path));
  }
  return DataFile(text, path).read(group);
}

}  // namespace debrislab::sim
