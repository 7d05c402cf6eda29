add_library(hvss_response penalty_force.cc make_force.cc)
target_include_directories(hvss_response PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_response PUBLIC hvss_deformation)
target_sources(hvss_response PRIVATE insert_spring_force.cc deformable_model_force.cc)
