#!/usr/bin/env bash
# Sets up, builds and runs the main job on the default scene: the paper's kidney / tumour /
# sphere-tool scene on the built-in press_tumour path. Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
cmake --preset default
cmake --build --preset default --target hvss-server
mkdir -p out
./build/bin/hvss-server --scene scenes/kidney_tumor.pbtxt --offline --trajectory press_tumour \
  --trace out/press_tumour.csv --summary-json out/summary.json "$@"
echo "trace: out/press_tumour.csv   summary: out/summary.json"
cat out/summary.json
