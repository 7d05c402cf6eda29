# tests/unit/transport: wire encode/validate (pure, unit) and real DDS on loopback (integration).
hvss_add_test(NAME transport_codec_test
  SOURCES
    codec_test.cc
    wire_values_test.cc
    dds_config_test.cc
    mesh_codec_test.cc
    security_config_test.cc
  LIBS hvss_transport hvss_log
  LABELS unit)

# Creates participants on the embedded loopback config; each test process picks its own domain id
# and partition, so CTest may run these in parallel.
hvss_add_test(NAME transport_test
  SOURCES
    dds_exchange_test.cc
    latency_test.cc
    seat_ownership_test.cc
  # Cyclone directly too: one test writes an envelope the transport's own writer refuses.
  LIBS hvss_transport hvss_envelope_idl CycloneDDS::ddsc
  LABELS integration
  TIMEOUT 120)

# The network sides' pure logic (no DDS): the server's fixed-rate schedule, the client's mesh
# receiver.
hvss_add_test(NAME network_logic_test
  SOURCES
    fixed_rate_schedule_test.cc
    mesh_receiver_test.cc
  LIBS hvss_server_network hvss_client_network
  LABELS unit)
