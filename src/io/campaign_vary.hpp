#pragma once
// A campaign's [vary] entries (campaign_vary.cpp): internal to the io floor.
#include <string>
#include <toml++/toml.h>

#include "epclutch/sim/sampler.hpp"

namespace epclutch::io::detail {

inline long line_of(const toml::node& n) { return static_cast<long>(n.source().begin.line); }
inline long column_of(const toml::node& n) { return static_cast<long>(n.source().begin.column); }

//! One [vary] entry: a distribution (uniform, normal, log-normal, with bounds) or a list of values,
//! of a number or an array; InputError naming the file, line and key.
sim::VariedKey read_varied(const std::string& file, const std::string& key, const toml::node& node);

}  // namespace epclutch::io::detail
