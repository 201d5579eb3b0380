#pragma once
//! Result files (CONTRACT.md): trace.csv, metrics.json, written into a temporary folder beside
//! --out and renamed at the end, so that a failure leaves nothing partial behind.

#include <filesystem>
#include <ostream>
#include <string>

#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::io {

//! The --out folder, written atomically.
class OutputDir {
 public:
  //! Checks the target (an existing folder needs `force`; InputError otherwise) and creates the
  //! temporary folder beside it.
  OutputDir(std::filesystem::path target, bool force);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  //! Where to write until commit().
  const std::filesystem::path& path() const noexcept { return tmp_; }
  //! Replaces the target by the temporary folder.
  void commit();

 private:
  std::filesystem::path target_, tmp_;
  bool force_ = false, committed_ = false;
};

//! trace.csv: header, one row per sample, shortest round-trip numbers.
//! `threads` formats the rows in that many blocks in parallel (0: up to 4, as the machine has);
//! the bytes are the same for every count.
void write_trace_csv(std::ostream& out, const sim::Trace& t, unsigned threads = 0);
void write_trace_csv(const std::filesystem::path& path, const sim::Trace& t);

//! metrics.json: a flat object in the order the metrics were set.
std::string metrics_json(const sim::Metrics& m);
void write_metrics_json(const std::filesystem::path& path, const sim::Metrics& m);

}  // namespace epclutch::io
