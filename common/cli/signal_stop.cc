#include "common/cli/signal_stop.h"

#include <ctime>

namespace hvss::cli {

SignalStop::SignalStop(std::atomic<bool>& stop) {
  sigemptyset(&set_);
  sigaddset(&set_, SIGINT);
  sigaddset(&set_, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set_, nullptr);
  thread_ = std::thread([this, &stop] {
    const timespec poll{0, 100'000'000};  // how often `done_` is looked at
    while (!done_.load(std::memory_order_relaxed)) {
      if (sigtimedwait(&set_, nullptr, &poll) > 0) stop.store(true, std::memory_order_relaxed);
    }
  });
}

SignalStop::~SignalStop() {
  done_.store(true, std::memory_order_relaxed);
  thread_.join();
}

}  // namespace hvss::cli
