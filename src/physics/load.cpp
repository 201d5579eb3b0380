#include "epclutch/physics/load.hpp"

#include <Eigen/Dense>
#include <stdexcept>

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
std::array<double, 4> solve_piece(int degree, std::initializer_list<Condition> conds, double origin, double scale) {
  const int n = degree + 1;
  if (static_cast<int>(conds.size()) != n) throw std::logic_error("spline piece: conditions do not match degree");
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd b(n);
  int row = 0;
  for (const Condition& c : conds) {
    const double u = (c.x - origin) / scale;
    for (int k = 0; k < n; ++k) {
      if (c.kind == Condition::Value) {
        a(row, k) = std::pow(u, k);
      } else if (k > 0) {
        a(row, k) = k * std::pow(u, k - 1);
      }
    }
    b(row) = c.kind == Condition::Value ? c.target : c.target * scale;
    ++row;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < n) throw std::invalid_argument("spline knot conditions are singular (coincident knots?)");
  const Eigen::VectorXd q = qr.solve(b);
  std::array<double, 4> out{};
  for (int k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = q(k) / std::pow(scale, k);
  return out;
}

//! Appends a piece starting at `start` (ignored for the first piece) with local coefficients about `origin`.
void add_piece(PiecewisePolynomial& p, double start, double origin, const std::array<double, 4>& c) {
  if (p.pieces >= kMaxPieces) throw std::logic_error("too many spline pieces");
  const auto i = static_cast<std::size_t>(p.pieces);
  if (i > 0) p.breaks[i - 1] = start;
  p.origin[i] = origin;
  p.c[i] = c;
  ++p.pieces;
}

PiecewisePolynomial start_zero(double first_break) {
  PiecewisePolynomial p;
  p.pieces = 1;
  p.origin[0] = first_break;
  p.c[0] = {0.0, 0.0, 0.0, 0.0};
  return p;
}

void require_increasing(std::span<const double> t, std::size_t count, const char* basis) {
  if (t.size() != count) {
    throw std::invalid_argument(std::string(basis) + " needs " + std::to_string(count) + " knots");
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) throw std::invalid_argument(std::string(basis) + " knots must be finite");
    if (i > 0 && !(t[i] > t[i - 1])) throw std::invalid_argument(std::string(basis) + " knots must increase strictly");
  }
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

LoadBasis LoadBasis::thesis_ch3(std::span<const double> t, double magnitude, double slope) {
  require_increasing(t, 3, "thesis-ch3");
  const double t1 = t[0], t2 = t[1], t3 = t[2];
  LoadBasis b;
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
  add_piece(p1, t1, t1, q1);
  add_piece(p1, t2, t2, {p1.piece_value(1, t2), 0.0, 0.0, 0.0});

  // phi_2 (3.26): 0 for x < t1; slope*(x - t1) on [t1, t2); quadratic on [t2, t3) continuing value
  // and slope at t2 with zero slope at t3 (eta_2 = A_2^-1 B_2); constant after t3.
  PiecewisePolynomial& p2 = b.fn_[1];
  p2 = start_zero(t1);
  add_piece(p2, t1, t1, {0.0, slope, 0.0, 0.0});
  const auto q2 = solve_piece(2, {{Condition::Value, t2, slope * (t2 - t1)}, {Condition::Slope, t2, slope}, {Condition::Slope, t3, 0.0}}, t2, t3 - t2);
  add_piece(p2, t2, t2, q2);
  add_piece(p2, t3, t3, {p2.piece_value(2, t3), 0.0, 0.0, 0.0});
  return b;
}

LoadBasis LoadBasis::appendix_a(std::span<const double> t, double bump) {
  require_increasing(t, 4, "appendix-a");
  const double t1 = t[0], t2 = t[1], t3 = t[2], t4 = t[3];
  const double t5 = 2.0 * t4 - t2;  // (A.17)
  LoadBasis b;
  b.kind_ = LoadBasisKind::AppendixA;
  b.n_ = 3;
  b.n_knots_ = 4;
  std::copy(t.begin(), t.end(), b.knots_.begin());

  // phi_1 (A.15): 0; y - t1 on [t1, t2); quadratic on [t2, t3) (xi_1 = A_1^-1 B_1); constant after t3.
  PiecewisePolynomial& p1 = b.fn_[0];
  p1 = start_zero(t1);
  add_piece(p1, t1, t1, {0.0, 1.0, 0.0, 0.0});
  const auto q1 = solve_piece(2, {{Condition::Value, t2, t2 - t1}, {Condition::Slope, t2, 1.0}, {Condition::Slope, t3, 0.0}}, t2, t3 - t2);
  add_piece(p1, t2, t2, q1);
  add_piece(p1, t3, t3, {p1.piece_value(2, t3), 0.0, 0.0, 0.0});

  // phi_2 (A.16): 0 for y < t2; quadratic on [t2, t3) from zero value and slope to slope one at
  // t3; y + d2 after t3 with d2 from continuity (the fourth row of A_2).
  PiecewisePolynomial& p2 = b.fn_[1];
  p2 = start_zero(t2);
  const auto q2 = solve_piece(2, {{Condition::Value, t2, 0.0}, {Condition::Slope, t2, 0.0}, {Condition::Slope, t3, 1.0}}, t2, t3 - t2);
  add_piece(p2, t2, t2, q2);
  add_piece(p2, t3, t3, {p2.piece_value(1, t3), 1.0, 0.0, 0.0});

  // phi_3 (A.17): 0 for y < t2; two cubics meeting at t4 with value `bump` and zero slope, each
  // starting/ending at zero value and slope (at t2 and t5); 0 after t5.
  PiecewisePolynomial& p3 = b.fn_[2];
  p3 = start_zero(t2);
  const auto q3a = solve_piece(3, {{Condition::Value, t2, 0.0}, {Condition::Slope, t2, 0.0}, {Condition::Value, t4, bump}, {Condition::Slope, t4, 0.0}}, t2, t4 - t2);
  add_piece(p3, t2, t2, q3a);
  const auto q3b = solve_piece(3, {{Condition::Value, t5, 0.0}, {Condition::Slope, t5, 0.0}, {Condition::Value, t4, bump}, {Condition::Slope, t4, 0.0}}, t4, t5 - t4);
  add_piece(p3, t4, t4, q3b);
  add_piece(p3, t5, t5, {0.0, 0.0, 0.0, 0.0});
  return b;
}

LoadBasis LoadBasis::exponential(const ExponentialLoadParams& p) {
  LoadBasis b;
  b.kind_ = LoadBasisKind::Exponential;
  b.n_ = 1;
  b.n_knots_ = 0;
  b.exp_ = p;
  return b;
}

}  // namespace epclutch::physics
