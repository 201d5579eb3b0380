// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the command line. The input's lines are the arguments of one command line
// (at most 32). They go through CLI11 with options of every type the commands declare (a
// positional, repeatable --set, --seed as text, integer --partitions, number --step, a member
// check, flags) and then through the strict value parsers the commands use (numbers lists,
// --seed, --window). Anything but CLI::ParseError or io::InputError is a finding.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "../../apps/epclutch/options.hpp"
#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4096) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args{"epclutch"};
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && args.size() < 33;) args.push_back(line);

  CLI::App app{"fuzz"};
  app.require_subcommand(1);
  std::string file, method = "ballistic", window, theta;
  std::vector<std::string> sets;
  std::optional<std::string> seed;
  int partitions = 0;
  double step = 1e-4;
  bool force = false, quiet = false;
  CLI::App* c = app.add_subcommand("identify", "");
  c->add_option("log", file)->required();
  c->add_option("--method", method)->check(CLI::IsMember({"ballistic", "partitioned"}));
  c->add_option("--partitions", partitions);
  c->add_option("--step", step);
  c->add_option("--set", sets);
  c->add_option("--seed", seed);
  c->add_option("--window", window);
  c->add_option("--theta0", theta);
  c->add_flag("--force", force);
  c->add_flag("--quiet", quiet);
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError&) {
    return 0;
  }
  try {
    (void)epclutch::cli::parse_numbers("--theta0", theta);
  } catch (const epclutch::io::InputError&) {
  }
  try {
    (void)epclutch::cli::parse_seed(seed);
  } catch (const epclutch::io::InputError&) {
  }
  try {
    (void)epclutch::cli::parse_window(window);
  } catch (const epclutch::io::InputError&) {
  }
  for (const auto& a : args) {
    try {
      (void)epclutch::cli::parse_numbers("--theta0", a);
    } catch (const epclutch::io::InputError&) {
    }
    // each argument as every log option's value (quoted names, factors, offsets, gauges)
    try {
      (void)epclutch::io::parse_log_options({a}, {}, {}, {});
    } catch (const epclutch::io::InputError&) {
    }
    try {
      (void)epclutch::io::parse_log_options({}, {a}, {a}, {a});
    } catch (const epclutch::io::InputError&) {
    }
  }
  return 0;
}
