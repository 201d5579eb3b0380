// SPDX-License-Identifier: Apache-2.0
#include "options.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

#include "epclutch/io/errors.hpp"

namespace epclutch::cli {

std::vector<double> parse_numbers(const std::string& option, const std::string& text) {
  std::vector<double> v;
  if (text.empty()) return v;
  std::string_view s(text);
  if (s.size() >= 2 && s.front() == '[' && s.back() == ']') s = s.substr(1, s.size() - 2);
  while (true) {
    const auto comma = s.find(',');
    const std::string_view item = s.substr(0, comma);
    double x = 0.0;
    const auto r = std::from_chars(item.data(), item.data() + item.size(), x);
    if (item.empty() || r.ec != std::errc() || r.ptr != item.data() + item.size() || !std::isfinite(x)) {
      throw io::InputError(option, 0, 0, text, "expected a comma-separated list of finite numbers");
    }
    v.push_back(x);
    if (comma == std::string_view::npos) break;
    s = s.substr(comma + 1);
  }
  return v;
}

std::optional<std::uint64_t> parse_seed(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  const std::string& t = *text;
  std::int64_t v = -1;
  const auto res = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || res.ec != std::errc() || res.ptr != t.data() + t.size() || v < 0) {
    throw io::InputError("--seed", 0, 0, t, "must be an integer from 0 to 2^63 - 1 (9.223e18)");
  }
  return static_cast<std::uint64_t>(v);
}

std::pair<double, double> parse_window(const std::string& text) {
  if (text.empty()) return {-1e300, 1e300};
  const auto w = parse_numbers("--window", text);
  if (w.size() != 2 || !(w[1] > w[0])) throw io::InputError("--window", 0, 0, text, "expected T0,T1 with T0 < T1");
  return {w[0], w[1]};
}

}  // namespace epclutch::cli
