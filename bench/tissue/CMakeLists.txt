# bench/tissue: tissue model benchmarks (results in docs/PERFORMANCE.md).
# tissue_bench.cc: the kidney-sized box stand-in; real_kidney_bench.cc: the real scene
# (scenes/kidney_tumor.pbtxt), built through hvss_scene exactly as the server builds it.
add_executable(tissue_bench tissue_bench.cc real_kidney_bench.cc)
target_link_libraries(tissue_bench PRIVATE hvss_tissue hvss_scene benchmark::benchmark)
target_compile_definitions(tissue_bench PRIVATE HVSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
