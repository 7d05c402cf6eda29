hvss_add_test(NAME server_cli_test SOURCES server_cli_test.cc
  LIBS nlohmann_json::nlohmann_json GTest::gmock LABELS integration)
add_dependencies(server_cli_test hvss-server)
