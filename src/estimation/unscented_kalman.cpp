// The unscented Kalman filter's prediction (the sigma points through the model); its front, the
// correction and the noise are the EKF's (kalman.cpp).
#include <algorithm>
#include <cmath>

#include "cholesky.hpp"
#include "epclutch/estimation/kalman.hpp"

namespace epclutch::estimation {

using detail::cholesky;

// --- UKF -------------------------------------------------------------------------------------

template <class T>
void BasicUnscentedKalmanFilter<T>::predict() noexcept {
  using std::sqrt;
  const int n = this->n_;
  const auto& b = this->p_.base;
  const auto& sc = this->scale_;
  auto& p = this->x_.p;
  std::array<std::array<T, kMaxKalmanStates>, kMaxKalmanStates> l{};
  if (!cholesky(p, n, l)) {
    // lost to rounding (float): once more with a jitter of 1e-6 of the mean variance
    T tr = 0;
    for (int i = 0; i < n; ++i) tr += p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)];
    for (int i = 0; i < n; ++i) p[static_cast<std::size_t>(i)][static_cast<std::size_t>(i)] += T(1e-6) * tr / T(n);
    if (!cholesky(p, n, l)) {
      p[0][0] = T(NAN);  // not positive definite: the status reports it
      return;
    }
  }
  KalmanVector<T> mean;
  this->to_vector(mean);
  // sigma points mean +- sqrt(n) L e_k, physical units; masses kept positive
  std::array<KalmanVector<T>, 2 * kMaxKalmanStates> pts{};
  const T spread = sqrt(T(n));
  const auto& c = b.model.chamber;
  const T m_min = T(1e-3 * physics::mass_from_pressure(c, c.ambient_pressure, c.volume_a0));
  for (int k = 0; k < n; ++k) {
    for (int sgn = 0; sgn < 2; ++sgn) {
      auto& q = pts[static_cast<std::size_t>(2 * k + sgn)];
      for (int i = 0; i < n; ++i) {
        const auto ai = static_cast<std::size_t>(i);
        const T dx = spread * l[ai][static_cast<std::size_t>(k)] * sc[ai];
        q[ai] = mean[ai] + (sgn == 0 ? dx : -dx);
      }
      q[2] = std::max(q[2], m_min);
      q[3] = std::max(q[3], m_min);
      q[4] = std::clamp(q[4], T(-1), T(1));
      q[0] = std::clamp(q[0], T(0), T(b.model.stroke));
      for (int i = this->d_index_ + 1; i < n; ++i) q[static_cast<std::size_t>(i)] = std::max(q[static_cast<std::size_t>(i)], T(0.05));
    }
  }
  const int np = 2 * n;
  for (int s = 0; s < this->steps_; ++s) {
    T os = 0, oe = 0;
    this->openings(s, os, oe);
    for (int k = 0; k < np; ++k) this->model_step(pts[static_cast<std::size_t>(k)], os, oe, nullptr);
  }
  const T w = T(1) / T(np);
  KalmanVector<T> avg{};
  for (int k = 0; k < np; ++k) {
    for (int i = 0; i < n; ++i) avg[static_cast<std::size_t>(i)] += w * pts[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
  }
  for (int r = 0; r < n; ++r) {
    for (int cc = 0; cc <= r; ++cc) {
      T s = 0;
      for (int k = 0; k < np; ++k) {
        const auto& q = pts[static_cast<std::size_t>(k)];
        s += (q[static_cast<std::size_t>(r)] - avg[static_cast<std::size_t>(r)]) * (q[static_cast<std::size_t>(cc)] - avg[static_cast<std::size_t>(cc)]);
      }
      s = w * s / (sc[static_cast<std::size_t>(r)] * sc[static_cast<std::size_t>(cc)]);
      p[static_cast<std::size_t>(r)][static_cast<std::size_t>(cc)] = s;
      p[static_cast<std::size_t>(cc)][static_cast<std::size_t>(r)] = s;
    }
  }
  this->from_vector(avg);
}

template class BasicUnscentedKalmanFilter<double>;
template class BasicUnscentedKalmanFilter<float>;

}  // namespace epclutch::estimation
