add_library(hvss_log logging.cc)
target_include_directories(hvss_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_log PUBLIC spdlog::spdlog PRIVATE protobuf::libprotobuf)
