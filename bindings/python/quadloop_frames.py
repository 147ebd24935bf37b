# Hand-written, not generated (unlike quadloop_bus.py beside it): the conversions of the Rust
# crate frames (frames/src/lib.rs), function for function. tests/tests/python_frames.rs
# checks every function here against the Rust one to 1e-12; change both together.
"""Frames and attitude conventions of quadloop, in Python (standard library only).

The conventions are explained, with formulas and a worked example, in docs/frames.md.

World frame: ENU, x and y horizontal, z up (gravity along -z). Body frame: FLU, x forward
(rotor 1 of the paper's eq. 1), y left (rotor 2), z up along the thrust.

Three descriptions of one attitude, each body to world (v_world = R v_body):

- the paper's Euler angles eta = (phi, theta, psi):
  R(eta) = Rz(psi) Rx(-phi) Ry(-theta), whose third column (the thrust direction) is
  Rz(psi) (-sin theta, cos theta sin phi, cos theta cos phi), eq. (4) turned by yaw;
  singular at phi = +-pi/2;
- standard aerospace Z-Y-X angles rpy = (roll, pitch, yaw):
  R = Rz(yaw) Ry(pitch) Rx(roll); singular at pitch = +-pi/2;
- the unit quaternion q = (w, x, y, z), Hamilton product, w >= 0, as the `state` topic
  carries it (the convention of ROS geometry_msgs/Quaternion and Eigen).

Matrices are tuples of three row tuples: r[i][j] is the entry of row i + 1, column j + 1
(r[2][1] is R32). Angles in radians. Vectors are 3-tuples.

W(eta), the map from Euler rates to body rates omega = W(eta) eta_dot, depends on the plant
model ("paper" or "rigid-body", scenario key plant.model):

- "paper": W = [[1, 0, -s theta], [0, c phi, s phi c theta], [0, -s phi, c phi c theta]]
  (eq. 5 as the paper uses it, docs/paper-notes.md 2);
- "rigid-body": the true rate map of R(eta),
  W = [[-c theta, 0, s theta c phi], [0, -1, -s phi], [s theta, 0, c theta c phi]].

body_rates and euler_rates always use the rigid-body W (the rates of R(eta), which the
`state` topic carries); generalised_torque and body_torque take the model.

Example:

    import quadloop_frames as qf
    eta = (0.0, -0.2, math.pi / 2)      # pitched to fly forward, yawed 90 degrees left
    qf.matrix_from_euler(eta)           # third column (0, sin 0.2, cos 0.2)
    qf.zyx_from_euler(eta)              # (0, 0.2, pi/2)
    qf.quaternion_from_euler(eta)
"""

import math

__all__ = [
    "MODELS",
    "matrix_from_euler",
    "euler_from_matrix",
    "quaternion_from_euler",
    "euler_from_quaternion",
    "matrix_from_quaternion",
    "zyx_from_euler",
    "euler_from_zyx",
    "matrix_from_zyx",
    "zyx_from_matrix",
    "quaternion_from_zyx",
    "zyx_from_quaternion",
    "rate_matrix",
    "rate_matrix_inverse",
    "body_rates",
    "euler_rates",
    "generalised_torque",
    "body_torque",
    "quaternion_multiply",
    "Q_ENU_TO_NED",
    "Q_FLU_TO_FRD",
    "ned_frd_from_enu_flu",
    "enu_flu_from_ned_frd",
]

#: The plant models, as the scenario key plant.model names them.
MODELS = ("paper", "rigid-body")


# --- small linear algebra -------------------------------------------------------------------


def _mul(a, b):
    """The matrix product a b of two 3x3 matrices."""
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def _apply(a, v):
    """The product a v of a 3x3 matrix and a 3-vector."""
    return tuple(a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2] for i in range(3))


def _transpose(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


def _rx(angle):
    s, c = math.sin(angle), math.cos(angle)
    return ((1.0, 0.0, 0.0), (0.0, c, -s), (0.0, s, c))


def _ry(angle):
    s, c = math.sin(angle), math.cos(angle)
    return ((c, 0.0, s), (0.0, 1.0, 0.0), (-s, 0.0, c))


def _rz(angle):
    s, c = math.sin(angle), math.cos(angle)
    return ((c, -s, 0.0), (s, c, 0.0), (0.0, 0.0, 1.0))


def _clamp(x):
    return max(-1.0, min(1.0, x))


def _axis_quaternion(axis, angle):
    """The quaternion of a rotation by angle about coordinate axis 0 (x), 1 (y) or 2 (z)."""
    q = [math.cos(0.5 * angle), 0.0, 0.0, 0.0]
    q[1 + axis] = math.sin(0.5 * angle)
    return tuple(q)


def _positive(q):
    """(w, x, y, z) with w >= 0: q and -q are the same attitude."""
    return tuple(-c for c in q) if q[0] < 0.0 else tuple(q)


def _check_model(model):
    if model not in MODELS:
        raise ValueError(f"plant model {model!r}: expected one of {', '.join(MODELS)}")


# --- the three descriptions of an attitude --------------------------------------------------


def matrix_from_euler(eta):
    """R(eta) = Rz(psi) Rx(-phi) Ry(-theta) of the paper's angles eta = (phi, theta, psi):
    body to world. Its third column is eq. (4)'s thrust direction turned by yaw."""
    phi, theta, psi = eta
    return _mul(_rz(psi), _mul(_rx(-phi), _ry(-theta)))


def euler_from_matrix(r):
    """The paper's angles (phi, theta, psi) of R, the inverse of matrix_from_euler:
    phi = -asin R32 in [-pi/2, pi/2], theta = atan2(R31, R33), psi = atan2(-R12, R22),
    both in (-pi, pi]. The third row of R is (c phi s theta, -s phi, c phi c theta), its
    middle column (-s psi c phi, c psi c phi, -s phi). Singular at phi = +-pi/2."""
    phi = -math.asin(_clamp(r[2][1]))
    theta = math.atan2(r[2][0], r[2][2])
    psi = math.atan2(-r[0][1], r[1][1])
    return (phi, theta, psi)


def quaternion_from_euler(eta):
    """The quaternion (w, x, y, z) of R(eta): qz(psi) * qx(-phi) * qy(-theta), w >= 0."""
    phi, theta, psi = eta
    q = quaternion_multiply(
        _axis_quaternion(2, psi),
        quaternion_multiply(_axis_quaternion(0, -phi), _axis_quaternion(1, -theta)),
    )
    return _positive(q)


def euler_from_quaternion(q):
    """The paper's angles of a quaternion (w, x, y, z); it need not be normalised."""
    return euler_from_matrix(matrix_from_quaternion(q))


def matrix_from_quaternion(q):
    """The rotation matrix (body to world) of a quaternion (w, x, y, z), normalised first."""
    n = math.sqrt(sum(c * c for c in q))
    w, x, y, z = (c / n for c in q)
    return (
        (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)),
        (2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)),
        (2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)),
    )


def zyx_from_euler(eta):
    """The standard Z-Y-X angles (roll, pitch, yaw) of the attitude the paper's eta describe."""
    return zyx_from_matrix(matrix_from_euler(eta))


def euler_from_zyx(rpy):
    """The paper's eta of the attitude given by Z-Y-X angles (roll, pitch, yaw)."""
    return euler_from_matrix(matrix_from_zyx(rpy))


def matrix_from_zyx(rpy):
    """R = Rz(yaw) Ry(pitch) Rx(roll): body to world."""
    roll, pitch, yaw = rpy
    return _mul(_rz(yaw), _mul(_ry(pitch), _rx(roll)))


def zyx_from_matrix(r):
    """The Z-Y-X angles of R: roll = atan2(R32, R33), pitch = -asin R31 in [-pi/2, pi/2],
    yaw = atan2(R21, R11); roll and yaw in (-pi, pi]. Singular at pitch = +-pi/2."""
    roll = math.atan2(r[2][1], r[2][2])
    pitch = -math.asin(_clamp(r[2][0]))
    yaw = math.atan2(r[1][0], r[0][0])
    return (roll, pitch, yaw)


def quaternion_from_zyx(rpy):
    """The quaternion (w, x, y, z) of Z-Y-X angles: qz(yaw) * qy(pitch) * qx(roll), w >= 0."""
    roll, pitch, yaw = rpy
    q = quaternion_multiply(
        _axis_quaternion(2, yaw),
        quaternion_multiply(_axis_quaternion(1, pitch), _axis_quaternion(0, roll)),
    )
    return _positive(q)


def zyx_from_quaternion(q):
    """The Z-Y-X angles (roll, pitch, yaw) of a quaternion (w, x, y, z)."""
    return zyx_from_matrix(matrix_from_quaternion(q))


# --- rates and torques ----------------------------------------------------------------------


def rate_matrix(model, eta):
    """W(eta) of the plant model ("paper" or "rigid-body"): omega = W eta_dot. Yaw does not
    enter. Rust: frames::kinematics::TiltTrig::rate_matrix."""
    _check_model(model)
    sp, cp = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    if model == "paper":
        return ((1.0, 0.0, -st), (0.0, cp, sp * ct), (0.0, -sp, cp * ct))
    return ((-ct, 0.0, st * cp), (0.0, -1.0, -sp), (st, 0.0, ct * cp))


def rate_matrix_inverse(model, eta):
    """W(eta)^-1 of the plant model in closed form: cos theta != 0 for "paper", cos phi != 0
    for "rigid-body". Rust: frames::kinematics::TiltTrig::rate_matrix_inverse."""
    _check_model(model)
    sp, cp = math.sin(eta[0]), math.cos(eta[0])
    st, ct = math.sin(eta[1]), math.cos(eta[1])
    if model == "paper":
        tt = st / ct
        return ((1.0, sp * tt, cp * tt), (0.0, cp, -sp), (0.0, sp / ct, cp / ct))
    tp = sp / cp
    return ((-ct, 0.0, st), (-tp * st, -1.0, -tp * ct), (st / cp, 0.0, ct / cp))


def body_rates(eta, eta_dot):
    """[rad/s] Body rates omega (FLU) of the attitude R(eta) moving at eta_dot:
    omega = W eta_dot with the rigid-body W, whatever the plant model (the rates the `state`
    topic carries, which agree with its quaternion: q_dot = q * (0, omega) / 2)."""
    return _apply(rate_matrix("rigid-body", eta), eta_dot)


def euler_rates(eta, omega):
    """[rad/s] eta_dot for body rates omega: the inverse of body_rates (cos phi != 0)."""
    return _apply(rate_matrix_inverse("rigid-body", eta), omega)


def generalised_torque(model, eta, body):
    """[N m] The generalised torques tau_eta = W(eta)^T tau_b of eq. (5) that body torques
    tau_b (FLU) make under the plant model: what a controller that computes body torques
    sends as CommandSample.torque in the `ideal` fidelity."""
    return _apply(_transpose(rate_matrix(model, eta)), body)


def body_torque(model, eta, generalised):
    """[N m] The body torques tau_b = W(eta)^-T tau_eta behind generalised torques tau_eta
    under the plant model: the inverse of generalised_torque."""
    return _apply(_transpose(rate_matrix_inverse(model, eta)), generalised)


# --- quaternions and NED/FRD ----------------------------------------------------------------


def quaternion_multiply(a, b):
    """The Hamilton product a * b of quaternions (w, x, y, z): the rotation b, then a."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


#: The frame change between ENU and NED world axes: a half turn about (1, 1, 0)/sqrt 2,
#: whose matrix [[0, 1, 0], [1, 0, 0], [0, 0, -1]] takes ENU coordinates to NED (and back).
Q_ENU_TO_NED = (0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0)

#: The frame change between FLU and FRD body axes: a half turn about x, diag(1, -1, -1).
Q_FLU_TO_FRD = (0.0, 1.0, 0.0, 0.0)


def ned_frd_from_enu_flu(q):
    """The attitude quaternion (w, x, y, z), FRD body to NED world (PX4, MAVLink), of a
    quadloop quaternion (FLU body to ENU world, the `state` topic's):
    q_NED_FRD = Q_ENU_TO_NED * q * Q_FLU_TO_FRD, w >= 0. Not in the frames crate; see
    docs/frames.md, "NED and FRD"."""
    return _positive(quaternion_multiply(Q_ENU_TO_NED, quaternion_multiply(q, Q_FLU_TO_FRD)))


def enu_flu_from_ned_frd(q):
    """The inverse of ned_frd_from_enu_flu (both frame changes are half turns, their own
    inverses, so it is the same product)."""
    return _positive(quaternion_multiply(Q_ENU_TO_NED, quaternion_multiply(q, Q_FLU_TO_FRD)))
