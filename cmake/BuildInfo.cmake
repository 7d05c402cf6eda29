# Script mode (cmake -P), run at every build by the hvss_build_info target
# (bench/hvss_bench/CMakeLists.txt): writes OUT from IN with the source tree's commit (with
# "-dirty" when tracked files differ from it) and the build's type, compiler, flags and Bullet
# version. configure_file leaves OUT untouched when nothing changed, so only a new commit
# recompiles what includes it.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                RESULT_VARIABLE rc OUTPUT_VARIABLE HVSS_GIT_COMMIT
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rc EQUAL 0)
  set(HVSS_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE dirty ERROR_QUIET)
  if(dirty)
    string(APPEND HVSS_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file("${IN}" "${OUT}" @ONLY)
