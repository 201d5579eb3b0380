// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Result files (CONTRACT.md): trace.csv, metrics.json, written into a temporary folder beside
//! --out and renamed at the end, so that a failure leaves nothing partial behind.

#include <atomic>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "epclutch/sim/metrics.hpp"
#include "epclutch/sim/simulation.hpp"

namespace epclutch::io {

//! The memory this process can have now [bytes]: the system's MemAvailable (/proc/meminfo), or
//! less where an address-space limit (ulimit -v) leaves less room; 1e300 when neither is known.
double available_memory();

//! The --out folder, written atomically and never at the cost of a file epclutch did not write:
//! - the results go into a fresh, uniquely named folder beside the target (mkdtemp), which is
//!   renamed onto it at commit(); a failure or an exception leaves nothing;
//! - `force` replaces only a previous epclutch output: a folder holding the marker file
//!   `.epclutch-output` (the names of the files epclutch wrote) and nothing else, or an empty one;
//!   never `.`, `..`, `/`, the home folder, the current folder or a folder above it, nor one
//!   holding an input of the run;
//! - one run at a time per target: a lock file beside it (`.NAME.lock`, the writer's pid); a
//!   second run exits 2 naming the first; a lock whose process is gone is taken over;
//! - an interrupted command line (install_interrupt_cleanup) removes both and exits 130/143;
//! - a trailing slash is dropped; a symbolic link as the target is refused up front.
//! Every refusal is an InputError (exit 2) before any work.
class OutputDir {
 public:
  //! Checks the target, takes the lock and creates the temporary folder beside it. `inputs` are
  //! the run's input files: a folder holding one of them is never replaced.
  OutputDir(std::filesystem::path target, bool force, const std::vector<std::filesystem::path>& inputs = {});
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  //! Where to write until commit().
  const std::filesystem::path& path() const noexcept { return tmp_; }
  //! Writes the marker and replaces the target by the temporary folder.
  void commit();

  //! The marker file of an epclutch output folder.
  static constexpr const char* kMarker = ".epclutch-output";

 private:
  std::filesystem::path target_, tmp_, lock_;
  std::vector<std::filesystem::path> inputs_;
  bool force_ = false, committed_ = false, locked_ = false;
  int cleanup_slot_ = -1;
};

//! For a command-line process: SIGINT, SIGTERM and SIGHUP remove the temporary folder and the
//! lock of every OutputDir alive, then exit with 128 + the signal (130, 143, 129). Not for a
//! library host (Python keeps its own handlers).
void install_interrupt_cleanup();

//! With `flag` (a campaign, after install_interrupt_cleanup): the first of those signals only
//! stores its number in *flag, so that the command stops taking work and writes what is done; a
//! second one cleans up and exits at once. nullptr: every signal exits at once again.
void defer_interrupts(std::atomic<int>* flag) noexcept;

//! Writes `text` to `path` and checks the write, the flush and the close (a full disk).
void write_text_file(const std::filesystem::path& path, std::string_view text);

//! trace.csv: header, one row per sample, shortest round-trip numbers.
//! `threads` formats the rows in that many blocks in parallel (0: up to 4, as the machine has);
//! the bytes are the same for every count.
void write_trace_csv(std::ostream& out, const sim::Trace& t, unsigned threads = 0);
void write_trace_csv(const std::filesystem::path& path, const sim::Trace& t);

//! metrics.json: a flat object of the metrics in the order they were set, then (for a run with a
//! controller) "modes": the codes of the trace's `mode` column with their names, {"0": "off", ...}.
std::string metrics_json(const sim::Metrics& m, std::span<const ModeName> modes = {});
void write_metrics_json(const std::filesystem::path& path, const sim::Metrics& m, std::span<const ModeName> modes = {});

//! steps.csv: one row per reference step with the requirement's verdict (docs/metrics.md).
std::string steps_csv(const std::vector<sim::StepResponse>& steps);

}  // namespace epclutch::io
