// SPDX-License-Identifier: Apache-2.0
#include "toml_reader.hpp"

namespace epclutch::io::detail {

toml::table parse_toml(const std::string& text, const std::string& file) {
  try {
    return toml::parse(std::string_view(text), std::string_view(file));
  } catch (const toml::parse_error& e) {
    throw InputError(file, static_cast<long>(e.source().begin.line), static_cast<long>(e.source().begin.column), "",
                     std::string(e.description()));
  }
}

bool read_bounded_file(std::istream& in, std::size_t limit, std::string& text) {
  text.clear();
  char block[1 << 16];
  while (in.read(block, sizeof block) || in.gcount() > 0) {
    text.append(block, static_cast<std::size_t>(in.gcount()));
    if (text.size() > limit) return false;
  }
  return true;
}

void apply_override(toml::table& root, const std::string& kv, Context& ctx) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set", 0, 0, kv, "expected KEY=VALUE");
  const std::string key = kv.substr(0, eq);
  const std::string value = kv.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& p : parts) {
    if (p.empty()) throw InputError("--set", 0, 0, key, "empty component in the key");
  }
  toml::table parsed;
  try {
    const std::string doc = "v = " + value;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    // one list syntax everywhere: a,b,c is the array [a,b,c] as in the options (--theta0 a,b,c)
    bool list = value.find(',') != std::string::npos;
    if (list) {
      try {
        const std::string doc = "v = [" + value + "]";
        parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
      } catch (const toml::parse_error&) {
        list = false;
      }
    }
    if (!list) {
      parsed = toml::table{};
      parsed.insert_or_assign("v", value);  // a bare word: a string (controller.kind=local)
    }
  }
  if (parsed.size() != 1 || !parsed.contains("v")) throw InputError("--set", 0, 0, key, "value must be one TOML value");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (n == nullptr) {
      t->insert_or_assign(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table()) throw InputError("--set", 0, 0, key, "'" + parts[i] + "' is not a table");
    t = n->as_table();
  }
  parsed.get("v")->visit([&](auto&& node) { t->insert_or_assign(parts.back(), std::move(node)); });
  ctx.overridden.insert(key);
}

}  // namespace epclutch::io::detail
