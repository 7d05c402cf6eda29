# benchmarks
add_subdirectory(collision)
add_subdirectory(tissue)
add_subdirectory(pipeline)
