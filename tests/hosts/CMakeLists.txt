# Across hosts: server and clients in network namespaces of their own, joined by veth
# pairs on a bridge, with the LAN config deploy/cyclonedds/lan.xml (label hosts; needs root).
hvss_add_test(NAME hosts_test
  SOURCES hosts_test.cc
  LIBS nlohmann_json::nlohmann_json TIMEOUT 180 LABELS hosts)
add_dependencies(hosts_test hvss-server hvss-client hvss-observe)
