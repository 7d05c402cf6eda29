#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds hvss (Release preset) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake --preset default
cmake --build --preset default
ctest --preset default
# Fuzzing (tests/fuzz, docs/RELIABILITY.md): clang + libFuzzer build of the fuzz targets only, then
# a bounded run of each (HVSS_FUZZ_SECONDS, 60 s by default).
cmake --preset fuzz
cmake --build --preset fuzz
ctest --preset fuzz
