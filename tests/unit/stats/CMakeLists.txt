# tests/unit/stats: the timing statistics the programs report (medians, p99).
hvss_add_test(NAME stats_test
  SOURCES log_histogram_test.cc
  LABELS unit)
