add_library(hvss_loop simulation.cc press_path.cc stability_guard.cc)
target_include_directories(hvss_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_loop PUBLIC hvss_scene hvss_deformation hvss_response hvss_collision
                      hvss_trace)
