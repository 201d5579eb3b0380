// SPDX-License-Identifier: Apache-2.0
#pragma once
// Blocks of [controller] keys that several kinds share, each described once.
#include "../kind_schema.hpp"

namespace epclutch::io::schema {

//! deadband_m: the production PD's and the switched controllers'.
inline const KeyBlock& deadband_block() {
  static const KeyBlock b{"the deadband", rows(deadband())};
  return b;
}

}  // namespace epclutch::io::schema
