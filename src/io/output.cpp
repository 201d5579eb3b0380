#include "epclutch/io/output.hpp"

#include <unistd.h>

#include <charconv>
#include <algorithm>
#include <fstream>
#include <thread>
#include <vector>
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

namespace {
//! Rows [begin, end) of the trace as CSV text.
std::string format_rows(const sim::Trace& t, std::size_t begin, std::size_t end) {
  const std::size_t m = t.names.size();
  std::string buf;
  buf.reserve((end - begin) * m * 12);
  char num[32];
  for (std::size_t r = begin; r < end; ++r) {
    for (std::size_t c = 0; c < m; ++c) {
      if (c) buf += ',';
      const auto res = std::to_chars(num, num + sizeof num, t.columns[c][r]);
      buf.append(num, res.ptr);
    }
    buf += '\n';
  }
  return buf;
}
}  // namespace

void write_trace_csv(std::ostream& out, const sim::Trace& t, unsigned threads) {
  std::string header;
  for (std::size_t i = 0; i < t.names.size(); ++i) header += (i ? "," : "") + t.names[i];
  header += '\n';
  out << header;
  // Formatting numbers dominates; long traces are formatted in blocks on up to 4 threads and
  // written in order, so the bytes do not depend on the thread count.
  const std::size_t n = t.rows();
  const unsigned hw = threads > 0 ? threads : std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  const std::size_t blocks = n < 20000 ? 1 : hw;
  std::vector<std::string> text(blocks);
  std::vector<std::thread> workers;
  for (std::size_t b = 1; b < blocks; ++b) {
    workers.emplace_back([&, b] { text[b] = format_rows(t, n * b / blocks, n * (b + 1) / blocks); });
  }
  text[0] = format_rows(t, 0, n / blocks);
  for (auto& w : workers) w.join();
  for (const auto& s : text) out.write(s.data(), static_cast<std::streamsize>(s.size()));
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
