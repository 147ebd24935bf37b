"""A quadloop run's services, opened with the official iceoryx2 package: what every example
controller does first (docs/controller-interface.md). The launcher creates the services; a
controller only opens them.
"""

import os
import signal
import sys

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
