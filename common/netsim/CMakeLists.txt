# common/netsim: the deterministic delay line of issue #5 (latency, jitter, loss, reordering,
# trace replay) used in-process and by hvss-relay, its per-topic impairment and the shared
# --net-* flag set. Owned by the #5 work.
add_library(hvss_netsim STATIC delay_line.cc delay_trace.cc link_impairment.cc netsim_flags.cc)
target_include_directories(hvss_netsim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_netsim PUBLIC CLI11::CLI11)
