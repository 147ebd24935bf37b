"""A quadloop run's services, opened with the official iceoryx2 package, and the per-tick
plumbing every example controller shares (docs/controller-interface.md): its ports, the
reference in force at tick k, and a command sent with its stamps. The launcher creates the
services; a controller only opens them.
"""

import os
import signal
import sys
import time

import iceoryx2 as iox2

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bindings", "python"))
import quadloop_bus as qb  # noqa: E402


class Run:
    """The run named by QUADLOOP_RUN: a node, and openers of its topics and their events.
    SIGTERM and SIGINT set `stopping` (the launcher ends a run with SIGTERM)."""

    def __init__(self):
        self.id = os.environ["QUADLOOP_RUN"]
        self.stopping = False
        signal.signal(signal.SIGTERM, self._stop)
        signal.signal(signal.SIGINT, self._stop)
        iox2.set_log_level(iox2.LogLevel.Error)
        self.node = (
            iox2.NodeBuilder.new()
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )

    def _stop(self, *_):
        self.stopping = True

    def pubsub(self, topic, sample_type):
        """The publish-subscribe service quadloop/<run>/<topic> of `sample_type`."""
        name = iox2.ServiceName.new(qb.service_name(self.id, topic))
        return self.node.service_builder(name).publish_subscribe(sample_type).open()

    def event(self, topic):
        """The event service quadloop/<run>/<topic>/wake."""
        name = iox2.ServiceName.new(qb.wake_service_name(self.id, topic))
        return self.node.service_builder(name).event().open()


def wait(listener, timeout):
    """Blocks on `listener` for up to `timeout` (an iox2.Duration). A signal interrupts the
    wait: SIGCONT after the bench stalled this process, SIGTERM at the end of the run; that is
    a wake-up with nothing new, not an error."""
    try:
        listener.timed_wait(timeout)
    except iox2.ListenerWaitError as e:
        if "InterruptSignal" not in str(e):
            raise


class ControllerPorts:
    """What every controller opens (docs/controller-interface.md, "What a controller does"):
    sensor and reference subscribers with small buffers, the command publisher, a listener
    on sensor/wake and a notifier on command/wake; `state=True` adds a state subscriber."""

    def __init__(self, run, state=False):
        pubsub, event = run.pubsub, run.event
        self.sensor = pubsub(qb.TOPIC_SENSOR, qb.SensorSample).subscriber_builder().buffer_size(8).create()
        self.references = (
            pubsub(qb.TOPIC_REFERENCE, qb.ReferenceSample).subscriber_builder().buffer_size(256).create()
        )
        self.state = (
            pubsub(qb.TOPIC_STATE, qb.StateSample).subscriber_builder().buffer_size(8).create() if state else None
        )
        self.command = pubsub(qb.TOPIC_COMMAND, qb.CommandSample).publisher_builder().create()
        self.sensor_wake = event(qb.TOPIC_SENSOR).listener_builder().create()
        self.command_wake = event(qb.TOPIC_COMMAND).notifier_builder().create()
        # reference samples by seq, until their tick passes; the one in force
        self._pending = {}
        self._reference = None

    def reference_for(self, k):
        """(seq, stamp_ns, [x*, y*, z*, ψ*], received_ns) of the newest reference sample with
        seq ≤ k, or None if none came yet (the first tick's may come after its sensor sample)."""
        while True:
            sample = self.references.receive()
            if sample is None:
                break
            r = sample.payload().contents
            self._pending[r.seq] = (r.seq, r.stamp_ns, list(r.position) + [r.yaw], time.monotonic_ns())
        for seq in sorted(seq for seq in self._pending if seq <= k):
            self._reference = self._pending.pop(seq)
        return self._reference

    def send(self, k, sensor_stamp, sensor_received, reference, fill):
        """Sends the command answering sensor sample k and notifies command/wake. `reference`
        is what `reference_for` gave (or None), `fill(command)` sets the control fields."""
        c = qb.CommandSample()
        c.seq = k
        c.sensor_stamp_ns = sensor_stamp
        c.sensor_received_ns = sensor_received
        if reference is not None:
            c.reference_seq, c.reference_stamp_ns, _, c.reference_received_ns = reference
        fill(c)
        c.stamp_ns = time.monotonic_ns()
        self.command.send_copy(c)
        self.command_wake.notify()


def newest(subscriber):
    """A copy of the newest sample's payload of `subscriber`, or None; older ones are
    dropped. Each sample is released as soon as it is copied: the services lend a
    subscriber at most two at once (a stalled controller may find eight queued)."""
    last = None
    while True:
        sample = subscriber.receive()
        if sample is None:
            return last
        payload = sample.payload().contents
        last = type(payload).from_buffer_copy(payload)
        del payload, sample
