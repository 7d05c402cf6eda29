# hvss_transport: DDS (Cyclone 0.10) + protobuf envelope (issue #4). Cyclone's headers appear only
# in the .cc files and the internal dds_entity.h; the public headers speak protobuf and std.
add_library(hvss_transport
  codec.cc
  dds_config.cc
  mesh_codec.cc
  participant.cc
  delayed_delivery.cc
  raw_endpoint.cc
  topics.cc)
target_include_directories(hvss_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_transport
  PUBLIC hvss_proto hvss_netsim
  PRIVATE hvss_envelope_idl CycloneDDS::ddsc)
