# Scene files: parse + validate (no meshes), then meshes and the simulation built from them.
add_library(hvss_scene_file scene_loader.cc method_names.cc)
target_include_directories(hvss_scene_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene_file PUBLIC hvss_proto)

add_library(hvss_scene scene_meshes.cc binding_finder.cc tissue_scene.cc)
target_include_directories(hvss_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene PUBLIC hvss_scene_file hvss_mesh hvss_tissue hvss_collision spdlog::spdlog)
