#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds hvss (Release preset) and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake --preset default
cmake --build --preset default
ctest --preset default
