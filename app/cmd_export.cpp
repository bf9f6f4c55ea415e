// debrislab export: one state of a run file for other tools.
//
//   debrislab export RUN.h5 [--time T] --format lammps|vtp|csv -o FILE [--walls PREFIX]
//
// Writes the frame at time T (the run's last frame without --time) as a LAMMPS data file (read_data in
// LIGGGHTS or LAMMPS, units si), VTK PolyData or CSV, and with --walls the walls present then as binary STL,
// one PREFIX-GROUP.stl per facet group (fix mesh/surface in LIGGGHTS).
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "debrislab/render/export.hpp"
#include "debrislab/sim/error.hpp"

namespace debrislab::app {

namespace {

struct ExportOptions {
  std::string run;
  std::optional<double> time;
  std::string format;
  std::string output;
  std::string walls;
  bool json = false;
};

void run_export(const ExportOptions& options, const GlobalOptions& global) {
  const auto format = render::parse_export_format(options.format);
  if (!format) {
    throw InputError(
        fmt::format("--format '{}': expected lammps (a LAMMPS/LIGGGHTS data file), vtp (VTK PolyData) or csv",
                    options.format));
  }
  // The output's folder first, made as the other commands make theirs (one that cannot be is bad input).
  if (const auto folder = std::filesystem::path(options.output).parent_path(); !folder.empty())
    std::filesystem::create_directories(folder);
  const render::ExportedState state =
      render::export_state(options.run, options.time, *format, options.output);
  std::vector<std::string> walls;
  if (!options.walls.empty()) walls = render::export_walls(options.run, state.time, options.walls);
  if (options.json) {
    nlohmann::json summary = {{"run", options.run},
                              {"time_s", state.time},
                              {"stream", state.stream},
                              {"format", options.format},
                              {"output", options.output},
                              {"particles", state.particles},
                              {"left_out_lost", state.left_out},
                              {"walls", walls}};
    fmt::print("{}\n", summary.dump());
    return;
  }
  if (global.quiet) return;
  fmt::print("exported        {} spheres at t = {:.6g} s ({} frame) to {}\n", state.particles, state.time,
             state.stream, options.output);
  if (state.left_out > 0) {
    fmt::print("left out        {} spheres the run had deleted as lost by then\n", state.left_out);
  }
  for (const std::string& path : walls) fmt::print("walls           {}\n", path);
}

}  // namespace

void add_export_command(CLI::App& parent, const GlobalOptions& global) {
  CLI::App* command = parent.add_subcommand(
      "export",
      "Write one state of a run file for other tools: a LAMMPS/LIGGGHTS data file, VTK PolyData or CSV, and "
      "the walls as STL");
  auto options = std::make_shared<ExportOptions>();
  command->add_option("run", options->run, "run file (.h5)")->required();
  command->add_option(
      "--time", options->time,
      "time of a frame of the run [s] (regular or high-speed stream; default: the last frame)");
  command->add_option("--format", options->format, "lammps, vtp or csv")->required();
  command->add_option("-o,--output", options->output, "file to write")->required();
  command->add_option("--walls", options->walls,
                      "also write the walls present then, one binary STL per facet group: PREFIX-GROUP.stl");
  command->add_flag("--json", options->json, "print what was written as one JSON object on stdout");
  command->callback([options, &global] { run_export(*options, global); });
}

}  // namespace debrislab::app
