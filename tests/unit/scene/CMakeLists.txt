hvss_add_test(NAME scene_test SOURCES scene_loader_test.cc LIBS hvss_scene_file GTest::gmock LABELS unit)
hvss_add_test(NAME scene_meshes_test SOURCES scene_meshes_test.cc LIBS hvss_scene GTest::gmock LABELS unit)
hvss_add_test(NAME press_path_test SOURCES press_path_test.cc LIBS hvss_loop hvss_scene_meshes
              LABELS unit)
