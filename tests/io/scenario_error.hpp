// SPDX-License-Identifier: Apache-2.0
#pragma once
// The InputError a scenario text raises (a test failure when it raises none).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "epclutch/app/commands.hpp"
#include "epclutch/io/errors.hpp"

inline epclutch::io::InputError scenario_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    epclutch::app::parse_scenario(text, "s.toml", sets);
  } catch (const epclutch::io::InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return epclutch::io::InputError("", 0, 0, "", "");
}
