# Multi-seat sessions with the real binaries on real DDS: seats, liveliness, takeover,
# session isolation (seats_test.cc), observers and late joiners (observer_test.cc).
hvss_add_test(NAME multiseat_test SOURCES seats_test.cc
  LIBS nlohmann_json::nlohmann_json TIMEOUT 90 LABELS multiseat)
add_dependencies(multiseat_test hvss-server hvss-client)
hvss_add_test(NAME observer_test SOURCES observer_test.cc
  LIBS hvss_mesh nlohmann_json::nlohmann_json TIMEOUT 120 LABELS multiseat)
add_dependencies(observer_test hvss-server hvss-client hvss-observe)
