// SPDX-License-Identifier: Apache-2.0
// The output folder (io::OutputDir): for every situation of the target (absent, empty, a previous
// epclutch output, one with a foreign file, a foreign folder, a symbolic link, a file, the current
// folder), with and without --force, no foreign file is ever deleted or changed, and the result is
// either complete (the files and the marker) or absent; one writer at a time.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "epclutch/io/errors.hpp"
#include "epclutch/io/output.hpp"
#include "epclutch/parallel.hpp"
#include "epclutch/control/controllers.hpp"
#include "epclutch/kinds.hpp"

#include <nlohmann/json.hpp>

namespace fs = std::filesystem;
using epclutch::io::InputError;
using epclutch::io::OutputDir;

namespace {
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("epclutch-output-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}
void write(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }
// One run writing result.txt into `target`; returns whether it committed.
bool run(const fs::path& target, bool force) {
  try {
    OutputDir out(target, force);
    write(out.path() / "result.txt", "new");
    out.commit();
    return true;
  } catch (const InputError&) {
    return false;
  }
}
}  // namespace

TEST(OutputDir, NoForeignFileIsEverTouchedAndResultsAreWholeOrAbsent) {
  enum Situation { Absent, Empty, Previous, PreviousWithForeign, Foreign, Symlink, File, Count };
  for (int s = 0; s < Count; ++s) {
    for (bool force : {false, true}) {
      SCOPED_TRACE("situation " + std::to_string(s) + (force ? " --force" : ""));
      const fs::path d = fresh_dir("s" + std::to_string(s) + (force ? "f" : ""));
      const fs::path target = d / "out";
      const fs::path elsewhere = d / "elsewhere";
      fs::create_directories(elsewhere);
      write(elsewhere / "precious.txt", "keep");
      if (s == Empty) fs::create_directories(target);
      if (s == Previous || s == PreviousWithForeign) {
        ASSERT_TRUE(run(target, false));
      }
      if (s == PreviousWithForeign) write(target / "notes.txt", "mine");
      if (s == Foreign) {
        fs::create_directories(target);
        write(target / "notes.txt", "mine");
      }
      if (s == Symlink) fs::create_directory_symlink(elsewhere, target);
      if (s == File) write(target, "a file");
      const bool ok = run(target, force);
      // expected outcome
      const bool may = s == Absent || (force && (s == Empty || s == Previous));
      EXPECT_EQ(ok, may);
      // foreign files untouched
      EXPECT_EQ(slurp(elsewhere / "precious.txt"), "keep");
      if (s == PreviousWithForeign || s == Foreign) {
        EXPECT_EQ(slurp(target / "notes.txt"), "mine");
      }
      if (s == File) {
        EXPECT_EQ(slurp(target), "a file");
      }
      if (s == Symlink) {
        EXPECT_TRUE(fs::is_symlink(target));
      }
      // whole or absent
      if (ok) {
        EXPECT_EQ(slurp(target / "result.txt"), "new");
        EXPECT_TRUE(fs::exists(target / OutputDir::kMarker));
      }
      // nothing left beside it: no temporary folder, no lock
      for (const auto& e : fs::directory_iterator(d)) {
        const std::string n = e.path().filename().string();
        EXPECT_EQ(n.find(".tmp."), std::string::npos) << n;
        EXPECT_EQ(n.find(".lock"), std::string::npos) << n;
      }
    }
  }
}

TEST(OutputDir, RefusesTheCurrentFolderItsParentsAndTheRoot) {
  const fs::path d = fresh_dir("cwd");
  write(d / "precious.txt", "keep");
  const fs::path before = fs::current_path();
  fs::current_path(d);
  for (const char* t : {".", "./", "..", "/"}) {
    EXPECT_THROW(OutputDir(t, true), InputError) << t;
  }
  fs::current_path(before);
  EXPECT_EQ(slurp(d / "precious.txt"), "keep");
}

TEST(OutputDir, TrailingSlashIsTheFolder) {
  const fs::path d = fresh_dir("slash");
  ASSERT_TRUE(run(d.string() + "/res/", false));
  EXPECT_EQ(slurp(d / "res" / "result.txt"), "new");
}

TEST(OutputDir, OneWriterAtATime) {
  const fs::path d = fresh_dir("lock");
  {
    OutputDir first(d / "out", false);
    EXPECT_THROW(OutputDir(d / "out", false), InputError) << "a second writer while the first runs";
    write(first.path() / "result.txt", "first");
    first.commit();
  }
  // a lock left by a process that is gone is taken over
  write(d / ".out2.lock", "999999999\n");
  EXPECT_TRUE(run(d / "out2", false));
  // a lock naming a live process that is not its writer (pid 1, another start time; or pid 1 in
  // a lock of the pid alone, not an epclutch process) is stale: it blocked the folder for ever
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  write(d / ".out3.lock", std::string("1 123456789 ") + host + "\n");
  EXPECT_TRUE(run(d / "out3", false));
  write(d / ".out4.lock", "1\n");
  EXPECT_TRUE(run(d / "out4", false));
  // a lock of this very process, with its start time: held
  std::ifstream stat("/proc/self/stat");
  std::string line;
  std::getline(stat, line);
  std::istringstream in(line.substr(line.rfind(')') + 1));
  std::string field;
  for (int i = 3; i < 22; ++i) in >> field;
  long long start = 0;
  in >> start;
  write(d / ".out5.lock", std::to_string(::getpid()) + " " + std::to_string(start) + " " + host + "\n");
  try {
    OutputDir held(d / "out5", false);
    FAIL() << "a live writer's lock was taken over";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another epclutch run (pid " + std::to_string(::getpid()) + ")"), std::string::npos) << e.what();
  }
  // and one of another host cannot be checked: held, naming the host
  write(d / ".out6.lock", "1 5 another-host\n");
  try {
    OutputDir held(d / "out6", false);
    FAIL() << "another host's lock was taken over";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("on another-host"), std::string::npos) << e.what();
  }
}

// A property over random output-folder histories: each step sets up a situation of the target
// (absent, empty, a previous output, one with a foreign file, a foreign folder, a symbolic link, a
// file, a lock left by a dead process), then a writer runs with or without --force, alone or with
// a second writer starting while it writes, and either commits or stops half-way (an exception,
// as an interrupted run unwinds). Foreign files are never deleted or changed, the target is
// either the last committed result, whole, or what it was, and nothing is left beside it.
RC_GTEST_PROP(OutputDir, RandomHistoriesKeepForeignFilesAndLeaveWholeResults, ()) {
  static int round = 0;
  const fs::path d = fresh_dir("prop" + std::to_string(round++));
  const fs::path target = d / "out";
  const fs::path elsewhere = d / "elsewhere";
  fs::create_directories(elsewhere);
  write(elsewhere / "precious.txt", "keep");
  const int steps = *rc::gen::inRange(1, 6);
  std::string committed;  // the content of the target's result.txt, "" if none
  for (int step = 0; step < steps; ++step) {
    const int situation = *rc::gen::inRange(0, 8);
    const bool force = *rc::gen::arbitrary<bool>();
    const bool rival = *rc::gen::arbitrary<bool>();
    const bool finish = *rc::gen::arbitrary<bool>();
    const std::string content = "run " + std::to_string(step);
    // the situation, on top of what the history left (only where it does not clash)
    bool foreign_inside = false;
    if (situation == 1 && !fs::exists(target)) fs::create_directories(target);
    if (situation == 3 && fs::is_directory(target) && !fs::is_symlink(target)) {
      write(target / "notes.txt", "mine");
      foreign_inside = true;
    }
    if (situation == 4 && !fs::exists(target)) {
      fs::create_directories(target);
      write(target / "notes.txt", "mine");
      foreign_inside = true;
    }
    if (situation == 5 && !fs::exists(target)) fs::create_directory_symlink(elsewhere, target);
    if (situation == 6 && !fs::exists(target)) write(target, "a file");
    if (situation == 7) write(d / ".out.lock", "999999999\n");  // its writer is gone
    foreign_inside = foreign_inside || (fs::is_directory(target) && fs::exists(target / "notes.txt"));
    const bool existed = fs::exists(fs::symlink_status(target));
    const bool was_symlink = fs::is_symlink(target);
    const bool was_file = fs::exists(target) && !fs::is_directory(target);
    const bool was_empty = fs::is_directory(target) && !was_symlink && fs::is_empty(target);
    const bool was_ours = fs::is_directory(target) && !was_symlink && fs::exists(target / OutputDir::kMarker) && !foreign_inside;
    bool ok = false;
    try {
      OutputDir out(target, force);
      write(out.path() / "result.txt", content.substr(0, 3));  // half of it
      if (rival) {
        // a second writer to the same target while the first is alive: refused
        bool refused = false;
        try {
          OutputDir second(target, true);
        } catch (const InputError& e) {
          refused = std::string(e.what()).find("another epclutch run") != std::string::npos;
        }
        RC_ASSERT(refused);
      }
      if (!finish) throw std::runtime_error("stopped half-way");
      write(out.path() / "result.txt", content);
      out.commit();
      ok = true;
    } catch (const InputError&) {
    } catch (const std::runtime_error&) {
    }
    const bool may = !existed || (!was_symlink && !was_file && force && (was_empty || was_ours));
    RC_ASSERT(!ok || may);
    if (ok) committed = content;
    RC_ASSERT(slurp(elsewhere / "precious.txt") == "keep");
    if (foreign_inside) RC_ASSERT(slurp(target / "notes.txt") == "mine");
    if (was_file) RC_ASSERT(slurp(target) == "a file");
    if (was_symlink) RC_ASSERT(fs::is_symlink(target));
    if (fs::is_directory(target) && !fs::is_symlink(target) && fs::exists(target / OutputDir::kMarker)) {
      RC_ASSERT(slurp(target / "result.txt") == committed);  // whole: the last committed run
    }
    for (const auto& e : fs::directory_iterator(d)) {
      const std::string n = e.path().filename().string();
      RC_ASSERT(n.find(".tmp.") == std::string::npos);
      // no lock of ours is left; the dead writer's stays until a run gets as far as taking it over
      if (n.find(".lock") != std::string::npos) RC_ASSERT(slurp(e.path()) == "999999999\n");
    }
  }
  fs::remove_all(d);
}

// metrics.json names the codes of the trace's mode column as the run's controller kind declares them
TEST(MetricsJson, NamesTheModeCodesOfTheRunsController) {
  using namespace epclutch;
  sim::Metrics m;
  m.set("steps", 3L);
  const auto dual = *kind_by_name<control::ControllerParams>("dual-mode");
  const auto j = nlohmann::json::parse(io::metrics_json(m, modes_of(dual)));
  EXPECT_EQ(j["steps"], 3);
  EXPECT_EQ(j["modes"], nlohmann::json::parse(R"({"0": "off", "1": "local", "2": "global"})"));
  const auto pred = *kind_by_name<control::ControllerParams>("predictive");
  EXPECT_EQ(nlohmann::json::parse(io::metrics_json(m, modes_of(pred)))["modes"]["5"], "predictive");
  EXPECT_FALSE(nlohmann::json::parse(io::metrics_json(m)).contains("modes"));  // observe: no controller
}

// Work on threads ends in the caller's exception, never in std::terminate: a std::bad_alloc in
// a worker (the trace's formatting threads, the attraction analysis, the fit) was uncaught there
// and aborted the process (exit 134), leaving the lock and the temporary folder.
TEST(Parallel, AnExceptionOfAnyShareIsTheCallersOnceAllHaveJoined) {
  std::atomic<int> ran{0};
  EXPECT_THROW(epclutch::run_shares(4,
                                    [&](int t) {
                                      ++ran;
                                      if (t == 2) throw std::bad_alloc();
                                    }),
               std::bad_alloc);
  EXPECT_EQ(ran.load(), 4) << "every share ran, the others were joined";
  try {
    epclutch::run_shares(3, [](int t) {
      if (t >= 1) throw std::runtime_error(std::to_string(t));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "1") << "the first share's";
  }
}
