# hvss_haptics: post-processing of the force-feedback step for the client's 1 kHz servo loop:
# the map step (Eq. 1, printed and corrected), the online commonForce estimate, the smooth step
# (Algorithm II, printed and as intended) and the force-quality metric (Eq. 2).
add_library(hvss_haptics STATIC
  common_force_estimator.cc
  force_map.cc
  force_smoother.cc
  force_variance.cc)
target_include_directories(hvss_haptics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_haptics PUBLIC Eigen3::Eigen)
