# DDS Security: Cyclone's shipped plugins with the test PKI of
# deploy/security/make_test_pki.sh, made into a temporary folder at test time; real processes on
# a DDS domain and session of their own (label security).
hvss_add_test(NAME security_test
  SOURCES security_test.cc
  LIBS nlohmann_json::nlohmann_json TIMEOUT 180 LABELS security)
add_dependencies(security_test hvss-server hvss-client hvss-observe)
