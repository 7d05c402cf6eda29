# common/netsim: the deterministic delay line for latency injection (latency, jitter, loss,
# reordering, trace replay), its per-topic impairment and the shared --net-* flag set
# (docs/LATENCY.md). Below the transport (common/transport's delayed delivery) and hvss-relay
# (common/relay); depends on neither.
add_library(hvss_netsim STATIC delay_line.cc delay_trace.cc link_impairment.cc netsim_flags.cc)
target_include_directories(hvss_netsim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_netsim PUBLIC CLI11::CLI11)

