// SPDX-License-Identifier: Apache-2.0
#pragma once
// Shared by the app floor's files, internal to it: a size in bytes for the messages ("1.2 GB"),
// and the steps budget of a scenario.
#include <string>

#include "epclutch/io/scenario.hpp"

namespace epclutch::app::detail {
std::string bytes(double b);
//! The steps budget, before anything integrates (the plant probe included): InputError naming
//! plant.step_s when the run needs more than kMaxPlantSteps.
void check_steps(const io::Scenario& s);
}  // namespace epclutch::app::detail
