hvss_add_test(NAME methods_insert_test
  SOURCES inserted_springs_test.cc block_press_test.cc methods_scene_test.cc
  LIBS hvss_loop GTest::gmock LABELS unit)
