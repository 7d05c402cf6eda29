# tests/unit/pareto: speed against accuracy: the Pareto front, the converged reference's
# series and its comparison, the scene variants and the resampled meshes they name. The code is
# the bench's own (bench/hvss_bench/), compiled in here so the test does not depend on
# HVSS_BUILD_BENCH.
set(bench ${PROJECT_SOURCE_DIR}/bench/hvss_bench)
hvss_add_test(NAME pareto_test
  SOURCES pareto_test.cc ${bench}/pareto_front.cc ${bench}/reference.cc ${bench}/scene_variant.cc
          ${bench}/scene_run.cc
  LIBS hvss_session hvss_cli nlohmann_json::nlohmann_json
  LABELS unit)
