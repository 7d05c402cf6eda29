# server/collision: preprocessing step (paper II.A) — detection + backtracking (Algorithm I).
# FCL is PRIVATE and included by fcl_mesh.cc only: <fcl/fcl.h> costs ~10 s / 400 MB per TU.
add_library(hvss_collision STATIC
  backtracking.cc
  collision_world.cc
  fcl_mesh.cc
  preprocessing.cc
  triangle_geometry.cc
  triangle_surface.cc)
target_include_directories(hvss_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_collision
  PUBLIC Eigen3::Eigen spdlog::spdlog
  PRIVATE fcl)
# The imported fcl target's headers are SYSTEM already; say so explicitly so its warnings never
# reach our -Wall -Wextra build even if CMake's NO_SYSTEM_FROM_IMPORTED is set.
get_target_property(_hvss_fcl_inc fcl INTERFACE_INCLUDE_DIRECTORIES)
if(_hvss_fcl_inc)
  target_include_directories(hvss_collision SYSTEM PRIVATE ${_hvss_fcl_inc})
endif()
