# tests/unit/peer: the arrays hvss-bench peer builds every solver from (bench/hvss_bench/
# peer_body.h) and their conversion to a Bullet soft body (bullet_peer.h). The code is the
# bench's own, compiled in here so the test does not depend on HVSS_BUILD_BENCH; only with Bullet
# (the top-level CMakeLists.txt looks for it).
if(NOT BULLET_FOUND)
  return()
endif()
set(bench ${PROJECT_SOURCE_DIR}/bench/hvss_bench)
hvss_add_test(NAME peer_test
  SOURCES peer_test.cc ${bench}/peer_body.cc ${bench}/bullet_peer.cc
  LIBS hvss_collision hvss_scene_meshes hvss_mesh PkgConfig::BULLET
  LABELS unit)
