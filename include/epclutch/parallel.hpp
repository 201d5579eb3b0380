// SPDX-License-Identifier: Apache-2.0
#pragma once
//! Work on threads that cannot end in std::terminate: each share runs guarded, the first
//! exception any share threw (a std::bad_alloc among them) is rethrown on the calling thread
//! once every thread has joined, so that it becomes the command's own message (exit 1, "out of
//! memory: ...") and the output folder is cleaned up as on any error. A thread the system
//! cannot start leaves its share to the calling thread. Not for the real-time core.

#include <exception>
#include <system_error>
#include <thread>
#include <vector>

namespace epclutch {

//! f(t) for every share t in [0, shares): share 0 on the calling thread, the others each on a
//! thread of its own; returns when all are done, rethrowing the first share's exception.
template <class F>
void run_shares(int shares, F&& f) {
  if (shares < 1) shares = 1;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(shares));
  auto guarded = [&](int t) noexcept {
    try {
      f(t);
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  int started = 1;
  try {
    pool.reserve(static_cast<std::size_t>(shares - 1));
    for (; started < shares; ++started) pool.emplace_back(guarded, started);
  } catch (const std::exception&) {
    // no memory or no thread for the rest: the calling thread runs their shares below
  }
  guarded(0);
  for (auto& th : pool) th.join();
  for (int t = started; t < shares; ++t) guarded(t);
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace epclutch
