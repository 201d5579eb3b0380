// Strict CSV: each kind of bad log gives an InputError naming file, line and column.
#include <gtest/gtest.h>

#include "epclutch/io/csv.hpp"
#include "epclutch/io/errors.hpp"

using namespace epclutch;
using io::InputError;

namespace {
// The error raised by parsing `text` as commands.
InputError commands_error(const std::string& text) {
  try {
    io::commands_from_csv(io::parse_csv(text, "log.csv"));
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return InputError("", 0, 0, "", "");
}
}  // namespace

TEST(Csv, ReadsDutiesAndSwitchedCommands) {
  const auto d = io::commands_from_csv(io::parse_csv("t_s,u_supply,u_exhaust\n0,0.5,0\n0.001,0,1\n", "c.csv"));
  EXPECT_EQ(d.duties.size(), 2u);
  EXPECT_DOUBLE_EQ(d.period, 0.001);
  EXPECT_FALSE(d.is_switched());
  EXPECT_EQ(d.duties[0].supply, 0.5);
  const auto u = io::commands_from_csv(io::parse_csv("t_s,u\r\n0,1\r\n0.001,-1\r\n0.002,0\r\n", "c.csv"));
  EXPECT_TRUE(u.is_switched());
  EXPECT_EQ(u.duties[1].exhaust, 1.0);
  EXPECT_EQ(u.end(), 0.003);
}

TEST(Csv, MissingColumn) {
  const auto e = commands_error("t_s,u_supply\n0,1\n0.001,0\n");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.key(), "u_exhaust");
}

TEST(Csv, NonNumericCell) {
  const auto e = commands_error("t_s,u\n0,1\n0.001,open\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.key(), "u");
  EXPECT_NE(std::string(e.what()).find("log.csv:3"), std::string::npos);
}

TEST(Csv, NaNAndInfinity) {
  EXPECT_EQ(commands_error("t_s,u\n0,1\n0.001,nan\n").line(), 3);
  EXPECT_EQ(commands_error("t_s,u\n0,1\ninf,0\n").line(), 3);
}

TEST(Csv, NonIncreasingAndDuplicatedTime) {
  EXPECT_EQ(commands_error("t_s,u\n0,1\n0.002,0\n0.001,0\n").line(), 4);
  const auto e = commands_error("t_s,u\n0,1\n0.001,0\n0.001,0\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.message().find("duplicated"), std::string::npos);
}

TEST(Csv, IrregularTime) {
  const auto e = commands_error("t_s,u\n0,1\n0.001,0\n0.0025,0\n");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.message().find("irregular"), std::string::npos);
}

TEST(Csv, RaggedRowEmptyFileEmptyLineBadBytes) {
  EXPECT_EQ(commands_error("t_s,u\n0,1,3\n").line(), 2);
  EXPECT_EQ(commands_error("").line(), 1);
  EXPECT_EQ(commands_error("t_s,u\n").line(), 2);
  EXPECT_EQ(commands_error("t_s,u\n0,1\n\n0.002,0\n").line(), 3);
  EXPECT_EQ(commands_error("t_s,u\n0,1\n0.001,\xff\xfe\n").line(), 3);
  EXPECT_EQ(commands_error("t_s,\xc3\x28\n0,1\n").line(), 1);
}

TEST(Csv, OutOfRangeCommands) {
  EXPECT_EQ(commands_error("t_s,u\n0,1\n0.001,2\n").key(), "u");
  const auto e = commands_error("t_s,u_supply,u_exhaust\n0,1.5,0\n0.001,0,0\n");
  EXPECT_EQ(e.key(), "u_supply");
  EXPECT_EQ(e.line(), 2);
}
