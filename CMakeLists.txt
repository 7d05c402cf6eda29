cmake_minimum_required(VERSION 3.25)
project(hvss VERSION 0.1.0 LANGUAGES C CXX)

# hvss: networked haptic virtual-surgery simulator (Li, Gu, Zhang et al., "A Hybrid Collision
# Response in a Haptic Virtual Surgery System"). See README.md and docs/ARCHITECTURE.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HVSS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HVSS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(HVSS_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# The tissue step is 3x3 algebra per element; FMA and AVX2 (-march=native) make it cheaper
# (~12 % on the FEM step alone, docs/PERFORMANCE.md) and give the packed FEM rows four lanes per
# instruction instead of SSE2's two (server/tissue/corotational_rows.h). Off for binaries that
# must run on another machine than the one that builds them (deploy/container).
option(HVSS_NATIVE_ARCH "Compile for the building machine's CPU (-march=native)" ON)
option(HVSS_FUZZ "Build the libFuzzer targets of tests/fuzz and only what they need (clang; preset fuzz)" OFF)

# ccache, when the machine has it, makes rebuilds and sibling work trees cheap; never required.
find_program(HVSS_CCACHE ccache)
if(HVSS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${HVSS_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HVSS_CCACHE})
endif()

# Executables land in <build>/bin so every preset has the same layout.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)
# Eigen aligns fixed-size types (Quaterniond, Matrix4d) to the widest SIMD register it is compiled
# for, so AVX code and the SSE2 build of Debian's libfcl would disagree on the layout of the types
# they share. Eigen's documented remedy: cap the alignment at SSE2's 16 bytes everywhere.
add_compile_definitions(EIGEN_MAX_ALIGN_BYTES=16)
if(HVSS_NATIVE_ARCH)
  # Without AVX-512: GCC 12 warns (-Wmaybe-uninitialized) inside its own AVX-512 intrinsics as
  # Eigen uses them, and the tissue step gains nothing from 512-bit registers (3-vectors).
  add_compile_options(-march=native -mno-avx512f)
endif()
if(HVSS_WARNINGS_AS_ERRORS)
  add_compile_options(-Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(Protobuf REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(pugixml REQUIRED)
# Bullet, optional: `hvss-bench peer` runs the same press in Bullet's soft bodies beside hvss's
# tissue (bench/hvss_bench/peer.h). Debian's libbullet-dev, its default single-precision build.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET QUIET IMPORTED_TARGET bullet)
if(NOT BULLET_FOUND)
  message(STATUS "Bullet (pkg-config bullet) not found: hvss-bench peer and its test are not "
                 "built (deploy/setup.sh installs libbullet-dev)")
endif()

# Where the source tree and the read-only reference data live; tests skip what is absent.
set(HVSS_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "Reference data (paper, SOFA meshes)")

include(cmake/HvssTesting.cmake)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(server)
add_subdirectory(client)

if(HVSS_BUILD_TESTS OR HVSS_BUILD_BENCH)
  add_subdirectory(bench/hvss_bench)  # the experiments, shared by hvss-bench and the tests
endif()
if(HVSS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HVSS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Fuzzing (tests/fuzz, docs/RELIABILITY.md): with HVSS_FUZZ the libFuzzer targets, and the rest of
# the tree is left out of `all` so the fuzz build compiles only what the targets link; without it,
# the replay tests of the fuzz corpora, which any compiler builds.
if(HVSS_FUZZ OR HVSS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/fuzz)
  if(HVSS_FUZZ)
    foreach(dir proto common server client)
      set_property(DIRECTORY ${dir} PROPERTY EXCLUDE_FROM_ALL ON)
    endforeach()
  endif()
endif()
