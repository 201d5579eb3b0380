// SPDX-License-Identifier: Apache-2.0
#include "epclutch/physics/load.hpp"

#include <cmath>
#include <utility>

namespace epclutch::physics {
namespace {

//! One knot condition on a polynomial piece: its value or its slope d/dx at x equals target.
struct Condition {
  enum Kind { Value, Slope } kind;
  double x;
  double target;
};

//! Solves the conditions for a polynomial of the given degree, expanded about `origin`.
//! The system is the thesis's A_i xi_i = B_i restricted to one piece, written in the scaled
//! local coordinate u = (x - origin) / scale, where it is well conditioned; the result is
//! returned in s = x - origin (c_k = q_k / scale^k).
//! The caller passes degree + 1 conditions at distinct points (strictly increasing knots): the
//! system is then regular. It is solved by Gaussian elimination with partial pivoting on a
//! fixed 4 x 4 array (no Eigen, no heap: the core builds for a microcontroller); a pivot that
//! vanishes relative to its column guards against a programming error.
std::optional<std::array<double, 4>> solve_piece(int degree, std::initializer_list<Condition> conds, double origin, double scale) noexcept {
  const int n = degree + 1;
  if (static_cast<int>(conds.size()) != n || n > 4) return std::nullopt;
  double a[4][5] = {};  // augmented [A | b]
  int row = 0;
  for (const Condition& c : conds) {
    const double u = (c.x - origin) / scale;
    double power = 1.0, previous = 0.0;  // u^k and u^(k-1)
    for (int k = 0; k < n; ++k) {
      a[row][k] = c.kind == Condition::Value ? power : k * previous;  // u^k, or d/du u^k = k u^(k-1)
      previous = power;
      power *= u;
    }
    a[row][n] = c.kind == Condition::Value ? c.target : c.target * scale;
    ++row;
  }
  for (int col = 0; col < n; ++col) {
    int pivot = col;
    for (int r = col + 1; r < n; ++r) {
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    }
    if (!(std::abs(a[pivot][col]) > 1e-12)) return std::nullopt;
    if (pivot != col) {
      for (int k = 0; k <= n; ++k) std::swap(a[pivot][k], a[col][k]);
    }
    for (int r = col + 1; r < n; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int k = col; k <= n; ++k) a[r][k] -= f * a[col][k];
    }
  }
  std::array<double, 4> q{};
  for (int r = n - 1; r >= 0; --r) {
    double v = a[r][n];
    for (int k = r + 1; k < n; ++k) v -= a[r][k] * q[static_cast<std::size_t>(k)];
    q[static_cast<std::size_t>(r)] = v / a[r][r];
  }
  std::array<double, 4> out{};
  double scale_k = 1.0;
  for (int k = 0; k < n; ++k) {
    out[static_cast<std::size_t>(k)] = q[static_cast<std::size_t>(k)] / scale_k;
    scale_k *= scale;
  }
  return out;
}

//! Appends a piece starting at `start` (ignored for the first piece) with local coefficients about `origin`.
bool add_piece(PiecewisePolynomial& p, double start, double origin, const std::array<double, 4>& c) noexcept {
  if (p.pieces >= kMaxPieces) return false;
  const auto i = static_cast<std::size_t>(p.pieces);
  if (i > 0) p.breaks[i - 1] = start;
  p.origin[i] = origin;
  p.c[i] = c;
  ++p.pieces;
  return true;
}

bool add_piece(PiecewisePolynomial& p, double start, double origin, const std::optional<std::array<double, 4>>& c) noexcept {
  return c && add_piece(p, start, origin, *c);
}

PiecewisePolynomial start_zero(double first_break) {
  PiecewisePolynomial p;
  p.pieces = 1;
  p.origin[0] = first_break;
  p.c[0] = {0.0, 0.0, 0.0, 0.0};
  return p;
}

const char* increasing_problem(std::span<const double> t) noexcept {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) return "knots must be finite";
    if (i > 0 && !(t[i] > t[i - 1])) return "knots must increase strictly";
  }
  return nullptr;
}

constexpr std::array<double, 3> kCh3Knots{0.0, 0.5e-3, 8e-3};
constexpr std::array<double, 4> kAppendixKnots{0.0, 2e-3, 8.5e-3, 11.5e-3};

}  // namespace

std::array<double, 4> PiecewisePolynomial::absolute_coefficients(int i) const {
  // p(x) = sum_k c_k (x - x0)^k = sum_j a_j x^j with a_j = sum_{k>=j} binom(k, j) c_k (-x0)^(k-j).
  const auto& k = c[static_cast<std::size_t>(i)];
  const double x0 = origin[static_cast<std::size_t>(i)];
  int degree = 3;
  while (degree > 0 && k[static_cast<std::size_t>(degree)] == 0.0) --degree;
  std::array<double, 4> ascending{};
  const double binom[4][4] = {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}};
  for (int j = 0; j <= degree; ++j) {
    double s = 0.0;
    for (int m = j; m <= degree; ++m) s += binom[m][j] * k[static_cast<std::size_t>(m)] * std::pow(-x0, m - j);
    ascending[static_cast<std::size_t>(j)] = s;
  }
  std::array<double, 4> out{};
  for (int j = 0; j <= degree; ++j) out[static_cast<std::size_t>(j)] = ascending[static_cast<std::size_t>(degree - j)];
  return out;
}

std::span<const double> LoadBasis::default_knots(LoadBasisKind kind) {
  switch (kind) {
    case LoadBasisKind::ThesisCh3: return kCh3Knots;
    case LoadBasisKind::AppendixA: return kAppendixKnots;
    case LoadBasisKind::Exponential: return {};
  }
  return {};
}

std::string_view LoadBasis::name_of(LoadBasisKind kind) {
  switch (kind) {
    case LoadBasisKind::ThesisCh3: return "thesis-ch3";
    case LoadBasisKind::AppendixA: return "appendix-a";
    case LoadBasisKind::Exponential: return "exponential";
  }
  return "?";
}

std::optional<LoadBasisKind> LoadBasis::kind_of(std::string_view name) noexcept {
  for (auto k : {LoadBasisKind::ThesisCh3, LoadBasisKind::AppendixA, LoadBasisKind::Exponential}) {
    if (name_of(k) == name) return k;
  }
  return std::nullopt;
}

const char* LoadBasis::knots_problem(LoadBasisKind kind, std::span<const double> t) noexcept {
  switch (kind) {
    case LoadBasisKind::ThesisCh3:
      if (t.size() != 3) return "thesis-ch3 needs 3 knots";
      break;
    case LoadBasisKind::AppendixA:
      if (t.size() != 4) return "appendix-a needs 4 knots";
      break;
    case LoadBasisKind::Exponential:
      return t.empty() ? nullptr : "the exponential load has no knots";
  }
  return increasing_problem(t);
}

std::optional<LoadBasis> LoadBasis::thesis_ch3(std::span<const double> t, double magnitude, double slope) noexcept {
  if (knots_problem(LoadBasisKind::ThesisCh3, t) != nullptr) return std::nullopt;
  const double t1 = t[0], t2 = t[1], t3 = t[2];
  LoadBasis b;
  bool ok = true;
  b.kind_ = LoadBasisKind::ThesisCh3;
  b.n_ = 2;
  b.n_knots_ = 3;
  std::copy(t.begin(), t.end(), b.knots_.begin());

  // phi_1 (3.25): 0 for x < t1; quadratic on [t1, t2) with value `magnitude` and zero slope at
  // t2 (eta_1 = A_1^-1 B_1); constant after t2. The thesis's a1 x^2 + b1 x has no constant term,
  // which is continuous at t1 only for t1 = 0; the extra condition phi_1(t1) = 0 keeps it
  // continuous for any t1 and gives the thesis's eta_1 for t1 = 0 (docs/model.md).
  PiecewisePolynomial& p1 = b.fn_[0];
  p1 = start_zero(t1);
  const auto q1 = solve_piece(2, {{Condition::Value, t1, 0.0}, {Condition::Value, t2, magnitude}, {Condition::Slope, t2, 0.0}}, t1, t2 - t1);
  ok = ok && add_piece(p1, t1, t1, q1);
  ok = ok && add_piece(p1, t2, t2, {p1.piece_value(1, t2), 0.0, 0.0, 0.0});

  // phi_2 (3.26): 0 for x < t1; slope*(x - t1) on [t1, t2); quadratic on [t2, t3) continuing value
  // and slope at t2 with zero slope at t3 (eta_2 = A_2^-1 B_2); constant after t3.
  PiecewisePolynomial& p2 = b.fn_[1];
  p2 = start_zero(t1);
  ok = ok && add_piece(p2, t1, t1, {0.0, slope, 0.0, 0.0});
  const auto q2 = solve_piece(2, {{Condition::Value, t2, slope * (t2 - t1)}, {Condition::Slope, t2, slope}, {Condition::Slope, t3, 0.0}}, t2, t3 - t2);
  ok = ok && add_piece(p2, t2, t2, q2);
  ok = ok && add_piece(p2, t3, t3, {p2.piece_value(2, t3), 0.0, 0.0, 0.0});
  if (!ok) return std::nullopt;
  return b;
}

std::optional<LoadBasis> LoadBasis::appendix_a(std::span<const double> t, double bump) noexcept {
  if (knots_problem(LoadBasisKind::AppendixA, t) != nullptr) return std::nullopt;
  const double t1 = t[0], t2 = t[1], t3 = t[2], t4 = t[3];
  const double t5 = 2.0 * t4 - t2;  // (A.17)
  LoadBasis b;
  bool ok = true;
  b.kind_ = LoadBasisKind::AppendixA;
  b.n_ = 3;
  b.n_knots_ = 4;
  std::copy(t.begin(), t.end(), b.knots_.begin());

  // phi_1 (A.15): 0; y - t1 on [t1, t2); quadratic on [t2, t3) (xi_1 = A_1^-1 B_1); constant after t3.
  PiecewisePolynomial& p1 = b.fn_[0];
  p1 = start_zero(t1);
  ok = ok && add_piece(p1, t1, t1, {0.0, 1.0, 0.0, 0.0});
  const auto q1 = solve_piece(2, {{Condition::Value, t2, t2 - t1}, {Condition::Slope, t2, 1.0}, {Condition::Slope, t3, 0.0}}, t2, t3 - t2);
  ok = ok && add_piece(p1, t2, t2, q1);
  ok = ok && add_piece(p1, t3, t3, {p1.piece_value(2, t3), 0.0, 0.0, 0.0});

  // phi_2 (A.16): 0 for y < t2; quadratic on [t2, t3) from zero value and slope to slope one at
  // t3; y + d2 after t3 with d2 from continuity (the fourth row of A_2).
  PiecewisePolynomial& p2 = b.fn_[1];
  p2 = start_zero(t2);
  const auto q2 = solve_piece(2, {{Condition::Value, t2, 0.0}, {Condition::Slope, t2, 0.0}, {Condition::Slope, t3, 1.0}}, t2, t3 - t2);
  ok = ok && add_piece(p2, t2, t2, q2);
  ok = ok && add_piece(p2, t3, t3, {p2.piece_value(1, t3), 1.0, 0.0, 0.0});

  // phi_3 (A.17): 0 for y < t2; two cubics meeting at t4 with value `bump` and zero slope, each
  // starting/ending at zero value and slope (at t2 and t5); 0 after t5.
  PiecewisePolynomial& p3 = b.fn_[2];
  p3 = start_zero(t2);
  const auto q3a = solve_piece(3, {{Condition::Value, t2, 0.0}, {Condition::Slope, t2, 0.0}, {Condition::Value, t4, bump}, {Condition::Slope, t4, 0.0}}, t2, t4 - t2);
  ok = ok && add_piece(p3, t2, t2, q3a);
  const auto q3b = solve_piece(3, {{Condition::Value, t5, 0.0}, {Condition::Slope, t5, 0.0}, {Condition::Value, t4, bump}, {Condition::Slope, t4, 0.0}}, t4, t5 - t4);
  ok = ok && add_piece(p3, t4, t4, q3b);
  ok = ok && add_piece(p3, t5, t5, {0.0, 0.0, 0.0, 0.0});
  if (!ok) return std::nullopt;
  return b;
}

LoadBasis LoadBasis::exponential(const ExponentialLoadParams& p) noexcept {
  LoadBasis b;
  b.kind_ = LoadBasisKind::Exponential;
  b.n_ = 1;
  b.n_knots_ = 0;
  b.exp_ = p;
  return b;
}

}  // namespace epclutch::physics
