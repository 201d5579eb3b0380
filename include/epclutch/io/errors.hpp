// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Bad input (exit code 2): every message names the file, the line (and column where known) and
//! the key. The io floor is the only one that throws it.

#include <stdexcept>
#include <string>
#include <string_view>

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

//! A number as messages write ranges and limits: 4 significant digits, plain from 0.01 to 1e4,
//! engineering notation (exponents in steps of 3) beyond ("150e-6", "1e6", "9.223e18", "0.025").
std::string engineering(double v);

//! A user's text as a message echoes it: at most `max` characters, control bytes escaped, then
//! "... (N bytes)".
std::string echo(std::string_view text, std::size_t max = 60);

//! A run that stopped on numerical trouble (exit code 1): time, state and the likely cause.
class SimulationFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace epclutch::io
