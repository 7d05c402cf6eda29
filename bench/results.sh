#!/usr/bin/env bash
# Reruns the experiments docs/RESULTS.md quotes and rewrites their files in docs/:
#   table3     the paper's Table III           docs/table3.txt, table3.json
#   hertz      force against Hertz per tier    docs/hertz.json, hertz.png
#   stability  where each method fails         docs/stability.json, stability.csv, stability_map.png
#   pareto     speed against accuracy          docs/pareto.json, pareto.csv, pareto.png
# Each JSON carries the commit, build flags and machine it came from (bench/hvss_bench/
# provenance.h). Pareto reads docs/hertz.json and docs/reference_press_tumour.csv, so hertz runs
# first. About 10 minutes on 2 cores. Usage: bench/results.sh [BUILD_DIR]   (default: build)
set -euo pipefail
cd "$(dirname "$0")/.."
bench=${1:-build}/bin/hvss-bench
[[ -x $bench ]] || { echo "results.sh: $bench not built (cmake --build --preset default)" >&2; exit 2; }
plots=bench/plots
py=/usr/bin/python3  # Debian's, with python3-matplotlib (deploy/setup.sh)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

step() { echo "== $* ($(date +%T))"; }

step table3
"$bench" table3 > docs/table3.txt
"$bench" table3 --json > docs/table3.json

step hertz
"$bench" hertz --json > docs/hertz.json
$py $plots/hertz_plot.py docs/hertz.json --out docs/hertz.png

step stability
"$bench" stability --jobs 2 --json --csv docs/stability.csv > docs/stability.json
$py $plots/stability_map.py docs/stability.json docs/stability_map.png

step pareto
pareto=("$bench" pareto --json --jobs 2)
"${pareto[@]}" --deformations penalty contact_surface insert_spring \
  --forces deformable_model insert_spring --resolutions 0.25x 0.5x 1x 2x > "$tmp/a.json"
"${pareto[@]}" --deformations penalty --forces penalty --resolutions 0.25x 0.5x 1x 2x \
  > "$tmp/b.json"
"${pareto[@]}" --deformations contact_surface --forces deformable_model insert_spring \
  --resolutions 1x --backtracking 3 10 --rates 250 500 > "$tmp/c.json"
"${pareto[@]}" --deformations contact_surface --forces insert_spring_balance \
  --resolutions 1x > "$tmp/d.json"
$py $plots/pareto_plot.py "$tmp"/{a,b,c,d}.json --merged docs/pareto.json \
  --merged-csv docs/pareto.csv --out docs/pareto.png
step done
