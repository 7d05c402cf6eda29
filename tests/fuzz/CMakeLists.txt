# tests/fuzz: libFuzzer targets for the mesh loaders, the TetGen pair, the scene parser
# and wire message decoding, plus their replay tests.
#
#   HVSS_FUZZ=ON (preset fuzz, clang): one libFuzzer binary per target, each a CTest test labelled
#     `fuzz` that fuzzes for HVSS_FUZZ_SECONDS starting from corpus/<target> and
#     regressions/<target>. New inputs go to a scratch corpus in the build tree, never into the
#     source tree; crashes go to <build>/tests/fuzz/artifacts/<target>/.
#   Otherwise (any compiler, e.g. the GCC default preset): fuzz_<target>_replay runs every file of
#     corpus/<target> and regressions/<target> once through the same LLVMFuzzerTestOneInput, so a
#     crash saved under regressions/ is a regression test in every build (label `fuzz`).

set(HVSS_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz target runs in its CTest test")
set(HVSS_FUZZ_RSS_LIMIT_MB 2048 CACHE STRING "libFuzzer -rss_limit_mb (also its malloc limit)")
set(HVSS_FUZZ_TIMEOUT_S 10 CACHE STRING "libFuzzer -timeout: seconds one input may take")

# target -> libraries it needs (the same ones the programs use for that input)
set(_fuzz_targets mesh tetgen scene wire)
set(_fuzz_libs_mesh hvss_mesh)
set(_fuzz_libs_tetgen hvss_mesh)
set(_fuzz_libs_scene hvss_scene_file)
set(_fuzz_libs_wire hvss_transport hvss_client_network)

if(HVSS_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HVSS_FUZZ=ON needs clang (libFuzzer); use the `fuzz` preset "
                      "(clang++-14 from Debian's clang-14 and libclang-rt-14-dev)")
endif()

foreach(t IN LISTS _fuzz_targets)
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${t}.cc)
  set(_dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
  if(HVSS_FUZZ)
    add_executable(fuzz_${t} ${_src})
    set(_exe fuzz_${t})
    # The libraries are built with -fsanitize=fuzzer-no-link (preset); only the targets link
    # libFuzzer's main.
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    set(_dict ${CMAKE_CURRENT_SOURCE_DIR}/${t}.dict)
    set(_dict_arg "")
    if(EXISTS ${_dict})
      set(_dict_arg -DDICT=${_dict})
    endif()
    add_test(NAME fuzz.${t}
      COMMAND ${CMAKE_COMMAND}
        -DFUZZER=$<TARGET_FILE:fuzz_${t}>
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work/${t}
        -DARTIFACTS=${CMAKE_CURRENT_BINARY_DIR}/artifacts/${t}
        "-DSEEDS=${_dirs}"
        ${_dict_arg}
        -DSECONDS=${HVSS_FUZZ_SECONDS}
        -DRSS_LIMIT_MB=${HVSS_FUZZ_RSS_LIMIT_MB}
        -DTIMEOUT_S=${HVSS_FUZZ_TIMEOUT_S}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
    # Room for libFuzzer's start-up (it first runs the whole seed corpus) and final merge.
    math(EXPR _timeout "${HVSS_FUZZ_SECONDS} + 120")
    set_tests_properties(fuzz.${t} PROPERTIES LABELS fuzz TIMEOUT ${_timeout})
  else()
    add_executable(fuzz_${t}_replay ${_src} replay_main.cc)
    set(_exe fuzz_${t}_replay)
    set_target_properties(fuzz_${t}_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                          ${CMAKE_BINARY_DIR}/tests)
    add_test(NAME fuzz.${t}.replay COMMAND fuzz_${t}_replay ${_dirs})
    set_tests_properties(fuzz.${t}.replay PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
  target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${_exe} PRIVATE HVSS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${_exe} PRIVATE ${_fuzz_libs_${t}})
endforeach()

# The generator of corpus/wire (not run by the build: its output is committed). Built with the
# tests so it keeps compiling as wire.proto and the encoders change.
if(NOT HVSS_FUZZ)
  add_executable(make_wire_seeds make_wire_seeds.cc)
  target_include_directories(make_wire_seeds PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(make_wire_seeds PRIVATE hvss_transport)
  set_target_properties(make_wire_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                        ${CMAKE_BINARY_DIR}/tests)
endif()
