// SPDX-License-Identifier: Apache-2.0
#pragma once
//! What the loop keeps of each sample (its recorder policy): the full trace (CONTRACT.md
//! trace.csv), only the columns the metrics read (campaigns), or nothing (the allocation,
//! float and worst-case checks, the benchmarks).

#include <array>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace epclutch::sim {

//! Column-wise trace, one row per sample (CONTRACT.md trace.csv).
struct Trace {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  std::size_t rows() const noexcept { return columns.empty() ? 0 : columns.front().size(); }
  //! Column by name, nullptr if absent.
  const std::vector<double>* column(const std::string& name) const noexcept;
};

//! Keeps nothing.
struct NoRecorder {
  void columns(const char* const*, int, std::size_t) {}
  void row(const double*) noexcept {}
};

//! Keeps every column, or with `metrics_only` the ones compute_metrics reads. Storage is
//! reserved for the run's rows up front: no allocation per sample.
class TraceRecorder {
 public:
  //! `duties`: with metrics_only, the valve duties too (a requirement that counts each step's openings).
  explicit TraceRecorder(Trace& t, bool metrics_only = false, bool duties = false) noexcept
      : t_(t), metrics_only_(metrics_only), duties_(duties) {}
  void columns(const char* const* names, int n, std::size_t rows) {
    keep_.clear();
    for (int i = 0; i < n; ++i) {
      if (metrics_only_ && !read_by_metrics(names[i], duties_)) continue;
      keep_.push_back(i);
      t_.names.emplace_back(names[i]);
      t_.columns.emplace_back();
      t_.columns.back().reserve(rows);
    }
  }
  void row(const double* v) noexcept {
    auto* col = t_.columns.data();
    if (!metrics_only_) {
      for (std::size_t j = 0; j < keep_.size(); ++j) col[j].push_back(v[j]);
    } else {
      for (std::size_t j = 0; j < keep_.size(); ++j) col[j].push_back(v[keep_[j]]);
    }
  }
  //! The columns the metrics read (metrics.cpp); the duties only where asked.
  static bool read_by_metrics(std::string_view name, bool duties = false) noexcept {
    for (std::string_view k : {"t_s", "ref_m", "y_m", "mode", "p_a_pa", "p_a_hat_pa", "d_hat", "y_hat_m"}) {
      if (name == k) return true;
    }
    if (duties && (name == "u_supply" || name == "u_exhaust")) return true;
    return name.substr(0, 10) == "theta_hat_";
  }

 private:
  Trace& t_;
  bool metrics_only_;
  bool duties_;
  std::vector<int> keep_;
};

}  // namespace epclutch::sim
