# tests/unit/method_stability: the methods' stability envelopes and the server's stability guard
# (docs/RESULTS.md). The run and its verdicts are the bench's own (bench/hvss_bench/stability.cc,
# library hvss_experiments).
hvss_add_test(NAME stability_envelope_test
  SOURCES stability_envelope_test.cc
  LIBS hvss_experiments
  LABELS stability)
