# server/tissue: the tissue model (Teschner et al. 2004 mass points, or corotational FEM per body)
# and its integrators.
# Plain C++ structs in, no protobuf: the scene stage converts.
add_library(hvss_tissue STATIC
  active_region.cc
  coarse_space.cc
  constraint_set.cc
  corotational_tet.cc
  implicit_euler_integrator.cc
  mass_point_model.cc
  material_calibration.cc
  model_builder.cc
  corotational_rows.cc
  linearised_system.cc
  sparse_factor.cc
  verlet_integrator.cc
)
target_include_directories(hvss_tissue PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_tissue PUBLIC Eigen3::Eigen spdlog::spdlog)
