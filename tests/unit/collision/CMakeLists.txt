#tests / unit / collision : detection, point - in - mesh, swept check and Algorithm I(backtracking).
hvss_add_test(NAME collision_test SOURCES collision_test.cc LIBS hvss_collision LABELS unit)
