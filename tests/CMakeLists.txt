# Test support shared by the suites that run the real programs (integration, faults).
add_library(hvss_test_child STATIC support/child_process.cc)
target_include_directories(hvss_test_child PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(hvss_test_child PRIVATE
  HVSS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")

add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(faults)
