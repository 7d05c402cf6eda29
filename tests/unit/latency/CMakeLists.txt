# tests/unit/latency: closed loop under injected latency.
# The closed loop is the bench's own (bench/hvss_bench/latency_loop.cc, library
# hvss_experiments).
hvss_add_test(NAME latency_loop_test
  SOURCES latency_loop_test.cc
  LIBS hvss_experiments
  LABELS stability)
