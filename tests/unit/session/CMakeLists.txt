# tests/unit/session: the server's session core with no transport (server/session/): seats and
# their lease, the local contact model's stiffness and values, the core on the paper's scene.
hvss_add_test(NAME session_test
  SOURCES session_test.cc feedback_model_test.cc seat_table_test.cc
  LIBS hvss_session hvss_scene_meshes
  LABELS unit)
