#include "debrislab/render/run_input.hpp"

#include <cmath>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "debrislab/sim/error.hpp"
#include "debrislab/sim/run_file.hpp"

namespace debrislab::render {
namespace {

runfile::Stream to_runfile(FrameStream stream) {
  return stream == FrameStream::regular ? runfile::Stream::regular : runfile::Stream::highspeed;
}

}  // namespace

struct RunInput::Impl {
  explicit Impl(const std::string& file) : path(file), reader(file) {}
  std::string path;
  runfile::Reader reader;
  std::optional<FlumeGeometry> lab;
  std::vector<double> lost_time;  // per particle: when the run deleted it as lost (+inf: never)
};

RunInput::RunInput(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("{}: no such run file", path));
  impl_ = std::make_unique<Impl>(path);
  // A lab run has the flume's geometry among its parameters (the chute outlet among them); a generic run
  // none.
  const auto& parameters = impl_->reader.header().parameters;
  if (parameters.contains("outlet_x")) impl_->lab = FlumeGeometry::from_parameters(parameters, path);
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
const FlumeGeometry* RunInput::lab() const {
  return impl_->lab ? &*impl_->lab : nullptr;
}

const FlumeGeometry& RunInput::flume() const {
  if (!impl_->lab) {
    throw InputError(fmt::format(
        "{}: not a run of a lab scene (it has no flume geometry): the deposit figures, contour map, outlines "
        "and profiles are drawn for lab runs only; --figure frames, highspeed and setup draw any run",
        impl_->path));
  }
  return *impl_->lab;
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
  const runfile::FrameIndex frame = impl_->reader.frame_index_at(time);
  return particles(frame.stream == runfile::Stream::regular ? FrameStream::regular : FrameStream::highspeed,
                   frame.index);
}

FacetSet RunInput::facets_at(double time) const {
  const runfile::Facets& facets = impl_->reader.facets();
  FacetSet set;
  set.group_names = facets.group_names;
  for (std::size_t t = 0; t < facets.vertices.size(); ++t) {
    if (facets.removal_time[t] <= time || facets.is_boundary(t)) continue;
    // A moving wall (a lifted gate) is drawn where it is at `time`.
    const auto shift = facets.displacement(static_cast<std::size_t>(facets.wall[t]), time);
    auto triangle = facets.vertices[t];
    for (auto& corner : triangle) {
      for (std::size_t axis = 0; axis < 3; ++axis) corner[axis] += shift[axis];
    }
    set.triangles.push_back(triangle);
    set.group.push_back(facets.group[t]);
  }
  return set;
}

}  // namespace debrislab::render
