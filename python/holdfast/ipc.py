"""iceoryx2 access to a Holdfast run, with the service settings Rust uses.

A run is an iceoryx2 file prefix (``HOLDFAST_IPC_PREFIX``, default ``holdfast_``; the launcher's
``--ipc-prefix``). Services are opened with every setting ``shared_types::ipc`` gives them
(``holdfast.messages`` carries them, generated from Rust), so a Python process may be the
first to open a service, or the second. Like Rust, every topic has a wake-up event
``<name>/ready`` that a publisher notifies after each message.

    from holdfast import ipc, messages as m
    node = ipc.create_node(prefix="holdfast_")
    states = ipc.Subscriber(node, m.VESSEL_STATE)
    if states.wait(1.0):
        print(states.latest())
"""

from __future__ import annotations

import os
import time
from typing import List, Optional

import iceoryx2 as iox2

from . import messages as m

__all__ = [
    "prefix_from_env",
    "config_for_prefix",
    "create_node",
    "open_topic",
    "open_rpc",
    "Publisher",
    "Subscriber",
    "monotonic_ns",
]


def monotonic_ns() -> int:
    """CLOCK_MONOTONIC in ns: the host clock of every message header (``shared_types::time``)."""
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def prefix_from_env() -> str:
    """The run's prefix: ``HOLDFAST_IPC_PREFIX``, else Rust's default (``holdfast_``)."""
    return os.environ.get(m.PREFIX_ENV, m.DEFAULT_PREFIX)


def config_for_prefix(prefix: Optional[str] = None):
    """An iceoryx2 configuration whose files carry ``prefix`` (as ``ipc::config_for_prefix``:
    the defaults, no configuration file read)."""
    cfg = iox2.config.default()
    cfg.global_cfg.prefix = iox2.FileName.new(prefix if prefix is not None else prefix_from_env())
    return cfg


def create_node(name: Optional[str] = None, prefix: Optional[str] = None):
    """A node on the run ``prefix`` (default: :func:`prefix_from_env`).

    iceoryx2 is told not to install signal handlers (as in Rust), so Ctrl-C keeps working in a
    script or a Jupyter kernel; :func:`holdfast.stage.serve_stage` installs its own.
    """
    iox2.set_log_level(iox2.LogLevel.Warn)
    name = name or "holdfast-py-%d" % os.getpid()
    return (
        iox2.NodeBuilder.new()
        .name(iox2.NodeName.new(name))
        .config(config_for_prefix(prefix))
        .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
        .create(iox2.ServiceType.Ipc)
    )


def open_topic(node, topic: "m.Topic"):
    """The publish-subscribe service and its ``/ready`` event, as ``Topic::open`` opens them."""
    data = (
        node.service_builder(iox2.ServiceName.new(topic.name))
        .publish_subscribe(topic.payload)
        .history_size(topic.history)
        .subscriber_max_buffer_size(topic.buffer)
        .max_publishers(topic.max_publishers)
        .max_subscribers(topic.max_subscribers)
        .max_nodes(topic.max_nodes)
        .enable_safe_overflow(topic.safe_overflow)
        .open_or_create()
    )
    event = (
        node.service_builder(iox2.ServiceName.new(topic.event))
        .event()
        .max_nodes(topic.event_max_nodes)
        .max_notifiers(topic.event_max_notifiers)
        .max_listeners(topic.event_max_listeners)
        .open_or_create()
    )
    return data, event


def open_rpc(node, rpc: "m.Rpc"):
    """The request-response service, as ``Rpc::open`` opens it."""
    return (
        node.service_builder(iox2.ServiceName.new(rpc.name))
        .request_response(rpc.request, rpc.response)
        .max_clients(rpc.max_clients)
        .max_servers(rpc.max_servers)
        .max_nodes(rpc.max_nodes)
        .max_active_requests_per_client(rpc.max_active_requests_per_client)
        .open_or_create()
    )


class Publisher:
    """Publishes a topic like ``TopicPublisher::publish``: stamps the header (sequence from 1,
    host time, source time when left 0) and wakes the topic's listeners."""

    def __init__(self, node, topic: "m.Topic"):
        self.topic = topic
        data, event = open_topic(node, topic)
        self._publisher = data.publisher_builder().create()
        self._notifier = event.notifier_builder().create()
        self.last_seq = 0

    def publish(self, msg) -> "m.MessageHeader":
        """Sends ``msg`` (a ``topic.payload`` instance; its header is filled in, the caller
        sets ``header.vessel_time_s``). Returns the header as sent."""
        if not isinstance(msg, self.topic.payload):
            raise TypeError("%s carries %s, not %s" % (self.topic.name, self.topic.payload.__name__, type(msg).__name__))
        msg = type(msg).from_buffer_copy(msg)  # the caller's message stays as it was
        self.last_seq += 1
        h = msg.header
        h.seq = self.last_seq
        h.host_time_ns = monotonic_ns()
        if h.source_time_ns == 0:
            h.source_time_ns = h.host_time_ns
        self._publisher.send_copy(msg)
        self._notifier.notify()
        return m.MessageHeader.from_buffer_copy(h)

    def close(self):
        self._notifier.delete()
        self._publisher.delete()


class Subscriber:
    """Subscribes a topic like ``TopicSubscriber``: queued messages as copies, the newest one,
    sequence gaps, and a wait on the topic's ``/ready`` event."""

    def __init__(self, node, topic: "m.Topic"):
        self.topic = topic
        data, event = open_topic(node, topic)
        self._subscriber = data.subscriber_builder().create()
        self._listener = event.listener_builder().create()
        self._waitset = (
            iox2.WaitSetBuilder.new()
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )
        self._guard = self._waitset.attach_notification(self._listener)
        self._last_seq = 0
        self.received = 0
        self.sequence_gaps = 0

    def drain(self) -> List:
        """Every queued message (copies), oldest first."""
        out = []
        payload = self.topic.payload
        while True:
            sample = self._subscriber.receive()
            if sample is None:
                return out
            msg = payload.from_buffer_copy(sample.payload().contents)
            sample.delete()
            if hasattr(msg, "header"):
                seq = msg.header.seq
                # A new publisher (restart) starts again at 1: that is not a gap.
                if self._last_seq and seq > self._last_seq + 1:
                    self.sequence_gaps += seq - self._last_seq - 1
                self._last_seq = seq
            self.received += 1
            out.append(msg)

    def latest(self):
        """The newest message that arrived since the last call, or None."""
        queued = self.drain()
        return queued[-1] if queued else None

    def wait(self, timeout_s: float) -> bool:
        """Sleeps until a publisher signals a new message or ``timeout_s`` passes. True when
        woken by a message (or one is queued). A signal ends the wait early with False."""
        if self._subscriber.has_samples():
            self._listener.try_wait()
            return True
        if timeout_s <= 0:
            return False
        _, result = self._waitset.wait_and_process_with_timeout(iox2.Duration.from_secs_f64(timeout_s))
        woken = bool(self._listener.try_wait())
        if result in (iox2.WaitSetRunResult.Interrupt, iox2.WaitSetRunResult.TerminationRequest):
            return False
        return woken or self._subscriber.has_samples()

    def close(self):
        self._guard.delete()
        self._waitset.delete()
        self._listener.delete()
        self._subscriber.delete()
