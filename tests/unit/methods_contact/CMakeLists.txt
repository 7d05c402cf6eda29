hvss_add_test(NAME methods_contact_test
  SOURCES sphere_penetration_test.cc contact_surface_test.cc kidney_contact_test.cc
  LIBS hvss_loop GTest::gmock LABELS unit)
