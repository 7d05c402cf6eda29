add_executable(server_step_bench server_step_bench.cc)
target_link_libraries(server_step_bench PRIVATE hvss_loop benchmark::benchmark)
target_compile_definitions(server_step_bench PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
