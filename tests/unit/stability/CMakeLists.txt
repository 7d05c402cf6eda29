# tests/unit/stability: client stability under latency (issue #5): watchdog, passivity guard.
hvss_add_test(NAME stability_test
  SOURCES feedback_watchdog_test.cc passivity_controller_test.cc
  LIBS hvss_client
  LABELS stability)
