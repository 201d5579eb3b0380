// SPDX-License-Identifier: Apache-2.0
// Strict CSV: each kind of bad log gives an InputError naming file, line and column.
#include <fmt/core.h>
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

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

// Epoch time stamps (~1.8e9 s) carry ~2e-7 s of rounding each: a regular 1 ms log must be taken
// ("interval 0.001000 s, expected 0.001000 s" was the refusal), with its period from the span.
TEST(Csv, EpochTimeStampsAreRegular) {
  std::string text = "t_s,u\n";
  for (int i = 0; i < 2000; ++i) text += fmt::format("{:.6f},0\n", 1765000000.0 + 1e-3 * i);
  const auto c = io::commands_from_csv(io::parse_csv(text, "epoch.csv"));
  EXPECT_NEAR(c.period, 1e-3, 1e-9);
  // a missing row is still found, and named as one
  text = "t_s,u\n";
  for (int i = 0; i < 10; ++i) text += fmt::format("{:.6f},0\n", 1765000000.0 + 1e-3 * (i < 5 ? i : i + 1));
  const auto e = commands_error(text);
  EXPECT_EQ(e.line(), 7);
  EXPECT_NE(e.message().find("1 rows missing"), std::string::npos) << e.message();
}

namespace {
Log log_of(double t_scale, double y_scale, double p_scale, double p_shift = 0.0) {
  Log l;
  for (int i = 0; i < 1000; ++i) {
    const double t = 1e-3 * i;
    l.t.push_back(t * t_scale);
    l.y.push_back(0.01 * (1.0 - std::cos(t * 6.0)) * y_scale);
    l.u.push_back({i % 2 == 0 ? 1.0 : 0.0, 0.0});
    l.p_a.push_back((1e5 + 3e5 * t) * p_scale + p_shift);
  }
  l.period = 1e-3 * t_scale;
  return l;
}
std::string problems(const Log& l) {
  const auto model = plant::PlantParams{};
  std::string s;
  for (const auto& p : io::log_problems(l, &model)) s += p.column + ": " + p.why + "\n";
  return s;
}
}  // namespace

// The plausibility of a log names each likely unit mistake, all at once, and passes a sound log.
TEST(Csv, ImplausibleLogsNameTheLikelyUnitMistake) {
  EXPECT_EQ(problems(log_of(1, 1, 1)), "");
  EXPECT_NE(problems(log_of(1e3, 1, 1)).find("t_s looks like milliseconds"), std::string::npos);
  EXPECT_NE(problems(log_of(1e6, 1, 1)).find("t_s looks like microseconds"), std::string::npos);
  EXPECT_NE(problems(log_of(1e-2, 1, 1)).find("outside the 100e-6 to 0.01 s"), std::string::npos) << problems(log_of(1e-2, 1, 1));
  EXPECT_NE(problems(log_of(1, 1e3, 1)).find("y_m: "), std::string::npos);
  EXPECT_NE(problems(log_of(1, 1e3, 1)).find("looks like millimetres"), std::string::npos);
  EXPECT_NE(problems(log_of(1, 1, 1e-5)).find("p_a_pa looks like bar"), std::string::npos);
  EXPECT_NE(problems(log_of(1, 1, 1e-3)).find("p_a_pa looks like kPa"), std::string::npos);
  EXPECT_NE(problems(log_of(1, 1, 1, -1e5)).find("gauge pressure"), std::string::npos);
  Log fast = log_of(1, 1, 1);
  fast.v.assign(fast.t.size(), 300.0);
  EXPECT_NE(problems(fast).find("v_m_s looks like mm/s"), std::string::npos);
  // a few glitches are the observer's to reject (at most 1 %), more are not
  Log glitch = log_of(1, 1, 1);
  for (int i = 0; i < 10; ++i) glitch.y[static_cast<std::size_t>(100 * i)] = 1.0;
  EXPECT_EQ(problems(glitch), "");
  glitch.y[1] = 1.0;
  EXPECT_NE(problems(glitch).find("11 of 1000 positions"), std::string::npos);
  // all at once, in one message naming the file and the first column
  try {
    const auto model = plant::PlantParams{};
    io::check_log_plausible(log_of(1e3, 1e3, 1e-5), "truck.csv", &model);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "truck.csv");
    EXPECT_EQ(e.key(), "t_s");
    EXPECT_NE(e.message().find("3 problems"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("and y_m:"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("and p_a_pa:"), std::string::npos) << e.message();
  }
}

// Reading is bounded: an endless line is refused after kMaxCsvLine bytes, not read whole.
TEST(Csv, AnEndlessLineIsRefusedAtTheBound) {
  const auto path = std::filesystem::temp_directory_path() / ("epclutch-long-line-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream f(path, std::ios::binary);
    f << "t_s,y_m\n0,";
    f << std::string(io::kMaxCsvLine + 10, '1');
  }
  try {
    io::read_csv(path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(e.message().find("longer than 1024 KiB"), std::string::npos) << e.message();
  }
  std::filesystem::remove(path);
}

// The streamed reader and the text parser agree, whatever the block boundaries.
TEST(Csv, StreamedAndParsedReadsAgree) {
  std::string text = "t_s,y_m,u\n";
  for (int i = 0; i < 200000; ++i) text += fmt::format("{},{},{}\n", 1e-3 * i, 1e-6 * (i % 977), i % 3 - 1);
  const auto path = std::filesystem::temp_directory_path() / ("epclutch-stream-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream f(path, std::ios::binary);
    f << text;
  }
  const auto a = io::read_csv(path), b = io::parse_csv(text, path.string());
  EXPECT_EQ(a.rows(), 200000u);
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.lines, b.lines);
  std::filesystem::remove(path);
}

TEST(Errors, EngineeringNotationAndEcho) {
  EXPECT_EQ(io::engineering(1e6), "1e6");
  EXPECT_EQ(io::engineering(9223372036854775807.0), "9.223e18");
  EXPECT_EQ(io::engineering(1.5e-4), "150e-6");
  EXPECT_EQ(io::engineering(1e-3), "1e-3");
  EXPECT_EQ(io::engineering(0.025), "0.025");
  EXPECT_EQ(io::engineering(-2500.0), "-2500");
  EXPECT_EQ(io::engineering(999999.0), "1e6");
  EXPECT_EQ(io::engineering(0.0), "0");
  EXPECT_EQ(io::echo(std::string(1 << 20, 'a')).size(), 60u + std::string("... (1048576 bytes)").size());
  EXPECT_EQ(io::echo("a\nb"), "a\\x0ab");
  EXPECT_LT(std::string(InputError("--set", 0, 0, std::string(1 << 20, 'k'), "unknown key").what()).size(), 200u);
}

// The one tokenizer (logs, commands, references, runs.csv): RFC 4180 quotes, fields trimmed of
// spaces outside quotes, and csv_field its inverse.
TEST(CsvTokenizer, QuotedFieldsHoldCommasAndQuotes) {
  std::vector<std::string_view> cells;
  std::string scratch;
  auto split = [&](std::string_view line) {
    io::split_csv_line(line, cells, scratch);
    return std::vector<std::string>(cells.begin(), cells.end());
  };
  EXPECT_EQ(split("1, 2 ,3"), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(split("a,\"b,c\",d"), (std::vector<std::string>{"a", "b,c", "d"}));
  EXPECT_EQ(split(" \"say \"\"hi\"\"\" , x"), (std::vector<std::string>{"say \"hi\"", "x"}));
  EXPECT_EQ(split("\" keep \",,"), (std::vector<std::string>{" keep ", "", ""}));
  EXPECT_EQ(split("\"Model Root/Pos,filtered [mm]\""), (std::vector<std::string>{"Model Root/Pos,filtered [mm]"}));
  EXPECT_EQ(split(""), (std::vector<std::string>{""}));
  // a quoted number is a number in a log
  const auto t = io::parse_csv("t_s,y_m\n\"0.0\",\"1e-3\"\n0.001,2e-3\n", "q.csv");
  EXPECT_EQ(t.columns[1][0], 1e-3);
}

RC_GTEST_PROP(CsvTokenizer, SplittingTheFieldsJoinedGivesThemBack, (std::vector<std::string> fields)) {
  RC_PRE(!fields.empty());
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::string f;
    for (const char c : fields[i]) {
      if (c != '\n' && c != '\r' && c != '\t') f += c;  // a line holds no line break; tabs are trimmed like spaces
    }
    fields[i] = f;
    line += (i ? "," : "") + io::csv_field(f);
  }
  std::vector<std::string_view> cells;
  std::string scratch;
  io::split_csv_line(line, cells, scratch);
  RC_ASSERT(std::vector<std::string>(cells.begin(), cells.end()) == fields);
}
