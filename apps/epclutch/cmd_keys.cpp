// epclutch keys: every key of a scenario file with its type or unit, range and meaning (the
// schema the reader and the writer use; docs/scenario-keys.md is this output).

#include <fmt/core.h>

#include "commands.hpp"
#include "epclutch/io/scenario.hpp"

namespace epclutch::cli {

std::function<int()> register_keys(CLI::App& app) {
  CLI::App* c = app.add_subcommand("keys", "List every scenario key with its unit, range and meaning (markdown)");
  return [c]() -> int {
    if (!c->parsed()) return -1;
    fmt::print("{}", io::scenario_keys_markdown());
    return 0;
  };
}

}  // namespace epclutch::cli
