#pragma once
// Turns SIGINT/SIGTERM into a stop flag without a signal handler: the signals are blocked in every
// thread (construct this before any other thread exists, DDS's included, so they all inherit the
// mask) and one thread of its own takes them with sigtimedwait. Nothing runs in signal context and
// nothing needs a global. Used by hvss-client and hvss-observe.

#include <atomic>
#include <csignal>
#include <thread>

namespace hvss::cli {

class SignalStop {
 public:
  explicit SignalStop(std::atomic<bool>& stop);
  ~SignalStop();
  SignalStop(const SignalStop&) = delete;
  SignalStop& operator=(const SignalStop&) = delete;

 private:
  sigset_t set_{};
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace hvss::cli
