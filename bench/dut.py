#!/usr/bin/env python3
"""The device-under-test benchmark (issue 15, not in CI): runs, one after the other on the
same machine, and prints one markdown table of what each gave.

1. exp1 in real time, hybrid and event waits: the paper's controller (the default start),
   the same built-in controller started as an external process through a launch file, and
   the Python PD example. The first two give the bench's own overhead on an external
   process (sensor hop and command hop), the last the Python controller beside them.
2. exp1 in lockstep with the Python PD example: simulated seconds per wall second.

    examples/python/venv.sh
    python3 bench/dut.py [--duration 20] [--rt other|fifo] [--bin target/release/quadloop]

Each real-time run is `quadloop run exp1 --duration D --no-plots --record none`.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(bin_, out, args, env=None):
    cmd = [bin_, "run", "exp1", "--no-plots", "--record", "none", "--out", out] + args
    p = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {p.returncode}\n{p.stderr}")
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)


def us(ns):
    return f"{ns / 1000:.1f}"


def row(label, r):
    lat = r["latency"]
    s2a, sensor, command = lat["sense_to_actuate"], lat["hop"]["sensor"], lat["hop"]["command"]
    cpu = r["processes"]["cpu_percent"]["controller"]
    return (
        f"| {label} | {us(s2a['p50_ns'])} / {us(s2a['p99_ns'])} | "
        f"{us(sensor['p50_ns'])} / {us(sensor['p99_ns'])} | "
        f"{us(command['p50_ns'])} / {us(command['p99_ns'])} | "
        f"{r['deadline_misses']} | {cpu:.0f} |"
    )


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--rt", default="other")
    parser.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "quadloop"))
    a = parser.parse_args()
    venv = os.path.join(ROOT, "target", "py-venv", "bin")
    if not os.path.exists(os.path.join(venv, "python3")):
        sys.exit("no target/py-venv: run examples/python/venv.sh first")
    env = dict(os.environ, PATH=f"{venv}:{os.environ['PATH']}")
    pd = os.path.join(ROOT, "examples", "python", "pd.toml")
    with tempfile.TemporaryDirectory() as tmp:
        built_in_external = os.path.join(tmp, "built-in.toml")
        with open(built_in_external, "w") as f:
            f.write(f'[controller]\ncommand = [{json.dumps(a.bin)}, "controller"]\nready_timeout = 2.0\n')
        rows = []
        for wait in ["hybrid", "event"]:
            common = ["--duration", str(a.duration), "--wait", wait, "--rt", a.rt]
            for label, extra in [
                ("paper's controller, default start", []),
                ("paper's controller, external via launch file", ["--launch", built_in_external]),
                ("Python PD (pd.toml)", ["--launch", pd]),
            ]:
                out = os.path.join(tmp, f"{wait}-{len(rows)}")
                r = run(a.bin, out, common + extra, env)
                rows.append(row(f"{wait}: {label}", r))
                print(rows[-1], file=sys.stderr)
        out = os.path.join(tmp, "lockstep")
        r = run(a.bin, out, ["--clock", "lockstep", "--launch", pd], env)
        speed = r["duration_s"] / r["wall_time_s"]
    print(f"exp1, {a.duration:g} s real time each, --rt {a.rt}, one after the other:\n")
    print("| run | sense-to-actuate p50 / p99 µs | sensor hop p50 / p99 µs | command hop p50 / p99 µs | misses | controller CPU % |")
    print("| --- | --- | --- | --- | ---: | ---: |")
    print("\n".join(rows))
    print(f"\nexp1 in lockstep with the Python PD example: {r['duration_s']:.0f} s simulated in "
          f"{r['wall_time_s']:.1f} s wall, {speed:.2f} simulated s per wall s")


if __name__ == "__main__":
    main()
