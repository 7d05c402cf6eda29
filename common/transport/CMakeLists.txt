# hvss_transport: DDS (Cyclone 0.10) + protobuf envelope. Cyclone's headers appear only
# in the .cc files and the internal dds_entity.h; the public headers speak protobuf and std.
add_library(hvss_transport
  codec.cc
  dds_config.cc
  mesh_codec.cc
  wire_values.cc
  participant.cc
  delayed_delivery.cc
  raw_endpoint.cc
  security_config.cc
  topics.cc)
target_include_directories(hvss_transport PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_transport
  PUBLIC hvss_proto hvss_netsim hvss_concurrency hvss_session_values
  PRIVATE hvss_envelope_idl CycloneDDS::ddsc)
# DDS Security plugins (security_config.h): Debian ships them in libddsc0debian's own folder.
find_path(HVSS_DDS_SECURITY_PLUGIN_DIR libdds_security_auth.so
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
        /usr/local/lib
  DOC "Folder of Cyclone's libdds_security_{auth,ac,crypto}.so")
if(NOT HVSS_DDS_SECURITY_PLUGIN_DIR)
  message(WARNING "Cyclone's DDS Security plugins were not found: --security will say so at run time")
  set(HVSS_DDS_SECURITY_PLUGIN_DIR "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian")
endif()
set_source_files_properties(security_config.cc PROPERTIES
  COMPILE_DEFINITIONS "HVSS_DDS_SECURITY_PLUGIN_DIR=\"${HVSS_DDS_SECURITY_PLUGIN_DIR}\"")
