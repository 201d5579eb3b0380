// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Sizes as checked arithmetic: a count that is a product (grid points, runs x configurations,
//! rows x columns, samples x steps) is computed here, where an overflow is seen instead of
//! wrapping (a grid of 2^64 points wrapped to 0 and divided by it). Allocation-free, noexcept.

#include <limits>
#include <optional>
#include <type_traits>

namespace epclutch {

//! a * b, or nullopt where it does not fit T.
template <class T>
  requires std::is_integral_v<T>
constexpr std::optional<T> checked_mul(T a, T b) noexcept {
  T r{};
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}
//! a + b, or nullopt where it does not fit T.
template <class T>
  requires std::is_integral_v<T>
constexpr std::optional<T> checked_add(T a, T b) noexcept {
  T r{};
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}
//! a * b, or the largest T where it does not fit (for a count compared against a limit).
template <class T>
  requires std::is_integral_v<T>
constexpr T saturating_mul(T a, T b) noexcept {
  const auto r = checked_mul(a, b);
  return r ? *r : std::numeric_limits<T>::max();
}

}  // namespace epclutch
