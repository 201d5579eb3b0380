// SPDX-License-Identifier: Apache-2.0
// epclutch keys: every key of a scenario file with its type or unit, range and meaning (the
// schema the reader and the writer use; docs/scenario-keys.md is this output).

#include <fmt/core.h>

#include <memory>

#include "commands.hpp"
#include "epclutch/io/scenario.hpp"

namespace epclutch::cli {

std::function<int()> register_keys(CLI::App& app) {
  CLI::App* c = app.add_subcommand("keys", "List every scenario key with its unit, range and meaning (markdown)");
  auto kind = std::make_shared<std::string>();
  c->add_option("kind", *kind, "Only the keys of one kind: observer.KIND or controller.KIND (e.g. observer.ekf)");
  return [c, kind]() -> int {
    if (!c->parsed()) return -1;
    fmt::print("{}", kind->empty() ? io::scenario_keys_markdown() : io::scenario_kind_keys_markdown(*kind));
    return 0;
  };
}

}  // namespace epclutch::cli
