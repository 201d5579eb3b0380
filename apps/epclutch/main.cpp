// SPDX-License-Identifier: Apache-2.0
// epclutch: the command-line front of the toolkit (CONTRACT.md).
// Exit codes: 0 success, 2 bad input (file, line, key named), 1 internal failure.

#include <fmt/core.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "epclutch/io/terminal.hpp"
#include "commands.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"

namespace {
//! The edit distance of two words (insertions, deletions, substitutions).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

//! "unknown subcommand 'simulat' (did you mean 'simulate'?)" for a first word that is no
//! subcommand; empty when it is one (or an option).
std::string unknown_subcommand(const CLI::App& app, const char* word) {
  if (word == nullptr || word[0] == '-' || word[0] == '\0') return "";
  std::string names, best;
  std::size_t best_d = 1000;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    const std::string& n = sub->get_name();
    if (n == word) return "";
    names += (names.empty() ? "" : ", ") + n;
    const std::size_t d = edit_distance(word, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  std::string msg = "unknown subcommand '" + epclutch::io::echo(word) + "'";
  if (best_d <= std::max<std::size_t>(2, std::strlen(word) / 3)) msg += " (did you mean '" + best + "'?)";
  return msg + "; the subcommands are " + names;
}
}  // namespace

int main(int argc, char** argv) {
  epclutch::io::install_interrupt_cleanup();  // Ctrl-C leaves no partial output behind
  CLI::App app{"epclutch: electropneumatic clutch actuator model, switched control, adaptive observers, load fit"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("epclutch ") + EPCLUTCH_VERSION);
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
      epclutch::cli::register_tune(app),
      epclutch::cli::register_compare(app),
      epclutch::cli::register_report(app),
      epclutch::cli::register_ecu_config(app),
  };
  if (const std::string unknown = argc > 1 ? unknown_subcommand(app, argv[1]) : ""; !unknown.empty()) {
    fmt::print(stderr, "epclutch: {}\n", unknown);
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "epclutch: {}\n", epclutch::io::terminal_safe(e.what()));
    return 2;
  }
  try {
    for (auto& act : actions) {
      const int rc = act();
      if (rc >= 0) return rc;
    }
  } catch (const epclutch::io::InputError& e) {
    fmt::print(stderr, "epclutch: {}\n", epclutch::io::terminal_safe(e.what()));
    return 2;
  } catch (const epclutch::io::SimulationFailure& e) {
    fmt::print(stderr, "epclutch: {}\n", epclutch::io::terminal_safe(e.what()));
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
