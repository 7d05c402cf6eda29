#pragma once
// Independent runs of an experiment on `jobs` threads (the runs share nothing: each builds its own
// scene and simulation). Results keep the order of the cases; the first exception a run threw is
// rethrown after every thread has finished.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace hvss::bench {

template <class Result, class Case, class Run>
std::vector<Result> run_parallel(const std::vector<Case>& cases, int jobs, const Run& run) {
  std::vector<Result> results(cases.size());
  std::vector<std::exception_ptr> errors(cases.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < cases.size();) {
      try {
        results[i] = run(cases[i], i);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::jthread> pool;
  for (int j = 1; j < std::max(1, jobs); ++j) pool.emplace_back(worker);
  worker();
  pool.clear();  // joins
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return results;
}

}  // namespace hvss::bench
