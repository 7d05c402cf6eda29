# tests/unit/observe: hvss-observe's pieces without DDS: the scene topology and its checks against
# what a server sends, the ParaView series (label unit).
hvss_add_test(NAME observe_test
  SOURCES pvd_series_test.cc scene_topology_test.cc
  LIBS hvss_observe
  LABELS unit)
