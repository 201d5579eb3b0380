// SPDX-License-Identifier: Apache-2.0
// epclutch ecu-config SCENARIO.toml [--out ecu_params.hpp] [--format cpp|json] [--namespace NAME]
// [--set KEY=VALUE]...: the ECU's configuration of the scenario (docs/ecu.md).

#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "epclutch/app/commands.hpp"
#include "epclutch/app/ecu_config.hpp"
#include "epclutch/io/errors.hpp"
#include "epclutch/io/atomic_file.hpp"

namespace epclutch::cli {
namespace {
bool is_identifier(const std::string& s) {
  if (s.empty() || (s[0] >= '0' && s[0] <= '9')) return false;
  for (const char ch : s) {
    if (!(ch == '_' || (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9'))) return false;
  }
  return true;
}
}  // namespace

std::function<int()> register_ecu_config(CLI::App& app) {
  struct Args {
    std::string scenario, out, format, name_space = "ecu_params";
    std::vector<std::string> sets;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("ecu-config",
                                   "Write a scenario's ECU configuration (estimator, controller, models, delays, limits, fault monitor) as a "
                                   "C++ header of constexpr structures for the ECU core, or as JSON");
  c->add_option("scenario", a->scenario, "Scenario TOML file, or the name of a shipped scenario")->required();
  c->add_option("-o,--out", a->out, "The file to write (replaced whole; the standard output without it)");
  c->add_option("--format", a->format, "cpp (the default; json where --out ends in .json) or json")->check(CLI::IsMember({"cpp", "json"}));
  c->add_option("--namespace", a->name_space, "The header's C++ namespace (default ecu_params)");
  c->add_option("-s,--set", a->sets, "Override a scenario key: KEY=VALUE (TOML value), repeatable");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    if (!is_identifier(a->name_space)) {
      throw io::InputError("--namespace", 0, 0, "namespace", fmt::format("'{}' is not a C++ identifier (letters, digits and _, not first a digit)", a->name_space));
    }
    const io::Scenario s = app::load_scenario(a->scenario, a->sets);
    app::EcuConfigOptions o;
    const bool json_file = std::filesystem::path(a->out).extension() == ".json";
    o.format = a->format == "json" || (a->format.empty() && json_file) ? app::EcuConfigFormat::Json : app::EcuConfigFormat::Cpp;
    o.name_space = a->name_space;
    o.scenario = std::filesystem::path(a->scenario).stem().string();
    o.generator = "epclutch " EPCLUTCH_VERSION;
    const std::string text = app::ecu_config(s, o);
    if (a->out.empty()) {
      fmt::print("{}", text);
      return 0;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(a->out, ec)) throw io::InputError("--out", 0, 0, a->out, "is a folder: give the file's name (ecu_params.hpp)");
    io::write_file_atomically(a->out, text);  // the whole file or none
    return 0;
  };
}

}  // namespace epclutch::cli
