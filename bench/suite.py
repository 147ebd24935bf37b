#!/usr/bin/env python3
"""Benchmarks of `quadloop test` (not in CI; the figures go into the README and the note).

1. 1000 `sim` cases of exp1 (45 s each, --keep failed) on this machine's cores: wall time,
   next to what the cores could do at that moment: one case timed alone on each CPU just
   before and just after (a shared host's CPUs can each run at half speed for minutes, so
   the wall time alone says little), the wall time those per-case times predict, and the
   spread of the cases' own loop times during the run (their reports' `wall_time_s`), and
   each CPU's effective clock before and after (bench/host_clock.c: a chain of dependent
   adds, one a cycle, so its rate is the GHz the host gave; needs a C compiler, `cc`).
2. The runner's overhead on a lockstep case: `quadloop test` of one exp1 lockstep case
   against the bare `quadloop run --clock lockstep --no-plots` it wraps, interleaved,
   REPEATS pairs; medians. Three pairings: nothing recorded (`--keep none`); everything
   recorded (`--keep failed`, whose child records all in case the case fails) against a
   bare run that also writes its MCAP log and report.html, as a user's run does; and the
   same against a bare run with the child's own `--report-only`, like for like.

    python3 bench/suite.py [--quadloop target/release/quadloop] [--repeats 5] [--cases 1000]
"""
import argparse
import json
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

ONE_SIM = """[suite]
name = "one-sim"
[[case]]
name = "exp1"
scenario = "exp1"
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


def calibrate(q, work, repeats=5):
    """[s] The shortest wall time of one exp1 sim case through `quadloop test`, per CPU."""
    suite = os.path.join(work, "one-sim.toml")
    with open(suite, "w") as f:
        f.write(ONE_SIM)
    cpus = sorted(os.sched_getaffinity(0))
    best = {}
    for cpu in cpus:
        times = []
        for _ in range(repeats):
            out = tempfile.mkdtemp(prefix=f"calibrate-{cpu}-", dir=work)
            os.rmdir(out)
            times.append(timed(["taskset", "-c", str(cpu), q, "test", suite, "--jobs", "1", "--out", out]))
        best[cpu] = min(times)
    return best


def host_clock(work):
    """{cpu: [GHz]} each CPU's effective clock (bench/host_clock.c), or None without `cc`."""
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "host_clock.c")
    exe = os.path.join(work, "host_clock")
    if shutil.which("cc") is None or subprocess.run(["cc", "-O2", "-o", exe, source]).returncode != 0:
        return None
    return {
        cpu: float(subprocess.run(["taskset", "-c", str(cpu), exe], check=True, capture_output=True, text=True).stdout)
        for cpu in sorted(os.sched_getaffinity(0))
    }


def describe_clock(ghz):
    return "no C compiler" if ghz is None else ", ".join(f"cpu {c} {g:.2f} GHz" for c, g in ghz.items())


def loop_times(out):
    """[s] Every case's loop wall time (report.json `wall_time_s`), sorted."""
    cases = os.path.join(out, "cases")
    times = []
    for case in os.listdir(cases):
        with open(os.path.join(cases, case, "report.json")) as f:
            times.append(json.load(f)["wall_time_s"])
    return sorted(times)


def describe_spread(times):
    at = lambda q: 1000 * times[min(len(times) - 1, int(q * len(times)))]
    return f"min {at(0):.1f} ms, p10 {at(0.1):.1f}, p50 {at(0.5):.1f}, p90 {at(0.9):.1f}, max {1000 * times[-1]:.1f}"


def describe(best):
    return ", ".join(f"cpu {c} {1000 * t:.0f} ms" for c, t in best.items())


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
        clock_before = host_clock(work)
        before = calibrate(q, work)
        wall = timed([q, "test", suite, "--out", os.path.join(work, "thousand")])
        after = calibrate(q, work)
        clock_after = host_clock(work)
        print(f"{args.cases} sim cases of exp1 (45 s each, --keep failed), {os.cpu_count()} cores: {wall:.1f} s wall")
        # each CPU's rate: the mean of its two calibrations; the cases share the CPUs
        rate = sum(2 / (before[c] + after[c]) for c in before)
        print(f"one case alone, before: {describe(before)}; after: {describe(after)}")
        print(f"predicted from those: {args.cases / rate:.1f} s wall")
        print(f"effective clock (dependent adds a second), before: {describe_clock(clock_before)}; after: {describe_clock(clock_after)}")
        loops = loop_times(os.path.join(work, "thousand"))
        if loops:
            print(
                f"the cases' own loops during the run (report wall_time_s): {describe_spread(loops)};"
                f" at the fastest, {len(loops)} cases on {len(before)} CPUs take"
                f" {len(loops) * loops[0] / len(before):.1f} s"
            )

        one = os.path.join(work, "one.toml")
        with open(one, "w") as f:
            f.write(ONE)
        rows = []
        pairings = [("none", ["--record", "none"]), ("failed", ["--record", "all"]), ("failed", ["--record", "all", "--report-only"])]
        for n, (keep, bare_flags) in enumerate(pairings):
            bare, runner = [], []
            for i in range(args.repeats):
                d = os.path.join(work, f"bare-{n}-{i}")
                bare.append(timed([q, "run", "exp1", "--clock", "lockstep", "--no-plots", *bare_flags, "--out", d]))
                shutil.rmtree(d, ignore_errors=True)
                d = os.path.join(work, f"runner-{n}-{i}")
                runner.append(timed([q, "test", one, "--keep", keep, "--out", d]))
                shutil.rmtree(d, ignore_errors=True)
            b, r = statistics.median(bare), statistics.median(runner)
            rows.append((keep, " ".join(bare_flags), b, r))
        print("| runner `--keep` | bare run's flags | bare `quadloop run` median s | `quadloop test` median s | overhead |")
        print("| --- | --- | ---: | ---: | ---: |")
        for keep, flags, b, r in rows:
            print(f"| {keep} | `{flags}` | {b:.2f} | {r:.2f} | {100 * (r - b) / b:+.1f} % |")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
