#!/usr/bin/env python3
"""The README's plant-model table: exp1, exp4, exp5 and yaw-turn under `paper` and
`rigid-body`, flown in-process (`quadloop sim --model M --record none --no-plots`).

    python3 bench/models_table.py [--quadloop target/release/quadloop]
"""
import argparse
import json
import os
import subprocess
import tempfile

SCENARIOS = ["exp1", "exp4", "exp5", "yaw-turn"]
MODELS = ["paper", "rigid-body"]


def fly(quadloop, scenario, model, out):
    subprocess.run(
        [quadloop, "sim", scenario, "--model", model, "--record", "none", "--no-plots", "--out", out],
        check=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    with open(os.path.join(out, "report.json")) as f:
        return json.load(f)


def flat(metrics):
    """Every figure of a report's metrics, by dotted name."""
    out = {}
    for key, value in metrics.items():
        if isinstance(value, dict):
            out.update({f"{key}.{axis}": v for axis, v in value.items()})
        else:
            out[key] = value
    return out


def largest_change(r, base):
    """The metric that moved most, relative to `base` (the paper model's run)."""
    if base is None:
        return "–"
    a, b = flat(r["metrics"]), flat(base["metrics"])
    name, change = max(
        ((k, (a[k] - b[k]) / abs(b[k])) for k in a if b[k] not in (0, None) and a[k] is not None),
        key=lambda kv: abs(kv[1]),
    )
    return f"{name} {100 * change:+.2g} %" if change else "none"


def row(scenario, model, r, base):
    m = r["metrics"]
    axes = lambda key, fmt: " / ".join(fmt.format(m[key][a]) for a in "xyz")
    return "| {} | {} | {} | {} | {} | {:.1f} | {:.3f} | {:.3f} | {} |".format(
        scenario,
        model,
        r["outcome"],
        axes("itae", "{:.3f}"),
        axes("rms_error", "{:.4f}"),
        m["isci"]["u"],
        m["max_tilt"],
        m["max_error"]["psi"],
        largest_change(r, base),
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quadloop", default="target/release/quadloop")
    args = ap.parse_args()
    quadloop = os.path.abspath(args.quadloop)
    print("| scenario | model | outcome | ITAE x / y / z | RMS x / y / z [m] | ISCI u [N² s] | max tilt [rad] | max \\|e_ψ\\| [rad] | largest change against paper |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | --- |")
    with tempfile.TemporaryDirectory(prefix="quadloop-models-") as work:
        for scenario in SCENARIOS:
            base = None
            for model in MODELS:
                out = os.path.join(work, f"{scenario}-{model}")
                r = fly(quadloop, scenario, model, out)
                print(row(scenario, model, r, base))
                base = base or r


if __name__ == "__main__":
    main()
