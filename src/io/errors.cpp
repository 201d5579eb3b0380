// SPDX-License-Identifier: Apache-2.0
#include "epclutch/io/errors.hpp"
#include "epclutch/io/terminal.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace epclutch::io {

std::string engineering(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : v < 0 ? "-inf" : "nan";
  if (v == 0.0) return "0";
  const double a = std::abs(v);
  int e3 = static_cast<int>(std::floor(std::log10(a) / 3.0)) * 3;
  if (a >= 0.01 && a < 1e4) e3 = 0;  // 0.025 and 2500 as they are
  double m = v / std::pow(10.0, e3);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", m);
  if (e3 != 0 && std::abs(std::strtod(buf, nullptr)) >= 1000.0) {  // 999.99 rounded up
    e3 += 3;
    m = v / std::pow(10.0, e3);
    std::snprintf(buf, sizeof buf, "%.4g", m);
  }
  std::string s = buf;
  if (e3 != 0) s += "e" + std::to_string(e3);
  return s;
}

std::string echo(std::string_view text, std::size_t max) {
  std::string out;
  for (const char ch : text.substr(0, max)) {
    const auto u = static_cast<unsigned char>(ch);
    if (u >= 0x20 && u != 0x7f) {
      out += ch;
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    }
  }
  if (text.size() > max) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

namespace {
std::string format(const std::string& file, long line, long column, const std::string& key, const std::string& message) {
  std::string s = file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  s += ": ";
  if (!key.empty()) s += echo(key, 80) + ": ";  // a key may be the user's text (--set, an option's value)
  s += message;
  return s;
}
}  // namespace

InputError::InputError(std::string file, long line, long column, std::string key, const std::string& message)
    : std::runtime_error(format(file, line, column, key, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_(std::move(key)),
      message_(message) {}

}  // namespace epclutch::io

namespace epclutch::io {

std::string terminal_safe(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  static constexpr char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else if (c == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) >= 0x80 && static_cast<unsigned char>(s[i + 1]) <= 0x9f) {
      const auto d = static_cast<unsigned char>(s[++i]);
      out += "\\u00";
      out += kHex[d >> 4];
      out += kHex[d & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace epclutch::io
