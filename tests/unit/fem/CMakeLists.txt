# tests/unit/fem: the corotational FEM tier against Hertz. The experiment is the
# bench's own (bench/hvss_bench/hertz.cc, library hvss_experiments).
hvss_add_test(NAME hertz_floor_test
  SOURCES hertz_floor_test.cc
  LIBS hvss_experiments
  LABELS unit)
