# Multi-seat sessions (issue #7): real hvss-server / hvss-client / hvss-observe processes on a DDS
# domain and session of their own (label multiseat).
hvss_add_test(NAME observer_test
  SOURCES observer_test.cc ${PROJECT_SOURCE_DIR}/tests/support/child_process.cc
  LIBS hvss_mesh nlohmann_json::nlohmann_json TIMEOUT 120 LABELS multiseat)
add_dependencies(observer_test hvss-server hvss-client hvss-observe)
