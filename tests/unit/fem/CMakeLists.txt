# tests/unit/fem: the corotational FEM tier against Hertz. The experiment is the
# bench's own (bench/hvss_bench/hertz.cc), compiled in here so the test does not depend on
# HVSS_BUILD_BENCH.
hvss_add_test(NAME hertz_floor_test
  SOURCES hertz_floor_test.cc ${PROJECT_SOURCE_DIR}/bench/hvss_bench/hertz.cc
  LIBS hvss_loop nlohmann_json::nlohmann_json
  LABELS unit)
