#pragma once
// The text of a CSV cell: internal to the io floor (csv_tokenizer.cpp).
#include <string_view>

namespace epclutch::io::detail {
//! `s` without its leading spaces and tabs and its trailing spaces, tabs and carriage return.
std::string_view trim(std::string_view s);
}  // namespace epclutch::io::detail
