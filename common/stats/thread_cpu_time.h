#pragma once
// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID), for the "CPU ms per simulated ms"
// figures: unlike wall time it does not count the time other processes on a loaded machine take.

#include <time.h>

namespace hvss::stats {

inline double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// CPU time of the whole process (CLOCK_PROCESS_CPUTIME_ID): equal to the thread's over a stretch
// where only the calling thread works, so comparing the two checks that a library ran on it alone.
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace hvss::stats
