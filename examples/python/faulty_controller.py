"""A controller that gets the interface wrong on purpose, for `quadloop dut check`.

Each `--mistake` is one a real device under test makes:

- `layout`: its command type is one field short of the bench's (472 bytes, not 480), so
  iceoryx2 refuses to open the `command` service (IncompatibleTypes);
- `seq`: it answers sensor sample k with seq k + 1;
- `silent`: it opens every port but never answers;
- `crash`: it answers for 500 ticks, then raises;
- `nan`: from t = 1 s it sends NaN thrust on every tick (the plant rejects each one);
- `slow`: it takes 3 ms to answer each sample (too long for a `command_timeout` of 2 ms).

When it answers, it commands hover thrust and no torque. `quadloop dut check --launch
examples/python/faulty.toml` shows what the check says (exit code 2); see
docs/controller-interface.md.
"""

import argparse
import ctypes
import os
import sys
import time
import tomllib

import iceoryx2 as iox2

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bindings", "python"))
import quadloop_bus as qb  # noqa: E402
from quadloop_run import Run, wait  # noqa: E402


class ShortCommandSample(ctypes.Structure):
    """The bench's CommandSample without its last field: the same type name, 8 bytes short."""

    _fields_ = [(name, kind) for name, kind in qb.CommandSample._fields_[:-1]]

    @staticmethod
    def type_name():
        return qb.CommandSample.type_name()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mistake", choices=["layout", "seq", "silent", "crash", "nan", "slow"], required=True)
    mistake = parser.parse_args().mistake
    run = Run()
    pubsub, event = run.pubsub, run.event

    sensor = pubsub(qb.TOPIC_SENSOR, qb.SensorSample).subscriber_builder().create()
    reference = pubsub(qb.TOPIC_REFERENCE, qb.ReferenceSample).subscriber_builder().create()
    command_type = ShortCommandSample if mistake == "layout" else qb.CommandSample
    command = pubsub(qb.TOPIC_COMMAND, command_type).publisher_builder().create()
    sensor_wake = event(qb.TOPIC_SENSOR).listener_builder().create()
    command_wake = event(qb.TOPIC_COMMAND).notifier_builder().create()
    print(f"faulty_controller: --mistake {mistake}, run {run.id}", flush=True)

    with open(os.environ["QUADLOOP_SCENARIO"], "rb") as f:
        mass = tomllib.load(f).get("vehicle", {}).get("mass", 0.98)
    answered = 0
    while not run.stopping:
        wait(sensor_wake, iox2.Duration.from_millis(10))
        while reference.receive() is not None:
            pass
        while True:
            sample = sensor.receive()
            if sample is None:
                break
            if mistake == "silent":
                continue
            s = sample.payload().contents
            c = qb.CommandSample()
            c.seq = s.seq + 1 if mistake == "seq" else s.seq
            c.sensor_stamp_ns = s.stamp_ns
            c.thrust = mass * 9.81
            if mistake == "nan" and s.seq >= 1000:
                c.thrust = float("nan")
            if mistake == "slow":
                time.sleep(0.003)
            c.rotor_speed[:] = [float("nan")] * qb.NUM_ROTORS
            command.send_copy(c)
            command_wake.notify()
            answered += 1
            if mistake == "crash" and answered == 500:
                raise RuntimeError("faulty_controller: --mistake crash: gave up after 500 answers")


if __name__ == "__main__":
    main()
