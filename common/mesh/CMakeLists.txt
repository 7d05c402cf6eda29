# hvss_mesh: tetrahedral mesh loading (Gmsh, VTK legacy/XML, TetGen), validation, boundary surface.
add_library(hvss_mesh STATIC
  base64.cc
  boundary_surface.cc
  gmsh_reader.cc
  mesh_loader.cc
  mesh_validation.cc
  mesh_writer.cc
  node_tag_map.cc
  pinched_vertices.cc
  tetgen_reader.cc
  text_cursor.cc
  vtk_legacy_reader.cc
  vtu_reader.cc)
target_include_directories(hvss_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_mesh PUBLIC Eigen3::Eigen spdlog::spdlog)
# pugixml parses the VTK XML (.vtu) files; only vtu_reader.cc sees it.
target_link_libraries(hvss_mesh PRIVATE pugixml::pugixml)
