// SPDX-License-Identifier: Apache-2.0
#pragma once
// The text of a CSV cell and what a log's columns measure: internal to the io floor
// (csv_tokenizer.cpp, csv.cpp).
#include <optional>
#include <string_view>

#include "epclutch/io/csv.hpp"

namespace epclutch::io::detail {
//! `s` without its leading spaces and tabs and its trailing spaces, tabs and carriage return.
std::string_view trim(std::string_view s);
//! What a LOG.csv column measures (none for a name that is not LOG.csv's).
std::optional<UnitKind> column_kind(std::string_view name);
//! "a length", "a voltage", ...
const char* kind_name(UnitKind k);
}  // namespace epclutch::io::detail
