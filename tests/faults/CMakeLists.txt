# tests/faults (label faults, docs/RELIABILITY.md): real hvss-server / hvss-client processes on real
# DDS, each test on a domain id and session of its own, loopback only; faults injected from outside:
# kill -9, Cyclone's transmit-loss injection, a killed trace writer.
hvss_add_test(NAME server_kill_test SOURCES server_kill_test.cc
  LIBS hvss_trace nlohmann_json::nlohmann_json TIMEOUT 300 LABELS faults)
add_dependencies(server_kill_test hvss-server hvss-client)
hvss_add_test(NAME lossy_network_test SOURCES lossy_network_test.cc
  LIBS hvss_trace nlohmann_json::nlohmann_json TIMEOUT 300 LABELS faults)
add_dependencies(lossy_network_test hvss-server hvss-client)
hvss_add_test(NAME client_kill_trace_test SOURCES client_kill_trace_test.cc
  LIBS hvss_client hvss_trace nlohmann_json::nlohmann_json TIMEOUT 120
  LABELS faults)
add_dependencies(client_kill_trace_test hvss-client hvss-trace)
