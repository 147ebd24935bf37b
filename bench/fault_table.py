#!/usr/bin/env python3
"""The fault table of issue 4 (not in CI): one Exp. 1 run per fault, the fault at t = 20 s,
and the report's `faults` entry of each as one markdown row. Plant faults run in `sim`,
sample faults in lockstep (deterministic), process faults and a frozen sensor in real time.

    python3 bench/fault_table.py [target/release/quadloop]
"""
import json, os, subprocess, sys, tempfile

BIN = sys.argv[1] if len(sys.argv) > 1 else "target/release/quadloop"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASE = open(os.path.join(ROOT, "scenarios", "exp1.toml")).read()

CASES = [
    # (label, mode, extra args, fault TOML, fidelity rotors?)
    ("sensor-noise x σ 1 cm, 5 s", "sim", [], 'kind = "sensor-noise"\nchannel = "x"\nat = 20.0\nduration = 5.0\nsigma = 0.01', False),
    ("sensor-bias z +5 cm, 5 s", "sim", [], 'kind = "sensor-bias"\nchannel = "z"\nat = 20.0\nduration = 5.0\nbias = 0.05', False),
    ("sensor-drift x 2 cm/s, 5 s", "sim", [], 'kind = "sensor-drift"\nchannel = "x"\nat = 20.0\nduration = 5.0\nrate = 0.02', False),
    ("sensor-dropout z, 0.5 s", "sim", [], 'kind = "sensor-dropout"\nchannel = "z"\nat = 20.0\nduration = 0.5', False),
    ("rotor-efficiency rotor 2 at 70 %, 5 s (rotors)", "sim", [], 'kind = "rotor-efficiency"\nrotor = 2\nat = 20.0\nduration = 5.0\nefficiency = 0.7', True),
    ("rotor-stuck rotor 1 at 300 rad/s, 0.2 s (rotors)", "sim", [], 'kind = "rotor-stuck"\nrotor = 1\nat = 20.0\nduration = 0.2\nspeed = 300.0', True),
    ("drop command every 2nd, 10", "run", ["--clock", "lockstep"], 'kind = "drop"\ntopic = "command"\nat = 20.0\nevery = 2\ncount = 10', False),
    ("delay command 1 tick, 10", "run", ["--clock", "lockstep"], 'kind = "delay"\ntopic = "command"\nat = 20.0\nticks = 1\ncount = 10', False),
    ("duplicate sensor, 0.5 s", "run", ["--clock", "lockstep"], 'kind = "duplicate"\ntopic = "sensor"\nat = 20.0\nduration = 0.5', False),
    ("reorder command, 10", "run", ["--clock", "lockstep"], 'kind = "reorder"\ntopic = "command"\nat = 20.0\ncount = 10', False),
    ("corrupt command thrust NaN, 5", "run", ["--clock", "lockstep"], 'kind = "corrupt"\ntopic = "command"\nat = 20.0\ncount = 5\nfield = "thrust"\nvalue = "nan"', False),
    ("corrupt sensor z = +inf, 0.1 s", "run", ["--clock", "lockstep"], 'kind = "corrupt"\ntopic = "sensor"\nat = 20.0\nduration = 0.1\nfield = "z"\nvalue = "inf"', False),
    ("freeze sensor, 0.3 s", "run", [], 'kind = "freeze"\ntopic = "sensor"\nat = 20.0\nduration = 0.3', False),
    ("stall controller, 0.2 s", "run", [], 'kind = "stall"\nprocess = "controller"\nat = 20.0\nduration = 0.2', False),
    ("kill reference, restart after 50 ms", "run", [], 'kind = "kill"\nprocess = "reference"\nat = 20.0\nrestart_after = 0.05', False),
    ("kill controller, restart, checkpoint", "run", [], 'kind = "kill"\nprocess = "controller"\nat = 20.0\nrestart_after = 0.0', False),
    ("kill controller, restart from zero", "run", ["--fresh-restart"], 'kind = "kill"\nprocess = "controller"\nat = 20.0\nrestart_after = 0.0', False),
    ("kill controller for good", "run", [], 'kind = "kill"\nprocess = "controller"\nat = 20.0', False),
    ("kill logger, restart at once", "run", [], 'kind = "kill"\nprocess = "logger"\nat = 20.0\nrestart_after = 0.0', False),
]


def fmt(v, nd=3):
    return "–" if v is None else f"{v:.{nd}f}"


def main():
    tmp = tempfile.mkdtemp(prefix="quadloop-faults-")
    print("| fault | how | outcome | detected s | reactions | max error during / after m | max tilt during / after rad | recovery s | misses |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for i, (label, mode, extra, fault, rotors) in enumerate(CASES):
        text = BASE + "\n[[faults]]\n" + fault + "\n"
        if rotors:
            text = text.replace('fidelity = "ideal"', 'fidelity = "rotors"', 1)
        path = os.path.join(tmp, f"case{i}.toml")
        open(path, "w").write(text)
        out = os.path.join(tmp, f"run{i}")
        how = "sim" if mode == "sim" else ("lockstep" if "lockstep" in extra else "real time")
        subprocess.run([BIN, mode, path, "--duration", "30", "--out", out] + extra,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            r = json.load(open(os.path.join(out, "report.json")))
        except OSError:
            print(f"| {label} | {how} | no report | | | | | | |")
            continue
        f = (r.get("faults") or [{}])[0]
        reactions = ", ".join(f"{k} {v}" for k, v in (f.get("reactions") or {}).items() if v)
        print(f"| {label} | {how} | {r['outcome']} | {fmt(f.get('detected_s'))} | {reactions or '–'} | "
              f"{fmt(f.get('max_error_during_m'))} / {fmt(f.get('max_error_after_m'))} | "
              f"{fmt(f.get('max_tilt_during_rad'))} / {fmt(f.get('max_tilt_after_rad'))} | "
              f"{fmt(f.get('recovery_time_s'))} | {r.get('deadline_misses', '–')} |")


main()
