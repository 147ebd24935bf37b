#!/usr/bin/env bash
# Robustness under CPU contention (not part of CI): N real-time runs of exp1 (4 s, SCHED_OTHER)
# beside two CPU hogs; prints each run's outcome, deadline misses and max tilt, then a count.
#   N=16 bench/under_load.sh [EXTRA quadloop run FLAGS...]
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p launch
q=./target/release/quadloop
n=${N:-16}
out=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$out"' EXIT
sh -c 'while :; do :; done' &
sh -c 'while :; do :; done' &
for i in $(seq "$n"); do
  $q run exp1 --duration 4 --no-plots "$@" --out "$out/$i" > /dev/null 2>&1 || true
  python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(sys.argv[2], r['outcome'], r['deadline_misses'], round(r['metrics']['max_tilt'], 3))" "$out/$i/report.json" "$i"
done | tee "$out/outcomes"
echo "diverged: $(grep -c diverged "$out/outcomes" || true) of $n"
