# tests/unit/stability: client stability under latency: watchdog, passivity guard, and
# both inside the servo tick.
hvss_add_test(NAME stability_test
  SOURCES feedback_watchdog_test.cc passivity_controller_test.cc servo_guard_test.cc
  LIBS hvss_client
  LABELS stability)

# Separate executable: it links tests/support/counting_new.cc, which replaces the global operator new to count allocations.
hvss_add_test(NAME stability_alloc_test
  SOURCES servo_guard_alloc_test.cc ${PROJECT_SOURCE_DIR}/tests/support/counting_new.cc
  LIBS hvss_client
  LABELS stability)
