# tests/unit/latency: closed loop under injected latency.
# The closed loop is the bench's own (bench/hvss_bench/latency_loop.cc), compiled in here so the
# test does not depend on HVSS_BUILD_BENCH.
hvss_add_test(NAME latency_loop_test
  SOURCES latency_loop_test.cc ${PROJECT_SOURCE_DIR}/bench/hvss_bench/latency_loop.cc
  LIBS hvss_session hvss_client hvss_netsim hvss_transport
  LABELS stability)
