# The experiments hvss-bench runs, as one library: the subcommands and the tests that pin their
# results (tests/unit/{fem,haptics,latency,method_stability,methods_contact,pareto}) share one
# compiled copy.
# Built whenever tests or benchmarks are.
# hvss_client + hvss_netsim + hvss_session + hvss_transport: the latency loop runs the client's
# servo tick, the delay line, the server's session core and the wire conversions in-process (no
# DDS participant is made).
add_library(hvss_experiments STATIC scene_run.cc latency_loop.cc stability.cc hertz.cc
            scene_variant.cc reference.cc pareto_front.cc haptic_replay.cc scaling.cc)
target_include_directories(hvss_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hvss_experiments PUBLIC hvss_loop hvss_session hvss_haptics hvss_cli
                      hvss_client hvss_netsim hvss_transport nlohmann_json::nlohmann_json)
target_compile_definitions(hvss_experiments PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(NOT HVSS_BUILD_BENCH)
  return()
endif()

add_executable(hvss-bench main.cc table3.cc latency_sweep.cc pareto.cc sleep_region.cc
               provenance.cc)
target_link_libraries(hvss-bench PRIVATE hvss_experiments)
target_compile_definitions(hvss-bench PRIVATE HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The commit and flags of the build for the JSON the subcommands write (provenance.h): a header
# cmake/BuildInfo.cmake writes at every build, rewritten only when they change.
string(TOUPPER "${CMAKE_BUILD_TYPE}" type)
get_directory_property(options COMPILE_OPTIONS)
list(JOIN options " " options)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${type}} ${options}" flags)
set(info ${CMAKE_CURRENT_BINARY_DIR}/generated/hvss_build_info.h)
add_custom_target(hvss_build_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DIN=${PROJECT_SOURCE_DIR}/cmake/hvss_build_info.h.in -DOUT=${info}
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          "-DCXX_COMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          "-DCXX_FLAGS=${flags}" "-DBULLET_VERSION=${BULLET_VERSION}"
          -P ${PROJECT_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${info}
  VERBATIM)
add_dependencies(hvss-bench hvss_build_info)
target_include_directories(hvss-bench PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# `hvss-bench peer` (peer.h), only with Bullet (the top-level CMakeLists.txt looks for it).
if(BULLET_FOUND)
  target_sources(hvss-bench PRIVATE peer.cc peer_body.cc bullet_peer.cc)
  target_link_libraries(hvss-bench PRIVATE PkgConfig::BULLET)
  target_compile_definitions(hvss-bench PRIVATE HVSS_WITH_BULLET)
endif()
