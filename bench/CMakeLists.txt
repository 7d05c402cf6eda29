# benchmarks
add_subdirectory(collision)
add_subdirectory(tissue)
