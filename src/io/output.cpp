#include "epclutch/io/output.hpp"

#include <unistd.h>

#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>

#include "epclutch/io/errors.hpp"

namespace epclutch::io {

OutputDir::OutputDir(std::filesystem::path target, bool force) : target_(std::move(target)), force_(force) {
  namespace fs = std::filesystem;
  if (target_.empty()) throw InputError("--out", 0, 0, "", "an output folder is required");
  std::error_code ec;
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) throw InputError(target_.string(), 0, 0, "--out", "exists and is not a folder");
    if (!force_) throw InputError(target_.string(), 0, 0, "--out", "folder exists; pass --force to replace it");
  }
  const fs::path parent = fs::absolute(target_).parent_path();
  fs::create_directories(parent, ec);
  if (ec) throw InputError(parent.string(), 0, 0, "--out", "cannot create the parent folder: " + ec.message());
  tmp_ = parent / ("." + fs::absolute(target_).filename().string() + ".tmp." + std::to_string(::getpid()));
  fs::remove_all(tmp_, ec);
  fs::create_directory(tmp_, ec);
  if (ec) throw InputError(tmp_.string(), 0, 0, "--out", "cannot create the output folder: " + ec.message());
}

OutputDir::~OutputDir() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove_all(tmp_, ec);
  }
}

void OutputDir::commit() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(target_, ec)) fs::remove_all(target_, ec);
  fs::rename(tmp_, target_, ec);
  if (ec) throw std::runtime_error("cannot move the results into " + target_.string() + ": " + ec.message());
  committed_ = true;
}

void write_trace_csv(std::ostream& out, const sim::Trace& t) {
  std::string line;
  for (std::size_t i = 0; i < t.names.size(); ++i) line += (i ? "," : "") + t.names[i];
  line += '\n';
  out << line;
  const std::size_t n = t.rows();
  const std::size_t m = t.names.size();
  std::string buf;
  buf.reserve(1 << 20);
  char num[32];
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t c = 0; c < m; ++c) {
      if (c) buf += ',';
      const auto res = std::to_chars(num, num + sizeof num, t.columns[c][r]);
      buf.append(num, res.ptr);
    }
    buf += '\n';
    if (buf.size() > (1 << 20) - 1024) {
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      buf.clear();
    }
  }
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

void write_trace_csv(const std::filesystem::path& path, const sim::Trace& t) {
  std::ofstream out(path, std::ios::binary);
  write_trace_csv(out, t);
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string metrics_json(const sim::Metrics& m) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [k, v] : m.items) {
    std::visit([&](const auto& x) { j[k] = x; }, v);
  }
  return j.dump(2) + "\n";
}

void write_metrics_json(const std::filesystem::path& path, const sim::Metrics& m) {
  std::ofstream out(path, std::ios::binary);
  out << metrics_json(m);
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace epclutch::io
