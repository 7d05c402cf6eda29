hvss_add_test(NAME methods_contact_test
  SOURCES sphere_penetration_test.cc contact_surface_test.cc kidney_contact_test.cc
    tool_stiffness_test.cc
  LIBS hvss_loop GTest::gmock LABELS unit)
# The 9 deformation x force combinations on the kidney's press_tumour path, one CTest case each
# (about 6 s of CPU each in Release), so CTest can run them in parallel.
hvss_add_test(NAME methods_combinations_test SOURCES combinations_test.cc
  LIBS hvss_loop LABELS unit)
# The default pair on SOFA's liver against the FEM tier's reaction (the foreign-mesh scene of
# hvss-bench scaling, library hvss_experiments).
hvss_add_test(NAME second_shape_test SOURCES second_shape_test.cc
  LIBS hvss_experiments LABELS unit)
