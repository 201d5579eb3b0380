// SPDX-License-Identifier: Apache-2.0
// The [controller] table: the kind it names and that kind's own keys, read by the kind's schema
// (kinds/), into the scenario's controller parameters.
#include "controller_kinds.hpp"
#include "observer_table.hpp"

namespace epclutch::io {

void detail::read_controller(Reader r, Scenario& s) {
  s.config.controller = schema::read_kind<control::ControllerParams>(std::move(r), s, schema::blocks("controller"));
}

}  // namespace epclutch::io
