add_library(hvss_cli command_line.cc json_file.cc signal_stop.cc)
target_include_directories(hvss_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_cli PUBLIC CLI11::CLI11 hvss_log Threads::Threads nlohmann_json::nlohmann_json)
