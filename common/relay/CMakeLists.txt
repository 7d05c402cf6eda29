# hvss-relay (relay.h): a bridge between two DDS domains through the delay line, above both
# common/transport and common/netsim.
add_library(hvss_relay STATIC relay.cc)
target_include_directories(hvss_relay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_relay PUBLIC hvss_netsim hvss_transport)
add_executable(hvss-relay relay_main.cc)
target_link_libraries(hvss-relay PRIVATE hvss_relay hvss_cli nlohmann_json::nlohmann_json)
