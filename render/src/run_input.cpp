#include "debrislab/render/run_input.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::render {
namespace {

runfile::Stream to_runfile(FrameStream stream) {
  return stream == FrameStream::regular ? runfile::Stream::regular : runfile::Stream::highspeed;
}

}  // namespace

LabLayout layout_from_parameters(const std::map<std::string, double>& parameters) {
  LabLayout layout;
  const std::map<std::string, double*> fields = {
      {"valley_depth", &layout.valley_depth},
      {"crest_half_width", &layout.crest_half_width},
      {"valley_length", &layout.valley_length},
      {"ground_far_x", &layout.ground_extent},
      {"chute_width", &layout.chute_width},
      {"chute_centre_y", &layout.chute_centre_y},
      {"slide_angle_deg", &layout.sliding_angle_deg},
      {"slide_length", &layout.sliding_length},
      {"start_angle_deg", &layout.start_angle_deg},
      {"startup_length", &layout.start_length},
      {"bin_length", &layout.bin_length},
      {"bin_width", &layout.bin_width},
      {"bin_height", &layout.bin_height},
      {"side_wall_height", &layout.side_wall_height},
  };
  for (const auto& [key, value] : parameters) {
    if (const auto field = fields.find(key); field != fields.end() && std::isfinite(value))
      *field->second = value;
  }
  // Without the crest, the banks are the paper's 45 deg; without a centre, the chute sits in the valley's
  // middle (docs/design.md).
  if (parameters.count("crest_half_width") == 0) layout.crest_half_width = layout.valley_depth;
  if (parameters.count("chute_centre_y") == 0) layout.chute_centre_y = layout.valley_length / 2.0;
  return layout;
}

struct RunInput::Impl {
  explicit Impl(const std::string& file) : path(file), reader(file) {}
  std::string path;
  runfile::Reader reader;
  LabLayout layout;
  std::vector<double> lost_time;  // per particle: when the run deleted it as lost (+inf: never)
};

RunInput::RunInput(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such run file", path));
  impl_ = std::make_unique<Impl>(path);
  impl_->layout = layout_from_parameters(impl_->reader.header().parameters);
  impl_->lost_time.assign(impl_->reader.particles().radius.size(), HUGE_VAL);
  for (const runfile::LostRecord& lost : impl_->reader.lost_particles()) {
    impl_->lost_time[lost.particle] = lost.time;
  }
}

RunInput::~RunInput() = default;
RunInput::RunInput(RunInput&&) noexcept = default;
RunInput& RunInput::operator=(RunInput&&) noexcept = default;

const std::string& RunInput::path() const {
  return impl_->path;
}
const LabLayout& RunInput::layout() const {
  return impl_->layout;
}

std::string RunInput::caption() const {
  const auto& labels = impl_->reader.header().labels;
  for (const char* key : {"title", "group_title", "gradation"}) {
    if (const auto found = labels.find(key); found != labels.end() && !found->second.empty())
      return found->second;
  }
  return std::filesystem::path(impl_->path).stem().string();
}

std::vector<double> RunInput::frame_times(FrameStream stream) const {
  return impl_->reader.frame_times(to_runfile(stream));
}

ParticleSet RunInput::particles(FrameStream stream, std::size_t index) const {
  const runfile::Frame frame = impl_->reader.frame(to_runfile(stream), index);
  const auto& radius = impl_->reader.particles().radius;
  if (frame.position.size() != radius.size()) {
    throw InputError(fmt::format("{}: frame {} holds {} positions for {} particles", impl_->path, index,
                                 frame.position.size(), radius.size()));
  }
  // Particles the run had deleted as lost by then are left out.
  ParticleSet set;
  set.time = frame.time;
  set.radius.reserve(radius.size());
  set.position.reserve(frame.position.size());
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    if (impl_->lost_time[i] <= frame.time) continue;
    set.radius.push_back(radius[i]);
    set.position.push_back({frame.position[i][0], frame.position[i][1], frame.position[i][2]});
  }
  return set;
}

ParticleSet RunInput::particles_at(double time) const {
  const auto times = frame_times(FrameStream::regular);
  if (times.empty()) throw InputError(fmt::format("{}: the run file has no regular frames", impl_->path));
  std::size_t nearest = 0;
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (std::abs(times[i] - time) < std::abs(times[nearest] - time)) nearest = i;
  }
  return particles(FrameStream::regular, nearest);
}

FacetSet RunInput::facets_at(double time) const {
  const runfile::Facets& facets = impl_->reader.facets();
  FacetSet set;
  set.group_names = facets.group_names;
  // Walls named boundary_* only keep debris inside the domain (runfile::Facets::wall_names): not drawn.
  const auto boundary = [&](std::size_t t) {
    if (t >= facets.wall.size()) return false;
    const auto wall = static_cast<std::size_t>(facets.wall[t]);
    return wall < facets.wall_names.size() && facets.wall_names[wall].starts_with("boundary_");
  };
  for (std::size_t t = 0; t < facets.vertices.size(); ++t) {
    const double removal = t < facets.removal_time.size() ? facets.removal_time[t] : HUGE_VAL;
    if (removal <= time) continue;
    if (boundary(t)) continue;
    set.triangles.push_back(facets.vertices[t]);
    set.group.push_back(t < facets.group.size() ? facets.group[t] : 0);
  }
  return set;
}

}  // namespace debrislab::render
