#!/usr/bin/env python3
"""Benchmarks of `quadloop test` (not in CI; the figures go into the README and the note).

1. 1000 `sim` cases of exp1 (45 s each, --keep failed) on this machine's cores: wall time.
2. The runner's overhead on a lockstep case: `quadloop test` of one exp1 lockstep case
   against the bare `quadloop run --clock lockstep` it wraps, both with the same recording,
   interleaved, REPEATS pairs; medians.

    python3 bench/suite.py [--quadloop target/release/quadloop] [--repeats 5] [--cases 1000]
"""
import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
import time

THOUSAND = """[suite]
name = "thousand"
seed = 1
[[case]]
name = "exp1"
scenario = "exp1"
[case.monte_carlo]
samples = {cases}
seed = {{ uniform = [1, 1000000000] }}
[[case.expect]]
metric = "metrics.rms_error.z"
max = 0.05
"""

ONE = """[suite]
name = "one"
[[case]]
name = "exp1"
scenario = "exp1"
clock = "lockstep"
[[case.expect]]
metric = "metrics.rms_error.z"
max = 0.05
"""


def timed(cmd):
    start = time.monotonic()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.monotonic() - start


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quadloop", default="target/release/quadloop")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cases", type=int, default=1000)
    args = ap.parse_args()
    q = os.path.abspath(args.quadloop)
    work = tempfile.mkdtemp(prefix="quadloop-bench-suite-")
    try:
        suite = os.path.join(work, "thousand.toml")
        with open(suite, "w") as f:
            f.write(THOUSAND.format(cases=args.cases))
        wall = timed([q, "test", suite, "--out", os.path.join(work, "thousand")])
        print(f"{args.cases} sim cases of exp1 (45 s each, --keep failed), {os.cpu_count()} cores: {wall:.1f} s wall")

        one = os.path.join(work, "one.toml")
        with open(one, "w") as f:
            f.write(ONE)
        rows = []
        for keep, record in [("none", "none"), ("failed", "all")]:
            bare, runner = [], []
            for i in range(args.repeats):
                d = os.path.join(work, f"bare-{keep}-{i}")
                bare.append(timed([q, "run", "exp1", "--clock", "lockstep", "--no-plots", "--record", record, "--out", d]))
                d = os.path.join(work, f"runner-{keep}-{i}")
                runner.append(timed([q, "test", one, "--keep", keep, "--out", d]))
            b, r = statistics.median(bare), statistics.median(runner)
            rows.append((keep, record, b, r))
        print("| runner `--keep` | bare run `--record` | bare `quadloop run` median s | `quadloop test` median s | overhead |")
        print("| --- | --- | ---: | ---: | ---: |")
        for keep, record, b, r in rows:
            print(f"| {keep} | {record} | {b:.2f} | {r:.2f} | {100 * (r - b) / b:+.1f} % |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
