// SPDX-License-Identifier: Apache-2.0
// epclutch compare RUN_A RUN_B [RUN...] [--json]: the runs' metrics side by side (ratios to the
// first), the physical floor, the thesis's figures where a run is a thesis experiment unchanged,
// and the scenario keys that differ.

#include <fmt/core.h>

#include <memory>

#include "commands.hpp"
#include "epclutch/app/compare.hpp"

namespace epclutch::cli {

std::function<int()> register_compare(CLI::App& app) {
  struct Args {
    std::vector<std::filesystem::path> runs;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("compare", "Compare runs: metrics side by side, the floor, the thesis's figures, the scenario diff");
  c->add_option("runs", a->runs, "Run folders (the --out of simulate, replay, observe or identify), two or more")->required();
  c->add_flag("--json", a->json, "Print JSON");
  return [a, c]() -> int {
    if (!c->parsed()) return -1;
    const auto cmp = app::compare_runs(a->runs);
    fmt::print("{}", a->json ? app::to_json(cmp.record()) + "\n" : cmp.text());
    return 0;
  };
}

}  // namespace epclutch::cli
