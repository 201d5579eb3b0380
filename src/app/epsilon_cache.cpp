// SPDX-License-Identifier: Apache-2.0
// epsilon = "auto" (the attraction level of a dual-mode controller, control/analysis.hpp):
// remembered per controller in the process and on disk, so that a scenario run again does not
// pay the analysis again.
#include <fmt/core.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "epclutch/app/commands.hpp"
#include "epclutch/control/analysis.hpp"

namespace epclutch::app {

namespace {

constexpr const char* kHeader = "epclutch attraction level";
constexpr std::size_t kMemoryEntries = 256;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 14695981039346656037ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

//! The folder of the disk cache, or none (EPCLUTCH_CACHE=off, or no home).
std::optional<std::filesystem::path> cache_dir() {
  if (const char* off = std::getenv("EPCLUTCH_CACHE"); off != nullptr && (std::string(off) == "off" || std::string(off) == "0")) return std::nullopt;
  if (const char* dir = std::getenv("EPCLUTCH_CACHE_DIR"); dir != nullptr && *dir != '\0') return std::filesystem::path(dir);
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0') return std::filesystem::path(xdg) / "epclutch";
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') return std::filesystem::path(home) / ".cache" / "epclutch";
  return std::nullopt;
}

std::optional<double> read_cached(const std::filesystem::path& file, const std::string& key) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::string header, value;
  if (!std::getline(in, header) || header != kHeader || !std::getline(in, value)) return std::nullopt;
  std::ostringstream rest;
  rest << in.rdbuf();
  if (rest.str() != key) return std::nullopt;  // another key of the same hash, or a damaged file
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (end == value.c_str() || *end != '\0' || !(v > 0.0)) return std::nullopt;
  return v;
}

//! Written whole or not at all (a temporary file renamed); any failure leaves no cache.
void write_cached(const std::filesystem::path& file, const std::string& key, double v) {
  std::error_code ec;
  std::filesystem::create_directories(file.parent_path(), ec);
  if (ec) return;
  const auto tmp = file.parent_path() / fmt::format(".{}.{}.{}.tmp", file.filename().string(), ::getpid(),
                                                    std::hash<std::thread::id>{}(std::this_thread::get_id()));
  {
    std::ofstream out(tmp, std::ios::binary);
    out << kHeader << '\n' << fmt::format("{:a}", v) << '\n' << key;
    out.close();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace

double auto_epsilon(const Scenario& s, const control::DualModeControllerParams& dm) {
  // the key: the resolved controller (its gains and design model, epsilon left out), the range of
  // references and the build of the analysis
  // the analysis's range of references, the actuator's stroke: in the key and in the call
  const double x1s_min = 0.0, x1s_max = s.config.plant.stroke;
  const std::string key = fmt::format("{}\nx1s {} {}\nbuild {}\n", io::controller_key(s), x1s_min, x1s_max, control::analysis_build());
  static std::mutex m;
  static std::map<std::string, double> memory;
  const std::lock_guard<std::mutex> lock(m);  // held while computing: another thread waits for the same value
  if (const auto it = memory.find(key); it != memory.end()) return it->second;
  const auto dir = cache_dir();
  const auto file = dir ? std::optional(*dir / fmt::format("epsilon-{:016x}.txt", fnv1a(key))) : std::nullopt;
  std::optional<double> v = file ? read_cached(*file, key) : std::nullopt;
  if (!v) {
    v = control::attraction_level(dm, x1s_min, x1s_max).epsilon;
    if (file) write_cached(*file, key, *v);
  }
  if (memory.size() >= kMemoryEntries) memory.clear();
  memory.emplace(key, *v);
  return *v;
}

}  // namespace epclutch::app
