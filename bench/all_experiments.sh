#!/usr/bin/env bash
# Every built-in experiment in real time for its full duration (about 200 s), then one
# 10-minute run of Exp. 1 for misses outside host stalls; prints a line per run.
#   bench/all_experiments.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/all-$(date -u +%Y%m%dT%H%M%S)}
mkdir -p "$out"
cargo build --release -q -p launch
q=./target/release/quadloop
for s in exp1 exp2 exp2-case1 exp3 exp4 exp5; do
  $q run "$s" --out "$out/$s" > /dev/null 2>&1 || true
done
if [ "${SOAK:-1}" = 1 ]; then
  $q run exp1 --duration 600 --out "$out/exp1-600s" > /dev/null 2>&1 || true
fi
for d in "$out"/*/; do
  python3 - "$d" <<'PY'
import json, sys, pathlib
d = pathlib.Path(sys.argv[1]); r = json.loads((d / "report.json").read_text())
s = r["latency"]["sense_to_actuate"]
print(f"| {d.name} | {r['outcome']} | {r['duration_s']:.0f} | {sum(r['lost_samples'].values())} | {r['deadline_misses']} ({r['host_stall_ticks']}) | {r['overruns']} | "
      f"{s['p50_ns']/1e3:.1f} / {s['p99_ns']/1e3:.1f} / {s['max_ns']/1e3:.0f} | {r['processes']['steal_s']} | {r['metrics']['itae']['x']:.3f} / {r['metrics']['itae']['z']:.3f} |")
PY
done
