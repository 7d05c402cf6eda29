add_library(hvss_response penalty_force.cc make_force.cc)
target_include_directories(hvss_response PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_response PUBLIC hvss_deformation)
