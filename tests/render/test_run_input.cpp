// The run file as renderer input: layout from parameters, walls by removal time, figure sets on disk.
#include <cmath>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>

#include "debrislab/render/run_input.hpp"
#include "debrislab/render/sequences.hpp"
#include "debrislab/render/synthetic.hpp"
#include "debrislab/sim/error.hpp"
#include "debrislab/sim/flume.hpp"
#include "debrislab/sim/run_file.hpp"

using namespace debrislab;

namespace {

const std::filesystem::path scratch =
    std::filesystem::path(DEBRISLAB_BINARY_DIR) / "Testing" / "Temporary" / "render_run";

runfile::Frame to_frame(const render::ParticleSet& set) {
  runfile::Frame frame;
  frame.time = set.time;
  for (const auto& p : set.position) {
    frame.position.push_back({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
  }
  frame.velocity.assign(frame.position.size(), {0.0f, 0.0f, 0.0f});
  frame.angular_velocity.assign(frame.position.size(), {0.0f, 0.0f, 0.0f});
  return frame;
}

/// A small run: 200 spheres, regular frames at 0, 0.5, 1, 2 s, four high-speed frames, the gate removed at 0.
/// Without `with_flume` its parameters have no flume geometry (a generic run's file).
std::string write_small_run(bool with_flume = true) {
  std::filesystem::create_directories(scratch);
  const std::string path = (scratch / (with_flume ? "small.h5" : "generic.h5")).string();
  const render::FlumeGeometry lab = render::synthetic::paper_flume();
  runfile::Header header;
  header.code_version = "test";
  header.scene_path = "test";
  header.scene_text = "synthetic";
  if (with_flume) header.parameters = lab.parameters();
  header.parameters["start_angle_deg"] = 50.0;
  header.labels = {{"title", "group 5: even, 50 deg"}};
  const render::FacetSet flume = render::synthetic::lab_flume(lab, true);
  runfile::Facets facets;
  facets.group_names = flume.group_names;
  for (std::size_t t = 0; t < flume.triangles.size(); ++t) {
    facets.vertices.push_back(flume.triangles[t]);
    facets.group.push_back(flume.group[t]);
    facets.wall.push_back(0);
    // The gate is the last two triangles lab_flume adds.
    facets.removal_time.push_back(t + 2 >= flume.triangles.size() ? 0.0 : HUGE_VAL);
  }
  const render::ParticleSet bin = render::synthetic::bin_fill(lab, 200, 0.01, 0.05, 1);
  runfile::Particles particles;
  particles.radius = bin.radius;
  particles.density.assign(bin.radius.size(), 2650.0);
  particles.group.assign(bin.radius.size(), 0);
  particles.size_class.assign(bin.radius.size(), -1);
  particles.group_names = {"debris"};
  runfile::Writer writer(path, header, particles, facets);
  writer.append_frame(runfile::Stream::regular, to_frame(bin));
  for (double time : {0.5, 1.0, 2.0}) {
    render::ParticleSet set =
        render::synthetic::chute_flow(lab, 200, 0.5 * time, 1.4 * time + 0.6, 0.01, 0.05, 1, time);
    set.radius = bin.radius;
    writer.append_frame(runfile::Stream::regular, to_frame(set));
  }
  for (int k = 0; k < 4; ++k) {
    render::ParticleSet set =
        render::synthetic::chute_flow(lab, 200, 0.1, 0.8 + 0.05 * k, 0.01, 0.05, 1, k / 179.0);
    set.radius = bin.radius;
    writer.append_frame(runfile::Stream::highspeed, to_frame(set));
  }
  return path;
}

bool is_png_of(const std::string& path, int width, int height) {
  const render::Image image = render::read_png(path);
  return image.width == width && image.height == height;
}

}  // namespace

TEST_CASE("the flume's geometry goes into a run file's parameters and back, and a part of it is refused",
          "[render][run]") {
  const render::FlumeGeometry lab = render::synthetic::paper_flume();
  const auto parameters = lab.parameters();
  CHECK(render::FlumeGeometry::from_parameters(parameters, "run.h5").parameters() == parameters);
  // What the lab writes into its run files holds all of it.
  const auto written = sim::flume_parameters(sim::LabScene{});
  for (const auto& [key, value] : parameters) {
    INFO(key);
    REQUIRE(written.contains(key));
    CHECK(written.at(key) == value);
  }
  CHECK(lab.outlet[0] == -lab.crest_half_width);
  CHECK(lab.outlet[1] == lab.chute_centre_y);
  auto partial = parameters;
  partial.erase("knee_z");
  CHECK_THROWS_WITH(render::FlumeGeometry::from_parameters(partial, "run.h5"),
                    Catch::Contains("run.h5") && Catch::Contains("'knee_z'"));

  // A run that is not a lab run has no flume: its views are framed on what they show, and the lab's own
  // figures say why they cannot be drawn.
  const render::RunInput generic(write_small_run(false));
  CHECK(generic.lab() == nullptr);
  CHECK_THROWS_WITH(generic.flume(),
                    Catch::Contains("generic.h5") && Catch::Contains("not a run of a lab scene"));
  render::Renderer renderer(render::GlBackend::egl);
  const render::Image side = renderer.render_view(generic.particles_at(1.0), generic.facets_at(1.0), nullptr,
                                                  render::View::side, render::SceneStyle{}, {160, 90});
  CHECK(side.width == 160);
}

TEST_CASE("a run file becomes frame sets, a high-speed sequence and deposit figures", "[render][run]") {
  const std::string path = write_small_run();
  const render::RunInput run(path);
  CHECK(run.caption() == "group 5: even, 50 deg");
  REQUIRE(run.lab() != nullptr);
  CHECK(run.lab()->start_angle_deg == 50.0);
  REQUIRE(run.frame_times(render::FrameStream::regular).size() == 4);
  CHECK(run.particles_at(1.0).time == 1.0);
  // A time with no frame is refused, never shown by a neighbouring frame.
  CHECK_THROWS_WITH(run.particles_at(0.9), Catch::Contains("no frame at t = 0.9 s") &&
                                               Catch::Contains("regular frames at 0.5 and 1 s"));
  const std::size_t all_walls = run.facets_at(-1.0).triangles.size();
  CHECK(run.facets_at(0.5).triangles.size() == all_walls - 2);  // the gate is gone after release

  render::Renderer renderer(render::GlBackend::egl);
  const render::ImageSize size{240, 135};
  const std::string out = (scratch / "figures").string();
  std::filesystem::remove_all(out);
  const auto frames = render::write_frame_set(renderer, run, render::View::highspeed, {0.5, 1.0, 1.0}, out,
                                              "highspeed", render::SceneStyle{}, size);
  // Named by the frame's time, drawn once however often it is asked for.
  REQUIRE(frames.files.size() == 2);
  CHECK(std::filesystem::path(frames.files[0]).filename() == "highspeed_t0500ms.png");
  CHECK(std::filesystem::path(frames.files[1]).filename() == "highspeed_t1000ms.png");
  for (const auto& file : frames.files) CHECK(is_png_of(file, 240, 135));

  const auto sequence = render::write_highspeed_sequence(renderer, run, out, render::SceneStyle{}, size);
  REQUIRE(sequence.files.size() == 5);  // four frames and the animation
  CHECK(std::filesystem::path(sequence.files[3]).filename() == "highspeed_00003.png");
  CHECK(std::filesystem::path(sequence.files[4]).filename() == "highspeed.apng.png");
  CHECK(is_png_of(sequence.files[4], 240, 135));

  const auto setup = render::write_setup_figures(renderer, run, out, render::SceneStyle{}, size);
  CHECK(setup.files.size() == 2);
  const auto deposit = render::write_final_deposit(renderer, run, out, render::SceneStyle{}, size);
  REQUIRE(deposit.files.size() == 2);
  CHECK(is_png_of(deposit.files[1], 240, 135));
}

TEST_CASE("a missing run file is an input error naming it", "[render][run]") {
  try {
    render::RunInput run("/nonexistent/run.h5");
    FAIL("opened a missing run file");
  } catch (const InputError& error) {
    CHECK(std::string(error.what()).find("/nonexistent/run.h5") != std::string::npos);
  }
}
