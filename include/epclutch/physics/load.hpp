// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Clutch load characteristic, thesis Section 3.5 (3.24)-(3.26), Appendix A (A.14)-(A.21),
//! and the exponential load of Chapter 4 (4.2).
//!
//! f_l(y) = phi(y)^T theta (3.24)/(A.14). The spline bases are built from their knot
//! conditions (never typed-in coefficients, THESIS-NOTES.md), so other knots work the same way
//! (the Multiple Model Scheme of 3.5). Evaluation is allocation-free and templated on the scalar.

#include <array>
#include <optional>
#include <cmath>
#include <span>
#include <string_view>

#include "epclutch/physics/pressure_ratio.hpp"  // EPCLUTCH_INLINE

namespace epclutch::physics {

inline constexpr int kMaxBasisFunctions = 4;
inline constexpr int kMaxPieces = 5;

//! A piecewise polynomial of degree <= 3. Piece i covers [breaks[i-1], breaks[i]) (piece 0 from
//! -inf, the last to +inf) and is stored in its local coordinate s = x - origin[i]:
//! p_i(x) = c0 + c1 s + c2 s^2 + c3 s^3.
struct PiecewisePolynomial {
  int pieces = 1;                                    //!< number of pieces
  std::array<double, kMaxPieces - 1> breaks{};       //!< interior break points, increasing [m]
  std::array<double, kMaxPieces> origin{};           //!< expansion point of each piece [m]
  std::array<std::array<double, 4>, kMaxPieces> c{}; //!< local coefficients of each piece

  //! Index of the piece holding x.
  template <class T>
  int piece_of(const T& x) const {
    int i = 0;
    while (i < pieces - 1 && x >= T(breaks[static_cast<std::size_t>(i)])) ++i;
    return i;
  }
  //! Value of piece i at x (also outside its interval: used to check knot conditions).
  template <class T>
  T piece_value(int i, const T& x) const {
    const auto& k = c[static_cast<std::size_t>(i)];
    const T s = x - T(origin[static_cast<std::size_t>(i)]);
    return T(k[0]) + s * (T(k[1]) + s * (T(k[2]) + s * T(k[3])));
  }
  //! Slope d/dx of piece i at x.
  template <class T>
  T piece_slope(int i, const T& x) const {
    const auto& k = c[static_cast<std::size_t>(i)];
    const T s = x - T(origin[static_cast<std::size_t>(i)]);
    return T(k[1]) + s * (T(2.0 * k[2]) + s * T(3.0 * k[3]));
  }
  template <class T>
  T value(const T& x) const { return piece_value(piece_of(x), x); }
  template <class T>
  T slope(const T& x) const { return piece_slope(piece_of(x), x); }
  //! Coefficients of piece i in the absolute coordinate x, highest power first, as the thesis
  //! prints its eta_i / xi_i ([a, b, c, d] for a x^3 + b x^2 + c x + d, trimmed to the degree).
  std::array<double, 4> absolute_coefficients(int i) const;
};

//! Parameters of the exponential load (4.2): f_l(y) = K_l (1 - e^{-L_l y}) - M_l y.
struct ExponentialLoadParams {
  double k = 4000.0;    //!< K_l [N] (Table 4.3 prints N/m; the term K_l (1 - e^{-L_l y}) is a force)
  double l = 500.0;     //!< L_l [1/m]
  double m = 20000.0;   //!< M_l [N/m]
};

enum class LoadBasisKind { ThesisCh3, AppendixA, Exponential };

//! A basis phi(y) = (phi_1 ... phi_n): the two-spline basis of 3.5, the three-spline basis of
//! Appendix A, or the exponential load of (4.2) as a one-element basis (phi_1 = f_l, theta = [1]).
class LoadBasis {
 public:
  //! Everything a basis holds: what `epclutch ecu-config` writes, so that a basis is a constant
  //! expression on the target (its splines computed on the host, none at start-up).
  struct Parts {
    LoadBasisKind kind = LoadBasisKind::ThesisCh3;
    int n = 0;        //!< basis functions
    int n_knots = 0;  //!< knots used of `knots`
    std::array<double, 4> knots{};
    std::array<PiecewisePolynomial, kMaxBasisFunctions> fn{};
    ExponentialLoadParams exp{};
  };
  LoadBasis() = default;
  //! The basis of `parts()` (of a basis built by the functions below): the same basis, bit for bit.
  constexpr explicit LoadBasis(const Parts& p) noexcept : kind_(p.kind), n_(p.n), n_knots_(p.n_knots), knots_(p.knots), fn_(p.fn), exp_(p.exp) {}
  Parts parts() const noexcept { return {kind_, n_, n_knots_, knots_, fn_, exp_}; }

  //! Two B-splines of 3.5, (3.25)/(3.26): knots t1 < t2 < t3 (default 0, 0.5, 8 mm);
  //! phi_1 rises to `magnitude` (400) at t2 with zero slope; phi_2 is linear with slope
  //! `slope` (1e5, THESIS-NOTES.md) on [t1, t2), quadratic to zero slope at t3.
  //! Empty when the knots are not valid (knots_problem says why). No exceptions: the core floors
  //! build with -fno-exceptions; the io floor turns an empty result into its InputError.
  static std::optional<LoadBasis> thesis_ch3(std::span<const double> knots, double magnitude = 400.0, double slope = 1e5) noexcept;
  static LoadBasis thesis_ch3() noexcept { return *thesis_ch3(default_knots(LoadBasisKind::ThesisCh3)); }
  //! Three B-splines of Appendix A, (A.15)-(A.20): knots t1 < t2 < t3 < t4 (default 0, 2, 8.5,
  //! 11.5 mm), t5 = 2 t4 - t2; the bump phi_3 reaches `bump` (1 mm) at t4.
  static std::optional<LoadBasis> appendix_a(std::span<const double> knots, double bump = 1e-3) noexcept;
  static LoadBasis appendix_a() noexcept { return *appendix_a(default_knots(LoadBasisKind::AppendixA)); }
  //! nullptr when `knots` make a basis of `kind`, else why not (static text).
  static const char* knots_problem(LoadBasisKind kind, std::span<const double> knots) noexcept;
  //! The exponential load (4.2) as phi_1.
  static LoadBasis exponential(const ExponentialLoadParams& p) noexcept;

  //! The thesis's knots for a basis kind [m]; empty for the exponential load.
  static std::span<const double> default_knots(LoadBasisKind kind);
  //! Basis name as used in files and on the command line: thesis-ch3, appendix-a, exponential.
  static std::string_view name_of(LoadBasisKind kind);
  //! The kind named `name` in scenario files and options (the inverse of name_of), or nothing.
  static std::optional<LoadBasisKind> kind_of(std::string_view name) noexcept;

  LoadBasisKind kind() const noexcept { return kind_; }
  std::string_view name() const noexcept { return name_of(kind_); }
  int size() const noexcept { return n_; }
  std::span<const double> knots() const noexcept { return {knots_.data(), static_cast<std::size_t>(n_knots_)}; }
  const ExponentialLoadParams& exponential_params() const noexcept { return exp_; }
  const PiecewisePolynomial& spline(int i) const { return fn_[static_cast<std::size_t>(i)]; }

  //! phi(y) into phi[0 .. size()-1].
  template <class T>
  void evaluate(const T& y, T* phi) const {
    if (kind_ == LoadBasisKind::Exponential) {
      using std::exp;
      phi[0] = T(exp_.k) * (T(1.0) - exp(-T(exp_.l) * y)) - T(exp_.m) * y;
      return;
    }
    for (int i = 0; i < n_; ++i) phi[i] = fn_[static_cast<std::size_t>(i)].value(y);
  }
  //! phi'(y) into dphi[0 .. size()-1].
  template <class T>
  void evaluate_slope(const T& y, T* dphi) const {
    if (kind_ == LoadBasisKind::Exponential) {
      using std::exp;
      dphi[0] = T(exp_.k * exp_.l) * exp(-T(exp_.l) * y) - T(exp_.m);
      return;
    }
    for (int i = 0; i < n_; ++i) dphi[i] = fn_[static_cast<std::size_t>(i)].slope(y);
  }

 private:
  LoadBasisKind kind_ = LoadBasisKind::ThesisCh3;
  int n_ = 0;
  int n_knots_ = 0;
  std::array<double, 4> knots_{};
  std::array<PiecewisePolynomial, kMaxBasisFunctions> fn_{};
  ExponentialLoadParams exp_{};
};

//! f_l(y) = phi(y)^T theta (3.24)/(A.14) for weights th of any scalar type [N].
template <class T, class W>
EPCLUTCH_INLINE T load_force(const LoadBasis& b, const T& y, const W* th) {
  std::array<T, kMaxBasisFunctions> phi{};
  b.evaluate(y, phi.data());
  T f = T(0.0);
  for (int i = 0; i < b.size(); ++i) f += phi[static_cast<std::size_t>(i)] * T(th[i]);
  return f;
}

//! f_l'(y) = phi'(y)^T theta [N/m].
template <class T, class W>
EPCLUTCH_INLINE T load_slope(const LoadBasis& b, const T& y, const W* th) {
  std::array<T, kMaxBasisFunctions> dphi{};
  b.evaluate_slope(y, dphi.data());
  T f = T(0.0);
  for (int i = 0; i < b.size(); ++i) f += dphi[static_cast<std::size_t>(i)] * T(th[i]);
  return f;
}

//! A clutch load f_l(y) = phi(y)^T theta (3.24) with its weights.
struct LoadModel {
  LoadBasis basis = LoadBasis::thesis_ch3();
  std::array<double, kMaxBasisFunctions> theta{4.0, 5.0, 0.0, 0.0};  //!< weights theta [-]

  //! f_l(y) [N] with weights th (any scalar type, for adaptation and identification).
  template <class T, class W>
  T force_with(const T& y, const W* th) const {
    return load_force(basis, y, th);
  }
  //! f_l(y) [N], (3.24)/(A.14)/(4.2).
  template <class T>
  T force(const T& y) const {
    return load_force(basis, y, theta.data());
  }
  //! f_l'(y) [N/m].
  template <class T>
  T force_slope(const T& y) const {
    return load_slope(basis, y, theta.data());
  }
};

}  // namespace epclutch::physics
