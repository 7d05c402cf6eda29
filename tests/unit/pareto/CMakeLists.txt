# tests/unit/pareto: speed against accuracy: the Pareto front, the converged reference's
# series and its comparison, the scene variants and the resampled meshes they name. The code is
# the bench's own (bench/hvss_bench/, library hvss_experiments).
hvss_add_test(NAME pareto_test
  SOURCES pareto_test.cc
  LIBS hvss_experiments
  LABELS unit)
