# bench/network: mesh delta bandwidth, round trip beside ddsperf.
add_executable(hvss-mesh-bandwidth mesh_bandwidth.cc)
target_link_libraries(hvss-mesh-bandwidth PRIVATE hvss_loop hvss_transport hvss_cli)
target_compile_definitions(hvss-mesh-bandwidth PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
