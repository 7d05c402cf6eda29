add_executable(hvss-server main.cc)
target_link_libraries(hvss-server PRIVATE hvss_loop hvss_session hvss_server_network hvss_cli nlohmann_json::nlohmann_json)
