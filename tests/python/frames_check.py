"""Checks bindings/python/quadloop_frames.py; run by tests/tests/python_frames.rs.

Standard library only. First checks the module on its own (round trips, inverses, the worked
example of docs/frames.md, the NED/FRD helpers), then, given a JSON list of calls on stdin,
[{"fn": NAME, "args": [...]}, ...], prints one line of JSON: the result of each call
flattened to a list of numbers, for the Rust test to compare with the frames crate. With nothing
on stdin it runs the checks of its own only and prints [].

By hand: `echo '[{"fn": "zyx_from_euler", "args": [[0, -0.2, 1.5707963267948966]]}]' |
python3 tests/python/frames_check.py`. Exit code 1, with each failure on stderr, if a check
fails.
"""

import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bindings", "python"))
import quadloop_frames as qf  # noqa: E402

TOL = 1e-12
FAILURES = []

# Away from the singularities (|phi| < pi/2, |pitch| < pi/2), as in the frames crate's tests.
ATTITUDES = [
    (0.0, 0.0, 0.0),
    (0.3, -0.2, 1.1),
    (-0.7, 1.2, -2.9),
    (1.3, -2.5, 3.0),
    (0.01, 0.02, -0.03),
    (-1.4, 0.4, 0.7),
    (0.5, 3.0, -1.5),
]


def flat(value):
    """A number, or nested sequences of numbers, as one flat list of floats."""
    if isinstance(value, (int, float)):
        return [float(value)]
    return [x for item in value for x in flat(item)]


def close(a, b, tol=TOL):
    a, b = flat(a), flat(b)
    return len(a) == len(b) and all(abs(x - y) <= tol for x, y in zip(a, b))


def check(ok, what):
    if not ok:
        FAILURES.append(what)


def same_attitude(p, q):
    return close(p, q) or close(p, [-c for c in q])


def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def self_checks():
    for eta in ATTITUDES:
        phi, theta, psi = eta
        r = qf.matrix_from_euler(eta)
        check(close(matmul(r, list(zip(*r))), [[1, 0, 0], [0, 1, 0], [0, 0, 1]]), f"R(eta) orthonormal {eta}")
        # body z is eq. (4)'s thrust direction turned by yaw
        paper = (-math.sin(theta), math.cos(theta) * math.sin(phi), math.cos(theta) * math.cos(phi))
        turned = (
            math.cos(psi) * paper[0] - math.sin(psi) * paper[1],
            math.sin(psi) * paper[0] + math.cos(psi) * paper[1],
            paper[2],
        )
        check(close([row[2] for row in r], turned), f"thrust direction {eta}")
        check(close(qf.euler_from_matrix(r), eta), f"euler_from_matrix round trip {eta}")
        q = qf.quaternion_from_euler(eta)
        check(q[0] >= 0.0, f"w >= 0 {eta}: {q}")
        check(close(qf.euler_from_quaternion(q), eta), f"euler_from_quaternion round trip {eta}")
        check(close(qf.matrix_from_quaternion(q), r), f"matrix_from_quaternion {eta}")
        scaled = [-3.0 * c for c in q]
        check(close(qf.euler_from_quaternion(scaled), eta), f"unnormalised, negated quaternion {eta}")
        rpy = qf.zyx_from_euler(eta)
        check(close(qf.euler_from_zyx(rpy), eta), f"euler_from_zyx round trip {eta}")
        check(close(qf.matrix_from_zyx(rpy), r), f"matrix_from_zyx {eta}")
        check(same_attitude(qf.quaternion_from_zyx(rpy), q), f"quaternion_from_zyx {eta}")
        # the Hamilton product composes rotations as the matrices do
        q2 = qf.quaternion_from_euler((0.2, -0.1, 0.4))
        check(
            close(qf.matrix_from_quaternion(qf.quaternion_multiply(q, q2)), matmul(r, qf.matrix_from_euler((0.2, -0.1, 0.4)))),
            f"quaternion_multiply {eta}",
        )
        # rates: W W^-1 = I, omega = W eta_dot is the rate of R, and power is frame-free
        for model in qf.MODELS:
            w, wi = qf.rate_matrix(model, eta), qf.rate_matrix_inverse(model, eta)
            check(close(matmul(w, wi), [[1, 0, 0], [0, 1, 0], [0, 0, 1]]), f"W W^-1 {model} {eta}")
            body = (0.1, -0.2, 0.05)
            back = qf.body_torque(model, eta, qf.generalised_torque(model, eta, body))
            check(close(back, body), f"torque round trip {model} {eta}")
        eta_dot = (0.7, -1.3, 2.1)
        h = 1e-6
        plus = qf.matrix_from_euler([e + h * d for e, d in zip(eta, eta_dot)])
        minus = qf.matrix_from_euler([e - h * d for e, d in zip(eta, eta_dot)])
        r_dot = [[(plus[i][j] - minus[i][j]) / (2 * h) for j in range(3)] for i in range(3)]
        skew = matmul(list(zip(*r)), r_dot)
        omega = (skew[2][1], skew[0][2], skew[1][0])
        check(close(qf.body_rates(eta, eta_dot), omega, 1e-7), f"body_rates are R's {eta}")
        check(close(qf.euler_rates(eta, qf.body_rates(eta, eta_dot)), eta_dot, 1e-9), f"euler_rates {eta}")
        tau_eta = qf.generalised_torque("rigid-body", eta, body)
        power = sum(t * d for t, d in zip(tau_eta, eta_dot)) - sum(t * o for t, o in zip(body, qf.body_rates(eta, eta_dot)))
        check(abs(power) < TOL, f"power {eta}: {power}")
        # NED/FRD: the matrix is T_ned_enu R T_flu_frd, and the inverse brings q back
        ned = qf.ned_frd_from_enu_flu(q)
        swap = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]
        flip = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]
        check(close(qf.matrix_from_quaternion(ned), matmul(swap, matmul(r, flip))), f"NED/FRD matrix {eta}")
        check(close(qf.enu_flu_from_ned_frd(ned), q), f"NED/FRD round trip {eta}")
        roll, pitch, yaw = rpy
        roll_n, pitch_n, yaw_n = qf.zyx_from_quaternion(ned)
        check(
            close((roll_n, pitch_n), (roll, -pitch)) and close(math.remainder(yaw_n - (math.pi / 2 - yaw), 2 * math.pi), 0.0),
            f"NED/FRD Z-Y-X angles (roll, -pitch, pi/2 - yaw) {eta}",
        )

    for rpy in [(c, 0.5 * b, a) for a, b, c in ATTITUDES]:
        check(close(qf.zyx_from_matrix(qf.matrix_from_zyx(rpy)), rpy), f"zyx_from_matrix round trip {rpy}")
        check(close(qf.zyx_from_quaternion(qf.quaternion_from_zyx(rpy)), rpy), f"zyx_from_quaternion round trip {rpy}")

    # docs/frames.md's worked example
    eta = (0.0, -0.2, math.pi / 2)
    check(close([row[2] for row in qf.matrix_from_euler(eta)], (0.0, math.sin(0.2), math.cos(0.2))), "worked example: thrust")
    check(close(qf.zyx_from_euler(eta), (0.0, 0.2, math.pi / 2)), "worked example: Z-Y-X")
    s, c = math.sin(math.pi / 4), math.cos(math.pi / 4)
    want = (c * math.cos(0.1), -s * math.sin(0.1), c * math.sin(0.1), s * math.cos(0.1))
    check(close(qf.quaternion_from_euler(eta), want), "worked example: quaternion")

    try:
        qf.rate_matrix("ned", (0.0, 0.0, 0.0))
        check(False, "an unknown model is refused")
    except ValueError:
        pass


def main():
    self_checks()
    text = "" if sys.stdin.isatty() else sys.stdin.read()
    calls = json.loads(text) if text.strip() else []
    results = []
    for call in calls:
        try:
            results.append(flat(getattr(qf, call["fn"])(*call["args"])))
        except Exception as e:  # the Rust side reports which call
            FAILURES.append(f"{call['fn']}{tuple(call['args'])}: {type(e).__name__}: {e}")
            results.append([])
    if FAILURES:
        for f in FAILURES:
            print(f"FAILED: {f}", file=sys.stderr)
        sys.exit(1)
    print(json.dumps(results))


if __name__ == "__main__":
    main()
