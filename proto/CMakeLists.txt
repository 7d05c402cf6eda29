# Protobuf schemas of the versioned package hvss.v1 (scene files now; wire messages with #4).
add_library(hvss_proto hvss/v1/scene.proto)
target_link_libraries(hvss_proto PUBLIC protobuf::libprotobuf)
target_include_directories(hvss_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET hvss_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Generated code is not ours to warn about.
target_compile_options(hvss_proto PRIVATE -w)
