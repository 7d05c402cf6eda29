# tests/unit/netsim: delay line on a virtual clock.
hvss_add_test(NAME netsim_test
  SOURCES delay_line_test.cc delay_trace_test.cc netsim_flags_test.cc
  LIBS hvss_netsim
  LABELS unit)

# Separate executable: it links tests/support/counting_new.cc, which replaces the global operator new to count allocations.
hvss_add_test(NAME netsim_alloc_test
  SOURCES delay_line_alloc_test.cc ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cc
  LIBS hvss_netsim
  LABELS unit)
