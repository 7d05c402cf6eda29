# bench/tissue: tissue model benchmarks (results in docs/PERFORMANCE_TISSUE.md).
add_executable(tissue_bench tissue_bench.cc)
target_link_libraries(tissue_bench PRIVATE hvss_tissue benchmark::benchmark)
