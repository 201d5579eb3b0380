// SPDX-License-Identifier: Apache-2.0
#pragma once
// The [requirements] table: the requirement every reference step is judged against (reach time,
// by step size where given, the steady-state band of [metrics], overshoot, valve openings per
// step and per second, pressure error; which steps are judged). The defaults are 2.2.1. Internal
// to the io floor.

#include <ostream>
#include <span>

#include "epclutch/io/scenario.hpp"
#include "schema.hpp"

namespace epclutch::io::schema {

std::span<const NumberKey<sim::MetricsSettings>> requirement_numbers();
std::span<const FlagKey<sim::MetricsSettings>> requirement_flags();
//! Rows of the key table: reach_time_by_step, the flags, the numbers.
std::vector<Row> requirement_rows();

void read_requirements(detail::Reader r, Scenario& s);
void write_requirements_table(std::ostream& o, const Scenario& s);

}  // namespace epclutch::io::schema
