# bench/collision: the preprocessing step's queries on a ~2000-triangle icosphere.
add_executable(collision_bench collision_bench.cc)
target_link_libraries(collision_bench PRIVATE hvss_collision benchmark::benchmark)
