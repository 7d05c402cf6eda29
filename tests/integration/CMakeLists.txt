hvss_add_test(NAME server_cli_test SOURCES server_cli_test.cc
  LIBS nlohmann_json::nlohmann_json GTest::gmock LABELS integration)
add_dependencies(server_cli_test hvss-server)
hvss_add_test(NAME network_loop_test SOURCES network_loop_test.cc
  LIBS nlohmann_json::nlohmann_json TIMEOUT 60 LABELS integration)
add_dependencies(network_loop_test hvss-server hvss-client)
# Latency injection: hvss-relay between two domains, and hvss-client's own --net-* flags.
hvss_add_test(NAME latency_relay_test SOURCES latency_relay_test.cc
  LIBS nlohmann_json::nlohmann_json TIMEOUT 120 LABELS integration)
add_dependencies(latency_relay_test hvss-server hvss-client hvss-relay)
# The session the asan and tsan stages run (CMakePresets.json asan-session, tsan-session).
hvss_add_test(NAME sanitized_session_test
  # scene_variant.cc alone, not hvss_experiments: the tsan stage builds this test and little else.
  SOURCES sanitized_session_test.cc ${PROJECT_SOURCE_DIR}/bench/hvss_bench/scene_variant.cc
  LIBS hvss_loop nlohmann_json::nlohmann_json TIMEOUT 300 LABELS integration)
add_dependencies(sanitized_session_test hvss-server hvss-client)
