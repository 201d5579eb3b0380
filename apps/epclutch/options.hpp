// SPDX-License-Identifier: Apache-2.0
#pragma once
// The values of the command line's options, parsed strictly: InputError (exit 2) naming the
// option, never a clamp or a truncation. Kept apart from the commands so that the fuzz build
// (tests/fuzz/fuzz_options.cpp) exercises them without the simulation.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace epclutch::cli {

//! "a,b,c" (or "[a,b,c]") into finite doubles, "" into none; InputError naming the option otherwise.
std::vector<double> parse_numbers(const std::string& option, const std::string& text);

//! --seed: an integer from 0 to 2^63 - 1 (simulation.seed's range); none when not given.
std::optional<std::uint64_t> parse_seed(const std::optional<std::string>& text);

//! --window T0,T1 with T0 < T1; the whole time axis when empty.
std::pair<double, double> parse_window(const std::string& text);

}  // namespace epclutch::cli
