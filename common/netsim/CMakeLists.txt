# common/netsim: the deterministic delay line of issue #5 (latency, jitter, loss, reordering,
# trace replay) used in-process and by hvss-relay. Owned by the #5 work.
add_library(hvss_netsim STATIC delay_line.cc delay_trace.cc)
target_include_directories(hvss_netsim PUBLIC ${PROJECT_SOURCE_DIR})
