// SPDX-License-Identifier: Apache-2.0
// The one-way stairs (ARCHITECTURE.md): every `#include "epclutch/FLOOR/..."` of a header or
// source points to its own floor or one below, control and estimation never include each other,
// and identification stands on plant alone. The scan reads include/epclutch and src.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

//! The floors a floor may include ("" is the ground: signals.hpp, kinds.hpp, log.hpp).
const std::map<std::string, std::set<std::string>>& allowed() {
  static const std::map<std::string, std::set<std::string>> a = [] {
    std::map<std::string, std::set<std::string>> m;
    m[""] = {""};
    m["physics"] = {"", "physics"};
    m["plant"] = {"", "physics", "plant"};
    for (const char* f : {"control", "estimation", "identification"}) m[f] = {"", "physics", "plant", f};
    m["sim"] = {"", "physics", "plant", "control", "estimation", "identification", "sim"};
    m["io"] = m["sim"];
    m["io"].insert("io");
    m["app"] = m["io"];
    m["app"].insert("app");
    return m;
  }();
  return a;
}

//! The includes of `text` (a file of floor `floor`) that go up or sideways.
std::vector<std::string> violations(const std::string& floor, const std::string& text) {
  static const std::string include = "#include \"epclutch/";
  std::vector<std::string> out;
  const auto& ok = allowed().at(floor);
  for (auto at = text.find(include); at != std::string::npos; at = text.find(include, at + 1)) {
    const auto start = at + include.size();
    const auto end = text.find('"', start);
    if (end == std::string::npos) break;
    const std::string path = text.substr(start, end - start);
    const auto slash = path.find('/');
    const std::string to = slash == std::string::npos ? "" : path.substr(0, slash);
    if (ok.count(to) == 0) out.push_back(path);
  }
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Floors, TheScanFindsAnIncludeThatGoesUpOrSideways) {
  EXPECT_EQ(violations("sim", "#include \"epclutch/io/scenario.hpp\"\n").size(), 1u);
  EXPECT_EQ(violations("control", "#include \"epclutch/estimation/kalman.hpp\"\n").size(), 1u);
  EXPECT_EQ(violations("identification", "#include \"epclutch/sim/loop.hpp\"\n").size(), 1u);
  EXPECT_EQ(violations("physics", "#include \"epclutch/signals.hpp\"\n#include \"epclutch/physics/load.hpp\"\n").size(), 0u);
  EXPECT_EQ(violations("app", "#include \"epclutch/io/scenario.hpp\"\n#include \"epclutch/kinds.hpp\"\n").size(), 0u);
}

TEST(Floors, EveryIncludePointsToItsOwnFloorOrOneBelow) {
  const fs::path root = EPCLUTCH_SOURCE_DIR;
  long files = 0;
  std::set<std::string> floors;
  for (const fs::path& base : {root / "include" / "epclutch", root / "src"}) {
    for (const auto& e : fs::recursive_directory_iterator(base)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".hpp" && ext != ".cpp")) continue;
      const fs::path rel = fs::relative(e.path(), base);
      const std::string floor = std::distance(rel.begin(), rel.end()) > 1 ? rel.begin()->string() : "";
      ASSERT_TRUE(allowed().count(floor)) << e.path() << ": a floor ARCHITECTURE.md does not name";
      floors.insert(floor);
      ++files;
      for (const auto& v : violations(floor, slurp(e.path()))) ADD_FAILURE() << e.path() << " (" << floor << ") includes epclutch/" << v;
    }
  }
  EXPECT_GT(files, 60);
  EXPECT_EQ(floors.size(), 9u);  // the ground and the eight floors
}

// a source file is one concept: none of src/ runs past 500 lines
TEST(Floors, NoSourceFileIsLongerThan500Lines) {
  const fs::path root = EPCLUTCH_SOURCE_DIR;
  for (const auto& e : fs::recursive_directory_iterator(root / "src")) {
    if (!e.is_regular_file()) continue;
    const std::string text = slurp(e.path());
    const auto lines = std::count(text.begin(), text.end(), '\n');
    EXPECT_LE(lines, 500) << e.path();
  }
}
