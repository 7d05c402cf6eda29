# Protobuf schemas of the versioned package hvss.v1: scene files, wire messages, trace records.
add_library(hvss_proto hvss/v1/scene.proto hvss/v1/wire.proto hvss/v1/trace.proto)
target_link_libraries(hvss_proto PUBLIC protobuf::libprotobuf)
target_include_directories(hvss_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET hvss_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Generated code is not ours to warn about.
target_compile_options(hvss_proto PRIVATE -w)

# The DDS envelope: idlc_generate() makes an INTERFACE target carrying the generated C
# sources; wrapping it in a static library compiles them once, without our warnings, and keeps
# Cyclone's include path marked SYSTEM for the few translation units that use it.
idlc_generate(TARGET hvss_envelope_idl_gen FILES dds/hvss_envelope.idl)
add_library(hvss_envelope_idl STATIC)
target_link_libraries(hvss_envelope_idl PRIVATE hvss_envelope_idl_gen PUBLIC CycloneDDS::ddsc)
target_include_directories(hvss_envelope_idl SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_compile_options(hvss_envelope_idl PRIVATE -w)
set_target_properties(hvss_envelope_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
