# hvss_add_test(NAME <target> SOURCES <files...> LIBS <libs...> LABELS <labels...>)
# One GoogleTest executable; every test case is registered with CTest carrying the given labels
# (unit, integration, stability, fuzz, faults, multiseat, security, hosts).
# TIMEOUT (default 300 s) is multiplied by HVSS_TEST_TIMEOUT_SCALE, which the sanitizer presets
# raise: the same computation runs 5-30x slower there (docs/RELIABILITY.md, Sanitizers).
include(GoogleTest)
set(HVSS_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's CTest timeout")
option(HVSS_TEST_PCH "Precompile the headers every test file includes" ON)
set(HVSS_TEST_PCH_HEADERS <gtest/gtest.h> <gmock/gmock.h> <Eigen/Core> <Eigen/Geometry> <cmath>
    <string> <vector> <filesystem>)
function(hvss_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT T_LABELS)
    message(FATAL_ERROR "hvss_add_test(${T_NAME}): every test needs LABELS")
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${HVSS_TEST_TIMEOUT_SCALE}")
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main Eigen3::Eigen)
  target_include_directories(${T_NAME} PRIVATE ${CMAKE_SOURCE_DIR})  # tests/support/*.h
  target_compile_definitions(${T_NAME} PRIVATE
    HVSS_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    HVSS_SHARED_DIR="${HVSS_SHARED_DIR}"
    HVSS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${T_NAME} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # GoogleTest, GoogleMock and Eigen are about half of a test file's compile time; parsed once per
  # test executable instead of once per file (docs/RELIABILITY.md, CI run time).
  if(HVSS_TEST_PCH)
    target_precompile_headers(${T_NAME} PRIVATE ${HVSS_TEST_PCH_HEADERS})
  endif()
  # NO_PRETTY_VALUES: a parameterised case is registered under its gtest name (every
  # INSTANTIATE_TEST_SUITE_P names its cases by their values), not with the "# GetParam() = ..."
  # dump CMake would otherwise append to it.
  gtest_discover_tests(${T_NAME}
    NO_PRETTY_VALUES
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()
