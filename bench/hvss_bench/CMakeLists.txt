add_executable(hvss-bench main.cc scene_run.cc table3.cc)
target_link_libraries(hvss-bench PRIVATE hvss_loop hvss_haptics hvss_cli nlohmann_json::nlohmann_json)
target_compile_definitions(hvss-bench PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
