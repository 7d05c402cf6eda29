# tests/unit/haptics: map (Eq. 1 printed and corrected), commonForce estimate, smooth
# (Algorithm II printed and intended), force variance (Eq. 2).
hvss_add_test(NAME haptics_test
  SOURCES
    common_force_estimator_test.cc
    force_map_test.cc
    force_smoother_test.cc
    force_variance_test.cc
    haptic_replay_test.cc
  # hvss_experiments: the bench's replay (hvss-bench table3 and sleep measure on it).
  LIBS hvss_haptics hvss_experiments GTest::gmock
  LABELS unit)
