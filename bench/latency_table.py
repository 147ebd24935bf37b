"""Tables from the run directories of bench/latency.sh (report.json files)."""
import json, pathlib, sys

out = pathlib.Path(sys.argv[1])
us = lambda ns: f"{ns / 1000:.1f}"

def load(name):
    p = out / name / "report.json"
    return json.loads(p.read_text()) if p.exists() else None

# the 45 s runs, in table order: (wait, rt, report or None)
runs = [(w, rt, load(f"exp1-{w}-{rt}")) for rt in ["other", "fifo"] for w in ["event", "spin", "hybrid"]]

print("| wait | rt (obtained) | sense-to-actuate p50 / p90 / p99 / p99.9 / max µs | tick jitter p50 / p99 / p99.9 / max µs | misses (host stall) | overruns | lost | CPU plant / controller % | steal s |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for wait, rt, r in runs:
    if not r:
        print(f"| {wait} | {rt} | (no report) |"); continue
    s, j = r["latency"]["sense_to_actuate"], r["latency"]["tick_jitter"]
    c = r["processes"]["cpu_percent"]
    lost = sum(r["lost_samples"].values())
    print(f"| {wait} | {rt} ({r['settings']['rt']}) | {us(s['p50_ns'])} / {us(s['p90_ns'])} / {us(s['p99_ns'])} / {us(s['p999_ns'])} / {us(s['max_ns'])} "
          f"| {us(j['p50_ns'])} / {us(j['p99_ns'])} / {us(j['p999_ns'])} / {us(j['max_ns'])} "
          f"| {r['deadline_misses']} ({r['host_stall_ticks']}) | {r['overruns']} | {lost} | {c['plant']:.1f} / {c['controller']:.1f} | {r['processes']['steal_s']} |")
print()
print("Where the time goes, p50 / p90 / p99 µs; misses outside host stalls by cause:")
print()
print("| wait | rt | sensor hop | controller compute | command hop | outside stalls |")
print("| --- | --- | --- | --- | --- | --- |")
for wait, rt, r in runs:
    if not r:
        continue
    l = r["latency"]
    f = lambda h: f"{us(h['p50_ns'])} / {us(h['p90_ns'])} / {us(h['p99_ns'])}"
    c = r["miss_causes"]
    outside = ", ".join(f"{c[k]} {k}" for k in ["command_skipped", "command_late"] if c.get(k))
    print(f"| {wait} | {rt} | {f(l['hop']['sensor'])} | {f(l['controller_compute'])} | {f(l['hop']['command'])} | {r['deadline_misses'] - r['host_stall_ticks']}{f' ({outside})' if outside else ''} |")
print()
print("| hybrid margin µs | sense-to-actuate p50 / p90 / p99 µs | CPU plant / controller % | misses |")
print("| --- | --- | --- | --- |")
for m in [50, 100, 130, 200, 400]:
    r = load(f"margin-{m}")
    if not r:
        continue
    s, c = r["latency"]["sense_to_actuate"], r["processes"]["cpu_percent"]
    print(f"| {m} | {us(s['p50_ns'])} / {us(s['p90_ns'])} / {us(s['p99_ns'])} | {c['plant']:.1f} / {c['controller']:.1f} | {r['deadline_misses']} |")
r = load("exp1-lockstep")
if r:
    print(f"\nlockstep exp1: {r['duration_s']} s simulated in {r['wall_time_s']:.2f} s wall = {r['duration_s'] / r['wall_time_s']:.1f}x real time")
rt = out / "roundtrip.txt"
if rt.exists():
    print("\nraw iceoryx2 round trip (bus/examples/iceoryx2_roundtrip.rs):\n")
    print(rt.read_text())
    # the pipeline over the raw round trip of the same wait, paced at 1 kHz as the pipeline is
    raw = {}
    for line in rt.read_text().splitlines():
        kv = dict(f.split("=", 1) for f in line.split() if "=" in f)
        if "strategy" in kv:
            raw[(kv["strategy"], kv["rt"])] = kv
    same = {"event": "paced-event", "spin": "paced-spin", "hybrid": "paced-hybrid-warm"}
    print("| wait | rt | sense-to-actuate / raw round trip (p50 / p90 / p99) | raw strategy |")
    print("| --- | --- | --- | --- |")
    for wait, rtp, r in runs:
        k = raw.get((same[wait], rtp))
        if not (r and k):
            continue
        s = r["latency"]["sense_to_actuate"]
        ratio = lambda q: f"{s[q + '_ns'] / 1000 / float(k[q + '_us']):.2f}"
        print(f"| {wait} | {rtp} | {ratio('p50')} / {ratio('p90')} / {ratio('p99')} | {same[wait]} |")
