#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds hvss and runs the test suite in four stages
# (docs/RELIABILITY.md has each stage's measured time on a 2-core machine):
#   release  the whole suite, Release build (preset default)
#   asan     the suite under AddressSanitizer + UndefinedBehaviorSanitizer, clang-14 (preset asan),
#            without the real-time labels (integration, multiseat, faults, hosts, security: a
#            21-27x slower server cannot keep 250 Hz), plus SanitizedSession: one real server +
#            client session on the 0.25x kidney (test preset asan-session)
#   tsan     the threaded unit tests and SanitizedSession under ThreadSanitizer, clang-14
#            (presets tsan, tsan-session; the build preset lists the executables it builds)
#   fuzz     the libFuzzer targets (clang, preset fuzz), each for HVSS_FUZZ_SECONDS (60 s)
# HVSS_TEST_STAGES selects stages (default: all four, about 40 minutes on 2 cores; e.g.
#   HVSS_TEST_STAGES=release ./deploy/test.sh   for the Release suite alone).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh

stages=${HVSS_TEST_STAGES:-release asan tsan fuzz}
timings=()
stage() {  # stage NAME PRESET [TEST_PRESET...]: configure and build PRESET, run its test presets
  local name=$1 preset=$2 t0 t1 t2 tests
  shift 2
  tests=("${@:-$preset}")
  echo "== stage $name (preset $preset, tests ${tests[*]})"
  t0=$SECONDS
  cmake --preset "$preset"
  cmake --build --preset "$preset"
  t1=$SECONDS
  for t in "${tests[@]}"; do ctest --preset "$t"; done
  t2=$SECONDS
  timings+=("$name: build $((t1 - t0)) s, test $((t2 - t1)) s")
}
for s in $stages; do
  case $s in
    release) stage release default ;;
    asan) stage asan asan asan asan-session ;;
    tsan) stage tsan tsan tsan tsan-session ;;
    fuzz) stage fuzz fuzz ;;
    *) echo "test.sh: unknown stage '$s' (release asan tsan fuzz)" >&2; exit 2 ;;
  esac
done
echo "== stage times (load average now: $(cut -d' ' -f1-3 /proc/loadavg))"
printf '   %s\n' "${timings[@]}"
