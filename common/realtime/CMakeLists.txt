# hvss_realtime: SCHED_FIFO, memory lock, stack pre-fault, CPU pin and the RLIMIT_RTTIME cap of
# one loop thread (realtime.h), for the client's servo thread and the server's simulation thread.
add_library(hvss_realtime STATIC realtime.cc)
target_include_directories(hvss_realtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_realtime PUBLIC nlohmann_json::nlohmann_json PRIVATE CLI11::CLI11
                      Threads::Threads)
