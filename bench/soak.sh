#!/usr/bin/env bash
# Soak benchmark (not in CI): real-time Exp. 4 in a loop for SOAK_MINUTES (default 60),
# sampling the RSS of every quadloop process every 10 s; prints per-run misses and lost
# samples and the RSS of each role at the first and last sample.
#
#   bench/soak.sh [BINARY]    # default target/release/quadloop; SOAK_MINUTES=60
set -euo pipefail
BIN=${1:-target/release/quadloop}
MINUTES=${SOAK_MINUTES:-60}
OUT=${SOAK_OUT:-/tmp/quadloop-soak}
rm -rf "$OUT" && mkdir -p "$OUT"
end=$(( $(date +%s) + MINUTES * 60 ))
# RSS sampler: time, role, pid, RSS kB
( while [ "$(date +%s)" -lt "$end" ]; do
    for pid in $(pgrep -f "quadloop (plant|controller|reference|logger) " || true); do
      role=$(tr '\0' ' ' < /proc/$pid/cmdline 2>/dev/null | awk '{print $2}')
      rss=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || true)
      [ -n "$rss" ] && echo "$(date +%s) $role $pid $rss"
    done
    sleep 10
  done ) > "$OUT/rss.txt" &
sampler=$!
i=0
while [ "$(date +%s)" -lt "$end" ]; do
  i=$((i + 1))
  "$BIN" run exp4 --out "$OUT/run-$i" > /dev/null 2>&1 || true
  python3 - "$OUT/run-$i/report.json" "$i" <<'PY' | tee -a "$OUT/runs.txt"
import json, sys
try:
    r = json.load(open(sys.argv[1]))
except Exception as e:
    print(f"run {sys.argv[2]}: no report ({e})"); sys.exit()
lost = sum(r["lost_samples"].values())
print(f"run {sys.argv[2]}: {r['outcome']} ticks {r['ticks']} misses {r['deadline_misses']} "
      f"(host stall {r['host_stall_ticks']}) overruns {r['overruns']} lost {lost} "
      f"steal {r['processes']['steal_s']} s p99 {r['latency']['sense_to_actuate']['p99_ns']/1000:.1f} us")
PY
  rm -rf "$OUT/run-$i/timeseries.csv"
done
wait $sampler || true
python3 - "$OUT/rss.txt" <<'PY'
import sys, collections
first, last, peak = {}, {}, collections.defaultdict(int)
for line in open(sys.argv[1]):
    t, role, pid, rss = line.split()
    rss = int(rss)
    first.setdefault(role, rss); last[role] = rss; peak[role] = max(peak[role], rss)
for role in sorted(first):
    print(f"RSS {role}: first {first[role]} kB, last {last[role]} kB, peak {peak[role]} kB")
PY
