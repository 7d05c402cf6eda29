# benchmarks
add_subdirectory(collision)
add_subdirectory(tissue)
add_subdirectory(pipeline)
add_subdirectory(network)
add_subdirectory(view)
