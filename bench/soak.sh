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
# RSS sampler: time, role, pid, RSS kB, every 5 s; a process may end between the listing
# and the read, so nothing here may stop the sampler
( set +e +o pipefail
  while [ "$(date +%s)" -lt "$end" ]; do
    for pid in $(pgrep -f "$(basename "$BIN") (plant|controller|reference|logger) "); do
      role=$(tr '\0' ' ' < /proc/$pid/cmdline 2>/dev/null | awk '{print $2}')
      rss=$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null)
      [ -n "$rss" ] && [ -n "$role" ] && echo "$(date +%s) $role $pid $rss"
    done
    sleep 5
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
samples = collections.defaultdict(list)   # (role, pid) -> RSS kB in time order
for line in open(sys.argv[1]):
    t, role, pid, rss = line.split()
    samples[(role, pid)].append(int(rss))
by_role = collections.defaultdict(list)
for (role, pid), v in samples.items():
    by_role[role].append(v)
for role, runs in sorted(by_role.items()):
    # growth within a process's life, from its second sample (after start-up) to its last
    growth = [v[-1] - v[1] for v in runs if len(v) >= 3]
    peak = max(max(v) for v in runs)
    print(f"RSS {role}: {len(runs)} processes, peak {peak} kB, first process {runs[0][-1]} kB, "
          f"last process {runs[-1][-1]} kB, growth within a run max {max(growth, default=0)} kB")
PY
