// SPDX-License-Identifier: Apache-2.0
// The one CSV tokenizer (io/csv.hpp): logs, commands, references and runs.csv.
#include <string>
#include <string_view>
#include <vector>

#include "csv_text.hpp"
#include "epclutch/io/csv.hpp"

namespace epclutch::io {

std::string_view detail::trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

using detail::trim;

void split_csv_line(std::string_view line, std::vector<std::string_view>& cells, std::string& scratch) {
  cells.clear();
  if (line.find('"') == std::string_view::npos) {
    // no quotes (every numeric row): views into the line, no allocation
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return;
  }
  // RFC 4180: a field in quotes may hold commas, "" is a quote; the unquoted text goes into
  // `scratch`, reserved to the line's length so that the views into it stay valid
  scratch.clear();
  scratch.reserve(line.size());
  std::size_t i = 0;
  for (;;) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < line.size() && line[i] == '"') {
      const std::size_t from = scratch.size();
      for (++i; i < line.size(); ++i) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            scratch += '"';
            ++i;
          } else {
            ++i;
            break;
          }
        } else {
          scratch += line[i];
        }
      }
      cells.emplace_back(scratch.data() + from, scratch.size() - from);
      // after the closing quote: spaces, then the comma (anything else joins the field's text)
      const std::size_t comma = line.find(',', i);
      const std::string_view rest = trim(line.substr(i, comma == std::string_view::npos ? std::string_view::npos : comma - i));
      if (!rest.empty()) {
        scratch.append(rest);
        cells.back() = std::string_view(scratch.data() + from, scratch.size() - from);
      }
      if (comma == std::string_view::npos) break;
      i = comma + 1;
    } else {
      const std::size_t comma = line.find(',', i);
      cells.push_back(trim(line.substr(i, comma == std::string_view::npos ? std::string_view::npos : comma - i)));
      if (comma == std::string_view::npos) break;
      i = comma + 1;
    }
  }
}

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\n\r") == std::string_view::npos && (s.empty() || (s.front() != ' ' && s.back() != ' '))) return std::string(s);
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace epclutch::io
