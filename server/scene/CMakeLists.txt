# The simulation built from a scene's meshes (common/scene: the file and the meshes themselves).
add_library(hvss_scene binding_finder.cc tissue_scene.cc)
target_include_directories(hvss_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_scene PUBLIC hvss_scene_meshes hvss_tissue hvss_collision spdlog::spdlog)
