// epclutch: the command-line front of the toolkit (CONTRACT.md).
// Exit codes: 0 success, 2 bad input (file, line, key named), 1 internal failure.

#include <fmt/core.h>

#include <filesystem>
#include <new>
#include <vector>

#include "commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"

int main(int argc, char** argv) {
  epclutch::io::install_interrupt_cleanup();  // Ctrl-C leaves no partial output behind
  CLI::App app{"epclutch: electropneumatic clutch actuator model, switched control, adaptive observers, load fit"};
  app.require_subcommand(1);
  std::vector<std::function<int()>> actions = {
      epclutch::cli::register_simulate(app),
      epclutch::cli::register_replay(app),
      epclutch::cli::register_load_curve(app),
      epclutch::cli::register_presets(app),
      epclutch::cli::register_keys(app),
      epclutch::cli::register_analyze(app),
      epclutch::cli::register_observe(app),
      epclutch::cli::register_bound(app),
      epclutch::cli::register_identify(app),
      epclutch::cli::register_campaign(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "epclutch: {}\n", e.what());
    return 2;
  }
  try {
    for (auto& act : actions) {
      const int rc = act();
      if (rc >= 0) return rc;
    }
  } catch (const epclutch::io::InputError& e) {
    fmt::print(stderr, "epclutch: {}\n", e.what());
    return 2;
  } catch (const epclutch::io::SimulationFailure& e) {
    fmt::print(stderr, "epclutch: {}\n", e.what());
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // a path the system refused (permissions, a vanished folder): the path and the reason
    fmt::print(stderr, "epclutch: {}: {}\n", e.path1().empty() ? std::string("file system") : e.path1().string(), e.code().message());
    return 1;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "epclutch: out of memory: the run or the log is too large for this machine's free memory; use a shorter "
                       "simulation.duration_s, --no-trace, or a shorter log\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "epclutch: internal error (please report it with the command): {}\n", e.what());
    return 1;
  }
  return 1;
}
