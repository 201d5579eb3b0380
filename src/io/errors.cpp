#include "epclutch/io/errors.hpp"

namespace epclutch::io {
namespace {
std::string format(const std::string& file, long line, long column, const std::string& key, const std::string& message) {
  std::string s = file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (column > 0) s += ":" + std::to_string(column);
  }
  s += ": ";
  if (!key.empty()) s += key + ": ";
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
