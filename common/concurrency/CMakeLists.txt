# hvss_concurrency: single-writer handover structures between threads (docs/ARCHITECTURE.md):
# a wait-free triple buffer for latest values and a bounded SPSC ring for streams (trace rows).
add_library(hvss_concurrency INTERFACE)
target_include_directories(hvss_concurrency INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_concurrency INTERFACE Threads::Threads)
