# common/trace: durable trace files (docs/RELIABILITY.md) -- checksummed, length-delimited records
# (record_framing.h, proto/hvss/v1/trace.proto), their writer and reader, CSV rows, and the
# hvss-trace tool (check / csv).
find_package(ZLIB REQUIRED)
add_library(hvss_trace
  csv_rows.cc
  record_framing.cc
  trace_file_writer.cc
  trace_output.cc
  trace_reader.cc)
target_include_directories(hvss_trace PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_trace PUBLIC hvss_proto PRIVATE ZLIB::ZLIB)

add_executable(hvss-trace hvss_trace.cc)
target_link_libraries(hvss-trace PRIVATE hvss_trace hvss_cli spdlog::spdlog)
