# The networked server: the simulation loop driven over DDS (common/transport).
add_library(hvss_server_network networked_server.cc)
target_include_directories(hvss_server_network PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_server_network PUBLIC hvss_session hvss_transport hvss_realtime PRIVATE hvss_log
                      Threads::Threads)
