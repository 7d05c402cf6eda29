# Scene files below both client and server: parse + validate (no meshes), the meshes with their
# boundary surfaces, and the scripted tool paths (the built-in press_tumour path from the meshes).
# hvss-client and hvss-observe take these and link no server code.
add_library(hvss_scene_file scene_loader.cc method_names.cc)
target_include_directories(hvss_scene_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene_file PUBLIC hvss_proto)

add_library(hvss_scene_meshes scene_meshes.cc trajectory.cc press_path.cc)
target_include_directories(hvss_scene_meshes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene_meshes PUBLIC hvss_scene_file hvss_mesh Eigen3::Eigen
                      spdlog::spdlog)
