// The debrislab command line. Exit codes: 0 done, 1 the run failed (RunError), 2 bad input (InputError and
// command-line errors), 128 + N stopped by signal N (SIGINT 130, SIGTERM 143) with its run resumable.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <omp.h>
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "debrislab/sim/error.hpp"
#include "openmp_environment.hpp"

// docs/rendering.md: the renderer provides a no-op glxewInit() in this executable (ENABLE_EXPORTS is on).

namespace {

constexpr int exit_run_failed = 1;
constexpr int exit_bad_input = 2;

}  // namespace

int main(int argc, char** argv) {
  using namespace debrislab;
  app::adopt_wait_policy(argv);
  CLI::App app{
      "debrislab: a headless virtual laboratory for dry landslide-debris flow (DEM), reproducing the chute "
      "experiments of Zhang et al.",
      "debrislab"};
  app.require_subcommand(1);
  app.fallthrough();
  app.set_version_flag("--version", "debrislab " DEBRISLAB_VERSION " (git " DEBRISLAB_GIT_REVISION ")");

  app::GlobalOptions global;
  app.add_option("--threads", global.threads, "OpenMP threads for the work (0: OpenMP's default)")
      ->check(CLI::Range(0, 1024));
  app.add_flag("--quiet", global.quiet,
               "no progress and no summaries (errors and warnings still go to stderr; --json output stays)");
  // Runs after parsing, before any subcommand's callback.
  app.parse_complete_callback([&global] {
    if (global.threads > 0) omp_set_num_threads(global.threads);
  });

  app::add_check_command(app, global);
  app::add_simulate_command(app, global);
  app::add_render_command(app, global);
  app::add_report_command(app, global);
  app::add_lab_command(app, global);
  app::add_demo_command(app, global);
  app::add_sweep_command(app, global);
  app::add_export_command(app, global);

  try {
    // A first argument that is neither an option nor a subcommand: name the closest subcommand.
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        names.push_back(sub->get_name());
      }
      if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
        throw InputError(fmt::format("'{}' is not a subcommand of debrislab (they are {}){}", argv[1],
                                     fmt::join(names, ", "), app::did_you_mean(argv[1], names)));
      }
    }
    app.parse(argc, argv);
  } catch (const CLI::ExtrasError& error) {
    // An option that the command does not have: name the closest one it has (or the program's).
    const CLI::App* command = &app;
    for (const CLI::App* sub : app.get_subcommands()) command = sub;
    std::vector<std::string> names;
    for (const CLI::App* owner : {static_cast<const CLI::App*>(&app), command}) {
      for (const CLI::Option* option : owner->get_options()) {
        for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
      }
    }
    for (int k = 1; k < argc; ++k) {
      const std::string given = std::string(argv[k]).substr(0, std::string(argv[k]).find('='));
      if (given.rfind("--", 0) != 0 || std::find(names.begin(), names.end(), given) != names.end()) continue;
      fmt::print(stderr, "debrislab: error: {}: unknown option {}{}\n",
                 command == &app ? std::string("debrislab") : command->get_name(), given,
                 app::did_you_mean(given, names));
      return exit_bad_input;
    }
    return app.exit(error) == 0 ? 0 : exit_bad_input;
  } catch (const CLI::ParseError& error) {
    // --help and --version arrive here as "errors" with exit code 0.
    return app.exit(error) == 0 ? 0 : exit_bad_input;
  } catch (const InputError& error) {
    fmt::print(stderr, "debrislab: error: {}\n", error.what());
    return exit_bad_input;
  } catch (const RunError& error) {
    fmt::print(stderr, "debrislab: run failed: {}\n", error.what());
    return exit_run_failed;
  } catch (const std::filesystem::filesystem_error& error) {
    // An output folder that cannot be made or written (missing parent, a file in the way, no permission).
    fmt::print(stderr, "debrislab: error: {}: {}: expected a folder debrislab can create and write to\n",
               error.path1().string(), error.code().message());
    return exit_bad_input;
  } catch (const Interrupted& stop) {
    fmt::print(stderr, "\ndebrislab: {}\n", stop.what());
    return 128 + stop.signal();
  } catch (const std::exception& error) {
    fmt::print(stderr, "debrislab: run failed (internal error): {}\n", error.what());
    return exit_run_failed;
  }
  return 0;
}
