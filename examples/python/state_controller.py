"""A standard geometric controller for quadloop's rigid-body plant, in Python, as a device
under test: what a flight stack's position and attitude loops do, written from
docs/controller-interface.md and docs/frames.md alone.

It reads the full state (the `state` topic: ENU position and velocity, the body-to-world
quaternion, FLU body rates), never the paper's angles, and flies on SO(3):

- Position: the force wanted, F = m (g e_z − K_p e_p − K_v e_v), with e_v against the
  reference's rate (a filtered finite difference: the reference carries no derivatives).
- Thrust: u = F · R e_z, the part of F along the body z axis.
- Attitude: R_d has its z axis along F (tilted at most TILT_LIMIT) and its x axis in the
  vertical plane of the reference heading ψ*; the body torque is
  τ_b = −K_R e_R − K_ω ω + ω × I ω, e_R = ½ vee(R_dᵀ R − Rᵀ R_d)
  (T. Lee, M. Leok, N. H. McClamroch, "Geometric tracking control of a quadrotor UAV on
  SE(3)", CDC 2010).
- Output, by the run's fidelity (docs/frames.md, "Torques from a standard controller"):
  `ideal` sends u and τ_η = W(η)ᵀ τ_b for the scenario's plant model; `rotors` inverts
  eq. (1) for the four rotor speeds.

Run it through the bench: `quadloop run yaw-turn --launch examples/python/state.toml
--wait event`. It takes its run from the environment the launcher sets and needs the
`iceoryx2` package of examples/python/requirements.txt.
"""

import math
import os
import sys
import time
import tomllib

import iceoryx2 as iox2

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "bindings", "python"))
import quadloop_frames as qf  # noqa: E402
from pd_laws import RateEstimate, pd_gains  # noqa: E402
from quadloop_run import ControllerPorts, Run, newest, wait  # noqa: E402

GRAVITY = 9.81
TILT_LIMIT = 0.5  # [rad] largest angle of the wanted thrust from the vertical
# natural frequencies [rad/s] and damping of each loop
POSITION = (2.0, 1.0)
HEIGHT = (3.0, 1.0)
ATTITUDE = (25.0, 0.9)
YAW = (8.0, 1.0)
RATE_FILTER_S = 0.02  # [s] time constant of the reference-rate estimate's low-pass


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def normalised(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def column(r, j):
    return [r[0][j], r[1][j], r[2][j]]


def vee_of_skew_part(a, b):
    """vee(½ (Aᵀ B − Bᵀ A)) for rotation matrices A, B given as rows."""
    m = [[sum(a[k][i] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [0.5 * (m[2][1] - m[1][2]), 0.5 * (m[0][2] - m[2][0]), 0.5 * (m[1][0] - m[0][1])]


class GeometricController:
    def __init__(self, scenario, dt):
        vehicle = scenario.get("vehicle", {})
        rotors = scenario.get("rotors", {})
        self.mass = vehicle.get("mass", 0.98)
        self.inertia = vehicle.get("inertia", [0.012450, 0.012450, 0.024752])
        self.arm = vehicle.get("arm", 0.25)
        self.k_thrust = rotors.get("k_thrust", 1.25e-5)
        self.k_drag = rotors.get("k_drag", 2.0e-7)
        self.omega_range = (rotors.get("omega_min", 0.0), rotors.get("omega_max", 800.0))
        self.model = scenario.get("plant", {}).get("model", "paper")
        self.fidelity = scenario.get("fidelity", "ideal")
        self.dt = dt
        self.reference_rates = [RateEstimate(dt, RATE_FILTER_S) for _ in range(3)]

    def force(self, state, reference):
        """The force wanted in the world frame [N]."""
        v_ref = [rate.update(reference[i], self.dt) for i, rate in enumerate(self.reference_rates)]
        force = []
        for i in range(3):
            kp, kv = pd_gains(HEIGHT if i == 2 else POSITION)
            e_p = state.position[i] - reference[i]
            e_v = state.velocity[i] - v_ref[i]
            force.append(self.mass * (-kp * e_p - kv * e_v))
        force[2] += self.mass * GRAVITY
        # keep the wanted thrust within TILT_LIMIT of the vertical and pointing up
        force[2] = max(force[2], 0.2 * self.mass * GRAVITY)
        horizontal = math.hypot(force[0], force[1])
        most = force[2] * math.tan(TILT_LIMIT)
        if horizontal > most:
            force[0] *= most / horizontal
            force[1] *= most / horizontal
        return force

    def wanted_attitude(self, force, yaw):
        b3 = normalised(force)
        b2 = normalised(cross(b3, [math.cos(yaw), math.sin(yaw), 0.0]))
        b1 = cross(b2, b3)
        return [[b1[i], b2[i], b3[i]] for i in range(3)]

    def body_torque(self, r, r_wanted, omega):
        e_r = vee_of_skew_part(r_wanted, r)
        i_omega = [self.inertia[i] * omega[i] for i in range(3)]
        gyro = cross(omega, i_omega)
        tau = []
        for i in range(3):
            k_r, k_w = pd_gains(YAW if i == 2 else ATTITUDE)
            tau.append(self.inertia[i] * (-k_r * e_r[i] - k_w * omega[i]) + gyro[i])
        return tau

    def rotor_speeds(self, u, tau):
        """The inverse of eq. (1) for body torques τ_b (docs/frames.md)."""
        l, ratio = self.arm, self.k_thrust / self.k_drag
        front_back = 0.5 * (u + tau[2] * ratio)
        left_right = 0.5 * (u - tau[2] * ratio)
        forces = [
            0.5 * (front_back - tau[1] / l),  # 1 front
            0.5 * (left_right + tau[0] / l),  # 2 left
            0.5 * (front_back + tau[1] / l),  # 3 back
            0.5 * (left_right - tau[0] / l),  # 4 right
        ]
        lo, hi = self.omega_range
        return [min(hi, max(lo, math.sqrt(max(f, 0.0) / self.k_thrust))) for f in forces]

    def step(self, state, reference):
        """(thrust, τ_η, rotor speeds) for a StateSample and the reference (x*, y*, z*, ψ*)."""
        q = list(state.quaternion)
        r = qf.matrix_from_quaternion(q)
        force = self.force(state, reference)
        u = dot(force, column(r, 2))
        tau_b = self.body_torque(r, self.wanted_attitude(force, reference[3]), list(state.body_rates))
        eta = qf.euler_from_quaternion(q)
        tau_eta = qf.generalised_torque(self.model, eta, tau_b)
        speeds = self.rotor_speeds(u, tau_b) if self.fidelity == "rotors" else [math.nan] * 4
        return u, tau_eta, speeds


def main():
    dt = int(os.environ.get("QUADLOOP_DT_NS", "1000000")) * 1e-9
    with open(os.environ["QUADLOOP_SCENARIO"], "rb") as f:
        controller = GeometricController(tomllib.load(f), dt)
    run = Run()
    ports = ControllerPorts(run, state=True)
    print(f"state_controller: flying run {run.id} ({controller.model}, {controller.fidelity})", flush=True)

    timeout = iox2.Duration.from_millis(10)
    state = None
    while not run.stopping:
        wait(ports.sensor_wake, timeout)
        s = newest(ports.sensor)
        if s is None:
            continue
        k, sensor_stamp, received = s.seq, s.stamp_ns, time.monotonic_ns()
        # state k is published just before sensor k
        state = newest(ports.state) or state
        if state is None or state.seq != k:
            print(f"state_controller: no state sample for tick {k}", flush=True)
            if state is None:
                continue
        reference = ports.reference_for(k)
        # before the first reference: hold the present pose
        target = reference[2] if reference else (
            list(state.position) + [qf.euler_from_quaternion(list(state.quaternion))[2]]
        )
        u, tau_eta, speeds = controller.step(state, target)

        def fill(c):
            c.thrust = u
            c.torque[:] = tau_eta
            c.rotor_speed[:] = speeds

        ports.send(k, sensor_stamp, received, reference, fill)
    print("state_controller: stopped", flush=True)


if __name__ == "__main__":
    main()
