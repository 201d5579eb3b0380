// SPDX-License-Identifier: Apache-2.0
#pragma once
// The schema of [controller] kind = "none": no keys.
#include "epclutch/control/controllers.hpp"
#include "../kind_schema.hpp"

namespace epclutch::io::schema {

template <>
struct KindSchema<control::NoControllerParams> {
  static std::vector<const KeyBlock*> blocks() { return {}; }
  static void read(detail::Reader&, Scenario&, control::NoControllerParams&) {}
  static void write(const Lines&, const WriteContext&, const control::NoControllerParams&) {}
};

}  // namespace epclutch::io::schema
