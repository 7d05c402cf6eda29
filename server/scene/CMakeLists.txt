# Scene files: parse + validate (no meshes), then meshes and the simulation built from them.
add_library(hvss_scene_file scene_loader.cc)
target_include_directories(hvss_scene_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene_file PUBLIC hvss_proto)
