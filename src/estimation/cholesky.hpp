// SPDX-License-Identifier: Apache-2.0
#pragma once
// The Cholesky factor the Kalman filters share (kalman.cpp, unscented_kalman.cpp): internal to
// the estimation floor.
#include <array>
#include <cmath>

#include "epclutch/estimation/kalman.hpp"

namespace epclutch::estimation::detail {

//! Cholesky factor L (lower, row-major n x n) of a; false when a is not positive definite.
template <class T>
bool cholesky(const std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates>& a, int n,
              std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates>& l) noexcept {
  using std::sqrt;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j <= i; ++j) {
      T s = a[i][j];
      for (int k = 0; k < j; ++k) s -= l[i][k] * l[j][k];
      if (i == j) {
        if (!(s > T(0))) return false;
        l[i][i] = sqrt(s);
      } else {
        l[i][j] = s / l[j][j];
      }
    }
    for (int j = i + 1; j < n; ++j) l[i][j] = T(0);
  }
  return true;
}

}  // namespace epclutch::estimation::detail
