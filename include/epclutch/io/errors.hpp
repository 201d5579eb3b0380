#pragma once
//! Bad input (exit code 2): every message names the file, the line (and column where known) and
//! the key. The io floor is the only one that throws it.

#include <stdexcept>
#include <string>

namespace epclutch::io {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, long line, long column, std::string key, const std::string& message);
  const std::string& file() const noexcept { return file_; }
  long line() const noexcept { return line_; }
  long column() const noexcept { return column_; }
  const std::string& key() const noexcept { return key_; }
  const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  long line_, column_;
  std::string key_, message_;
};

//! A run that stopped on numerical trouble (exit code 1): time, state and the likely cause.
class SimulationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace epclutch::io
