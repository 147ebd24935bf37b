"""A cascaded PD controller for quadloop's plant, in Python, as a device under test.

Not the paper's controller: a plain textbook one, so that the bench compares two.

- Position: a PD law on each axis gives the acceleration wanted, a = Kp e + Kd ė, where
  the velocities are estimated from the measured positions (the plant measures no
  velocities) by a filtered finite difference.
- Thrust and attitude references invert the plant's translation, eq. (4) of the paper
  (docs/controller-interface.md): u = m (g + a_z) / (cos φ cos θ), θ* = asin(−m a_x / u),
  φ* = asin(m a_y / (u cos θ)), clipped to a tilt limit.
- Attitude: a PD law per angle, scaled by the inertia, gives the generalised torques τ_η.

Run it through the bench: `quadloop run exp1 --launch examples/python/pd.toml`. It takes
its run from the environment the launcher sets (QUADLOOP_RUN, QUADLOOP_SCENARIO, …) and
needs the `iceoryx2` package of examples/python/requirements.txt.
"""

import math
import os
import sys
import time
import tomllib

import iceoryx2 as iox2

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bindings", "python"))
import quadloop_bus as qb  # noqa: E402
from pd_laws import RateEstimate, pd_gains  # noqa: E402
from quadloop_run import ControllerPorts, Run, newest, wait  # noqa: E402

GRAVITY = 9.81
TILT_LIMIT = 0.5  # [rad]
# natural frequencies [rad/s] and damping of each loop
POSITION = (2.5, 1.0)
HEIGHT = (4.0, 1.0)
ATTITUDE = (30.0, 0.9)
YAW = (12.0, 1.0)
RATE_FILTER_S = 0.004  # [s] time constant of the velocity estimate's low-pass


class PdController:
    def __init__(self, scenario, dt):
        vehicle = scenario.get("vehicle", {})
        self.mass = vehicle.get("mass", 0.98)
        self.inertia = vehicle.get("inertia", [0.012450, 0.012450, 0.024752])
        self.dt = dt
        self.rates = [RateEstimate(dt, RATE_FILTER_S) for _ in range(6)]
        self.reference_rates = [RateEstimate(dt, RATE_FILTER_S) for _ in range(4)]

    def step(self, q, reference):
        """Command fields (thrust, torque, attitude_ref) for measured q and reference
        (x*, y*, z*, ψ*)."""
        dq = [self.rates[i].update(q[i], self.dt) for i in range(6)]
        dr = [self.reference_rates[i].update(reference[i], self.dt) for i in range(4)]
        kp, kd = pd_gains(POSITION)
        ax = kp * (reference[0] - q[0]) + kd * (dr[0] - dq[0])
        ay = kp * (reference[1] - q[1]) + kd * (dr[1] - dq[1])
        kp, kd = pd_gains(HEIGHT)
        az = kp * (reference[2] - q[2]) + kd * (dr[2] - dq[2])
        phi, theta = q[3], q[4]
        u = self.mass * (GRAVITY + az) / max(math.cos(phi) * math.cos(theta), 0.5)
        u = max(u, 0.1 * self.mass * GRAVITY)
        clip = lambda v: max(-TILT_LIMIT, min(TILT_LIMIT, v))  # noqa: E731
        theta_ref = clip(math.asin(max(-1.0, min(1.0, -self.mass * ax / u))))
        phi_ref = clip(math.asin(max(-1.0, min(1.0, self.mass * ay / (u * math.cos(theta))))))
        kp, kd = pd_gains(ATTITUDE)
        tau_phi = self.inertia[0] * (kp * (phi_ref - phi) - kd * dq[3])
        tau_theta = self.inertia[1] * (kp * (theta_ref - theta) - kd * dq[4])
        kp, kd = pd_gains(YAW)
        tau_psi = self.inertia[2] * (kp * (reference[3] - q[5]) - kd * dq[5])
        return u, (tau_phi, tau_theta, tau_psi), (phi_ref, theta_ref)


def main():
    dt = int(os.environ.get("QUADLOOP_DT_NS", "1000000")) * 1e-9
    with open(os.environ["QUADLOOP_SCENARIO"], "rb") as f:
        controller = PdController(tomllib.load(f), dt)
    run = Run()
    ports = ControllerPorts(run)
    print(f"pd_controller: flying run {run.id}", flush=True)

    timeout = iox2.Duration.from_millis(10)
    nan = float("nan")
    while not run.stopping:
        wait(ports.sensor_wake, timeout)
        s = newest(ports.sensor)
        if s is None:
            continue
        k, sensor_stamp, q, received = s.seq, s.stamp_ns, list(s.measured), time.monotonic_ns()
        reference = ports.reference_for(k)
        # before the first reference: hold the measured pose rather than leave the tick
        # unanswered
        target = reference[2] if reference else [q[0], q[1], q[2], q[5]]
        u, tau, attitude_ref = controller.step(q, target)

        def fill(c):
            c.thrust = u
            c.torque[:] = tau
            c.attitude_ref[:] = attitude_ref
            c.rotor_speed[:] = [nan] * qb.NUM_ROTORS

        ports.send(k, sensor_stamp, received, reference, fill)
    print("pd_controller: stopped", flush=True)


if __name__ == "__main__":
    main()
