// SPDX-License-Identifier: Apache-2.0
#pragma once
// A campaign's [vary] entries (campaign_vary.cpp): internal to the io floor.
#include <cstdint>
#include <string>
#include <string_view>
#include <toml++/toml.h>

#include "epclutch/sim/sampler.hpp"

namespace epclutch::io::detail {

inline long line_of(const toml::node& n) { return static_cast<long>(n.source().begin.line); }
inline long column_of(const toml::node& n) { return static_cast<long>(n.source().begin.column); }

//! FNV-1a of `s` continuing `h` (start: 0xcbf29ce484222325): the fingerprints of campaigns and tunings.
inline std::uint64_t fnv1a(std::uint64_t h, std::string_view s) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

//! One [vary] entry: a distribution (uniform, normal, log-normal, with bounds) or a list of values,
//! of a number or an array; InputError naming the file, line and key.
sim::VariedKey read_varied(const std::string& file, const std::string& key, const toml::node& node);

}  // namespace epclutch::io::detail
