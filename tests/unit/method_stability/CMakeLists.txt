# tests/unit/method_stability: the methods' stability envelopes and the server's stability guard
# (docs/RESULTS.md). The run and its verdicts are the bench's own (bench/hvss_bench/stability.cc),
# compiled in here so the test does not depend on HVSS_BUILD_BENCH.
hvss_add_test(NAME stability_envelope_test
  SOURCES stability_envelope_test.cc ${PROJECT_SOURCE_DIR}/bench/hvss_bench/stability.cc
  LIBS hvss_loop nlohmann_json::nlohmann_json
  LABELS stability)
