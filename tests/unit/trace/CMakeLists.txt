# tests/unit/trace: durable trace files (common/trace): framing, round trips, torn and damaged
# files, the incremental reader, the CSV text, the periodic flush of the servo trace writer, and
# the hvss-trace tool.
hvss_add_test(NAME trace_test
  SOURCES trace_file_test.cc trace_writer_flush_test.cc hvss_trace_cli_test.cc
  LIBS hvss_trace hvss_client
  LABELS unit)
add_dependencies(trace_test hvss-trace)
