#pragma once
// A size in bytes for the messages ("1.2 GB"): internal to the app floor.
#include <string>

namespace epclutch::app::detail {
std::string bytes(double b);
}  // namespace epclutch::app::detail
