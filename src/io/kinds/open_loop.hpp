// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of [controller] kind = "open-loop": the file of recorded valve commands.
#include <filesystem>

#include "epclutch/control/open_loop.hpp"
#include "epclutch/io/csv.hpp"
#include "../kind_schema.hpp"

namespace epclutch::io::schema {

template <>
struct KindSchema<control::OpenLoopParams> {
  static const KeyBlock& commands() {
    static const KeyBlock b{"open-loop commands", {{"commands", "file", "-", "COMMANDS.csv (t_s,u_supply,u_exhaust or t_s,u), required"}}};
    return b;
  }
  static std::vector<const KeyBlock*> blocks() { return {&commands()}; }
  static void read(detail::Reader& r, Scenario& s, control::OpenLoopParams& p) {
    const auto file = r.string("commands");
    if (!file) r.fail("kind", "open-loop needs commands = \"COMMANDS.csv\"");
    s.commands_file = r.context().dir / *file;
    if (!std::filesystem::exists(s.commands_file)) r.fail("commands", "file not found: " + s.commands_file.string());
    p.commands = read_commands(s.commands_file);
  }
  static void write(const Lines& w, const WriteContext& c, const control::OpenLoopParams&) { w.ks("commands", c.commands_name); }
};

}  // namespace epclutch::io::schema
