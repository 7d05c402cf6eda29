hvss_add_test(NAME pipeline_test
  SOURCES trajectory_test.cc penalty_contact_test.cc kidney_scene_test.cc multi_tool_test.cc
  LIBS hvss_loop GTest::gmock LABELS unit)
