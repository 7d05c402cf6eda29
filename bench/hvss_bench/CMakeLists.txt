add_executable(hvss-bench main.cc scene_run.cc table3.cc latency_loop.cc latency_sweep.cc
               stability.cc hertz.cc scene_variant.cc reference.cc pareto_front.cc pareto.cc
               scaling.cc sleep_region.cc haptic_replay.cc)
# hvss_client + hvss_netsim + hvss_session + hvss_transport: the latency subcommand runs the
# client's servo tick, the delay line, the server's session core and the wire conversions
# in-process (no DDS participant is made).
target_link_libraries(hvss-bench PRIVATE hvss_loop hvss_session hvss_haptics hvss_cli hvss_client
                      hvss_netsim hvss_transport nlohmann_json::nlohmann_json)
target_compile_definitions(hvss-bench PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
