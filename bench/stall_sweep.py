#!/usr/bin/env python3
"""How much stall the built-in controller survives (issue 29, not in CI): exp1 in real time
under a SCHED_FIFO hog that takes S ms of every P ms on every core, then each run replayed in
lockstep with its timing (`quadloop run --replay-timing`). One markdown row per (S, P):
what the vehicle did in real time, whether the replay was identical, the misses, overruns
and the largest tilt, and the steal time over the run from /proc/stat.

The vehicle survives a pair when the run completed, with a tilt below 0.5 rad.

    python3 bench/stall_sweep.py [--duration 10] [--bin target/release/quadloop]
        [--stalls 2,5,10,20,50] [--periods 50,100,200,500] [--hog-cores 0,1]

Needs root (or CAP_SYS_NICE) for the hog's SCHED_FIFO 99 (`chrt`); the loop runs under
`--rt fifo` at a lower priority, so the hog preempts it as a host would.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# a busy burst of S ms every P ms; it ends after its lifetime, or when its parent is gone,
# so that no hog outlives the bench
HOG = """
import os, time, sys
burst, period = float(sys.argv[1]) / 1e3, float(sys.argv[2]) / 1e3
lifetime, parent = float(sys.argv[3]), os.getppid()
start = time.monotonic()
n = 0
while time.monotonic() < start + lifetime and os.getppid() == parent:
    t = start + n * period
    while time.monotonic() < t + burst:
        pass
    n += 1
    time.sleep(max(0.0, start + n * period - time.monotonic()))
"""


def steal_ticks():
    with open("/proc/stat") as f:
        fields = f.readline().split()
    values = [int(v) for v in fields[1:]]
    return values[7], sum(values)


def start_hogs(stall_ms, period_ms, cores, lifetime_s):
    hogs = []
    for core in cores:
        cmd = ["chrt", "-f", "99", "taskset", "-c", str(core), sys.executable, "-c", HOG,
               str(stall_ms), str(period_ms), str(lifetime_s)]
        hogs.append(subprocess.Popen(cmd))
    return hogs


def run(bin_, args):
    p = subprocess.run([bin_, "run", "--no-plots"] + args, capture_output=True, text=True)
    return p.returncode, p.stderr


def report(out):
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)


def one_pair(bin_, tmp, duration, stall, period, cores):
    rt = os.path.join(tmp, f"rt-{stall}-{period}")
    replayed = os.path.join(tmp, f"replay-{stall}-{period}")
    steal0, total0 = steal_ticks()
    hogs = start_hogs(stall, period, cores, duration + 30)
    try:
        run(bin_, ["exp1", "--duration", str(duration), "--rt", "fifo", "--out", rt])
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    steal1, total1 = steal_ticks()
    steal = 100.0 * (steal1 - steal0) / max(1, total1 - total0)
    if not os.path.exists(os.path.join(rt, "report.json")):
        return f"| {stall} | {period} | no report | | | | | | {steal:.1f} |"
    r = report(rt)
    code, err = run(bin_, ["--replay-timing", rt, "--out", replayed])
    if os.path.exists(os.path.join(replayed, "report.json")):
        p = report(replayed)
        identical = "yes" if p.get("replay", {}).get("identical") else p["outcome_reason"]
    else:
        identical = f"refused: {err.strip()}"
    vehicle = r.get("vehicle_outcome", r["outcome"])
    tilt = r["metrics"]["max_tilt"]
    survived = vehicle == "completed" and tilt is not None and tilt < 0.5
    return (f"| {stall} | {period} | {'yes' if survived else 'no'} | {vehicle} | {identical} "
            f"| {r.get('deadline_misses')} | {r.get('overruns')} | {tilt:.3f} | {steal:.1f} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--bin", default=os.path.join(ROOT, "target/release/quadloop"))
    ap.add_argument("--stalls", default="2,5,10,20,50")
    ap.add_argument("--periods", default="50,100,200,500")
    ap.add_argument("--hog-cores", default=",".join(str(c) for c in range(os.cpu_count() or 1)),
                    help="the cores the hog stalls: all by default; 1 alone stalls the "
                         "controller only (the loop's default cores are 0,1: the controller "
                         "alone on 1)")
    a = ap.parse_args()
    cores = [int(c) for c in a.hog_cores.split(",")]
    stalls = [int(s) for s in a.stalls.split(",")]
    periods = [int(p) for p in a.periods.split(",")]
    print("| S [ms] | P [ms] | survived | vehicle | replay identical | misses | overruns | max tilt [rad] | steal [%] |")
    print("| ---: | ---: | --- | --- | --- | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory(prefix="stall-sweep-") as tmp:
        for period in periods:
            for stall in stalls:
                if stall >= period:
                    continue
                print(one_pair(a.bin, tmp, a.duration, stall, period, cores), flush=True)


if __name__ == "__main__":
    main()
