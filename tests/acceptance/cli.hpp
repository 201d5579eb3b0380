// SPDX-License-Identifier: Apache-2.0
#pragma once
// The acceptance tests' helpers: run the epclutch CLI as a user would, in a fresh folder per test.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace epclutch_acceptance {
namespace fs = std::filesystem;

struct CliRun {
  int rc;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

//! A fresh folder for the running test.
inline fs::path work_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  // per process: two test runs on one machine (a build and its asan twin) must not share folders
  fs::path d = fs::temp_directory_path() / ("epclutch-acceptance-" + std::to_string(::getpid())) /
               (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

//! Runs `epclutch ARGS` (through bash, after `prefix`, e.g. "ulimit -v N; ") with stdout and
//! stderr captured in `dir`.
inline CliRun cli(const std::string& args, const fs::path& dir, const std::string& prefix = "") {
  const fs::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = prefix + std::string(EPCLUTCH_CLI) + " " + args + " > '" + o.string() + "' 2> '" + e.string() + "'";
  const int status = prefix.empty() ? std::system(cmd.c_str()) : std::system(("bash -c \"" + cmd + "\"").c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
}

}  // namespace epclutch_acceptance
