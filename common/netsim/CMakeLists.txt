# common/netsim: the deterministic delay line for latency injection (latency, jitter, loss,
# reordering, trace replay) used in-process and by hvss-relay, its per-topic impairment and the
# shared --net-* flag set (docs/LATENCY.md).
add_library(hvss_netsim STATIC delay_line.cc delay_trace.cc link_impairment.cc netsim_flags.cc)
target_include_directories(hvss_netsim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_netsim PUBLIC CLI11::CLI11)

# hvss-relay (relay.h): the bridge needs the transport, which itself uses the delay line, so it
# is a library of its own on top of both.
add_library(hvss_relay STATIC relay.cc)
target_link_libraries(hvss_relay PUBLIC hvss_netsim hvss_transport)
add_executable(hvss-relay relay_main.cc)
target_link_libraries(hvss-relay PRIVATE hvss_relay hvss_cli nlohmann_json::nlohmann_json)
