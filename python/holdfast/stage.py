"""Serve a controller stage (the motion controller or the thrust allocator) from Python.

With ``algorithm.motion_controller = "external"`` (or the allocator likewise) the controller
publishes a ``StageRequest`` each cycle on ``holdfast/stage/<stage>/request`` and waits, at
most its budget, for the ``StageReply`` with the same cycle on ``.../reply``. A stage also
announces itself with heartbeats (replies with cycle 0): the controller lets an external stage
be selected only while it hears from it. :func:`serve_stage` does all of that; you write the
law::

    from holdfast import messages as m
    from holdfast.stage import serve_stage

    def law(req):                       # a holdfast.messages.StageRequest
        return {"tau": [0.0, 0.0, 0.0]} # X (N), Y (N), N (N·m) in {b}

    serve_stage(m.external_stage.MOTION_CONTROLLER, law)

Frames, units and every request field: ``shared-types/src/messages.rs`` (``StageRequest``).
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time
import traceback
from typing import Callable, Optional

from . import ipc
from . import messages as m

__all__ = ["serve_stage", "stage_topics", "StageStats"]

_STAGE_NAMES = {
    "motion_controller": m.external_stage.MOTION_CONTROLLER,
    "motion-controller": m.external_stage.MOTION_CONTROLLER,
    "allocator": m.external_stage.ALLOCATOR,
}


def _stage_id(stage) -> int:
    if isinstance(stage, str):
        try:
            return _STAGE_NAMES[stage]
        except KeyError:
            raise ValueError("unknown stage %r: motion_controller or allocator" % stage) from None
    if stage not in (m.external_stage.MOTION_CONTROLLER, m.external_stage.ALLOCATOR):
        raise ValueError("unknown stage %r: holdfast.messages.external_stage.*" % (stage,))
    return int(stage)


def stage_topics(stage):
    """(request topic, reply topic) of ``stage`` (an ``external_stage`` value or its name)."""
    if _stage_id(stage) == m.external_stage.ALLOCATOR:
        return m.ALLOCATOR_STAGE_REQUEST, m.ALLOCATOR_STAGE_REPLY
    return m.MOTION_STAGE_REQUEST, m.MOTION_STAGE_REPLY


class StageStats:
    """What :func:`serve_stage` did."""

    def __init__(self):
        self.requests = 0  # requests received
        self.replies = 0  # replies sent
        self.superseded = 0  # requests not answered because a newer one was already queued
        self.errors = 0  # handler failures (no reply sent)
        self.heartbeats = 0

    def __repr__(self):
        return "StageStats(requests=%d, replies=%d, superseded=%d, errors=%d, heartbeats=%d)" % (
            self.requests, self.replies, self.superseded, self.errors, self.heartbeats)


def _fill(array, values, what, at_least):
    values = [float(v) for v in values]
    if len(values) > len(array) or len(values) < at_least:
        raise ValueError("%s: %d values, expected %s" % (
            what, len(values), at_least if at_least == len(array) else "%d..%d" % (at_least, len(array))))
    for i, v in enumerate(values):
        array[i] = v


def _reply(stage: int, req, result):
    """The StageReply for ``req`` from what the handler returned."""
    if isinstance(result, m.StageReply):
        reply = m.StageReply.from_buffer_copy(result)
    else:
        reply = m.StageReply()
        if result is None:
            raise ValueError("the handler returned None (return the reply fields)")
        if not isinstance(result, dict):
            # Shorthands: τ for a motion controller, (thrust, azimuth) for an allocator.
            if stage == m.external_stage.MOTION_CONTROLLER:
                result = {"tau": result}
            else:
                thrust, azimuth = result
                result = {"thrust_n": thrust, "azimuth_rad": azimuth}
        for key, values in result.items():
            if key == "tau":
                _fill(reply.tau, values, "tau", 3)
            elif key in ("thrust_n", "azimuth_rad"):
                _fill(getattr(reply, key), values, key, req.thruster_count)
            else:
                raise ValueError("unknown reply field %r (tau, thrust_n, azimuth_rad)" % key)
    reply.cycle = req.cycle
    reply.stage = req.stage
    reply.thruster_count = req.thruster_count
    reply.header.vessel_time_s = req.header.vessel_time_s
    # The chain's latency is measured from the state the request answered.
    reply.header.source_time_ns = req.header.source_time_ns
    return reply


def serve_stage(
    stage,
    handler: Callable,
    prefix: Optional[str] = None,
    heartbeat_s: float = 0.25,
    node_name: Optional[str] = None,
    stop: Optional[threading.Event] = None,
) -> StageStats:
    """Serves ``stage`` until SIGINT/SIGTERM (or ``stop`` is set); returns what it did.

    ``stage``: ``holdfast.messages.external_stage.MOTION_CONTROLLER`` / ``.ALLOCATOR`` (or
    ``"motion_controller"`` / ``"allocator"``). ``prefix``: the run (default
    ``HOLDFAST_IPC_PREFIX``, else ``holdfast_``).

    ``handler(request)`` gets each ``StageRequest`` and returns the reply fields: a dict with
    ``tau`` (motion controller: 3 values) or ``thrust_n`` and ``azimuth_rad`` (allocator: at
    least ``thruster_count`` values each), or a ``StageReply``; a motion controller may return
    τ itself, an allocator ``(thrust_n, azimuth_rad)``. Sequences may be lists, tuples or
    numpy arrays. The reply carries the request's cycle, stage and thruster count. If the
    handler raises, the traceback goes to stderr and that cycle gets no reply (the controller
    falls back to its built-in stage, as it does for a late reply).

    A heartbeat (a reply with cycle 0) goes out at start and every ``heartbeat_s`` while no
    request is answered. The wait for requests is event-driven (the request topic's
    ``/ready`` event). When several requests are queued only the newest is answered: the
    older ones' cycles are over.
    """
    stage = _stage_id(stage)
    if heartbeat_s <= 0:
        raise ValueError("heartbeat_s must be positive")
    request_topic, reply_topic = stage_topics(stage)
    node = ipc.create_node(node_name or "holdfast-py-stage-%d" % stage, prefix)
    # Subscribe before the first heartbeat: a controller that hears it may send at once.
    requests = ipc.Subscriber(node, request_topic)
    replies = ipc.Publisher(node, reply_topic)
    stop = stop or threading.Event()
    stats = StageStats()

    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, lambda *_: stop.set())

    def heartbeat():
        beat = m.StageReply()
        beat.stage = stage
        replies.publish(beat)
        stats.heartbeats += 1

    try:
        heartbeat()
        last_sent = time.monotonic()
        while not stop.is_set():
            due = last_sent + heartbeat_s
            # The wait also wakes for a signal; the handler then sets `stop`.
            requests.wait(max(0.0, min(due - time.monotonic(), heartbeat_s)))
            if stop.is_set():
                break
            queued = [r for r in requests.drain() if r.stage == stage]
            stats.requests += len(queued)
            if queued:
                stats.superseded += len(queued) - 1
                req = queued[-1]
                try:
                    reply = _reply(stage, req, handler(req))
                except Exception:
                    stats.errors += 1
                    print("holdfast stage: the handler failed at cycle %d (no reply sent):" % req.cycle,
                          file=sys.stderr)
                    traceback.print_exc(file=sys.stderr)
                    sys.stderr.flush()
                else:
                    replies.publish(reply)
                    stats.replies += 1
                    last_sent = time.monotonic()
            if time.monotonic() >= last_sent + heartbeat_s:
                heartbeat()
                last_sent = time.monotonic()
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        replies.close()
        requests.close()
        del node
    return stats


def rotation_transpose(psi: float, v):
    """Rᵀ(ψ)·v for a planar [x, y, ψ] vector: {n} → {b}."""
    c, s = math.cos(psi), math.sin(psi)
    return [c * v[0] + s * v[1], -s * v[0] + c * v[1], v[2]]


def wrap_to_pi(angle: float) -> float:
    """``angle`` wrapped into (−π, π] (as ``shared_types::frames::wrap_to_pi``)."""
    if not math.isfinite(angle):
        return angle
    a = math.fmod(angle, 2.0 * math.pi)
    if a <= -math.pi:
        a += 2.0 * math.pi
    elif a > math.pi:
        a -= 2.0 * math.pi
    return a
