#!/usr/bin/env bash
# The latency benchmark of issue 3 (not part of CI): `quadloop run exp1` in real time for its
# full 45 s, for each wait strategy under SCHED_OTHER and SCHED_FIFO; the hybrid margin curve;
# the raw iceoryx2 round trip of the same machine. Prints markdown tables.
#   bench/latency.sh [OUT_DIR]        (default: runs/bench-<stamp>)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/bench-$(date -u +%Y%m%dT%H%M%S)}
mkdir -p "$out"
cargo build --release -q -p launch -p bus --bins --examples
q=./target/release/quadloop
duration=${DURATION:-45}
margin_duration=${MARGIN_DURATION:-20}

for rt in other fifo; do
  for wait in event spin hybrid; do
    $q run exp1 --duration "$duration" --wait "$wait" --rt "$rt" --out "$out/exp1-$wait-$rt" > /dev/null 2>&1 || true
  done
done
for margin in 50 100 130 200 400; do
  $q run exp1 --duration "$margin_duration" --wait hybrid --margin-us "$margin" --out "$out/margin-$margin" > /dev/null 2>&1 || true
done
$q run exp1 --clock lockstep --out "$out/exp1-lockstep" > /dev/null 2>&1 || true
for rt in "" "--fifo"; do
  for s in spin event paced-spin paced-hybrid paced-hybrid-warm paced-event; do
    ./target/release/examples/iceoryx2_roundtrip --strategy "$s" $rt --count 20000 >> "$out/roundtrip.txt" 2>&1 || true
  done
done
python3 bench/latency_table.py "$out"
