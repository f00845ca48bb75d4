"""A running set from a script or a Jupyter notebook: read its state, give it a setpoint.

    from holdfast.live import StateReader, send_setpoint
    r = StateReader(prefix="holdfast_")          # the run's --ipc-prefix
    s = r.wait_state(2.0)                        # newest VesselState (or None)
    print(s.eta[0], s.eta[1], s.eta[5])
    send_setpoint(10.0, 0.0, 90.0, prefix="holdfast_")   # like `holdfast setpoint 10 0 90`
"""

from __future__ import annotations

import math
import time
from typing import Optional

from . import ipc
from . import messages as m
from .stage import wrap_to_pi

__all__ = ["StateReader", "send_setpoint", "SetpointRefused"]


class StateReader:
    """Keeps the newest ``VesselState``, ``ControllerTelemetry`` and ``StateEstimate`` of a run.

    Each call takes what arrived since the last one; between messages the last one seen stays
    (``None`` before the first). Nothing runs in the background.
    """

    def __init__(self, prefix: Optional[str] = None, node=None):
        self._node = node or ipc.create_node(prefix=prefix)
        self._states = ipc.Subscriber(self._node, m.VESSEL_STATE)
        self._telemetry = ipc.Subscriber(self._node, m.CONTROLLER_TELEMETRY)
        self._estimates = ipc.Subscriber(self._node, m.STATE_ESTIMATE)
        self._last = {}

    def _newest(self, key, sub):
        msg = sub.latest()
        if msg is not None:
            self._last[key] = msg
        return self._last.get(key)

    def state(self):
        """The newest ``VesselState`` (None before the first)."""
        return self._newest("state", self._states)

    def telemetry(self):
        """The newest ``ControllerTelemetry`` (None before the first)."""
        return self._newest("telemetry", self._telemetry)

    def estimate(self):
        """The newest ``StateEstimate`` (None before the first)."""
        return self._newest("estimate", self._estimates)

    def _wait(self, key, sub, timeout_s):
        end = time.monotonic() + timeout_s
        before = self._last.get(key)
        while True:
            msg = self._newest(key, sub)
            if msg is not None and msg is not before:
                return msg
            left = end - time.monotonic()
            if left <= 0:
                return msg
            sub.wait(min(left, 0.1))

    def wait_state(self, timeout_s: float = 1.0):
        """A new ``VesselState`` within ``timeout_s`` (else the last one seen, or None)."""
        return self._wait("state", self._states, timeout_s)

    def wait_telemetry(self, timeout_s: float = 1.0):
        """New ``ControllerTelemetry`` within ``timeout_s`` (else the last seen, or None)."""
        return self._wait("telemetry", self._telemetry, timeout_s)

    def pose(self):
        """(x m, y m, heading °) of the newest state, or None."""
        s = self.state()
        if s is None:
            return None
        return s.eta[0], s.eta[1], math.degrees(s.eta[5])


class SetpointRefused(RuntimeError):
    """The controller refused the setpoint (``holdfast.messages.setpoint_refusal`` code in ``code``)."""

    def __init__(self, code):
        self.code = code
        text = m.setpoint_refusal.TEXT.get(code, "refusal code %d" % code)
        super().__init__("the controller refused the setpoint: " + text)


def send_setpoint(
    x_m: float,
    y_m: float,
    psi_deg: float,
    prefix: Optional[str] = None,
    standby: bool = False,
    timeout_s: float = 3.0,
    node=None,
) -> int:
    """Gives the controller a setpoint ({n}, full scale: north m, east m, heading degrees), as
    ``holdfast setpoint`` does: publishes it (again every 250 ms) until the controller's
    telemetry shows it in force, and returns that controller cycle.

    Raises ``SetpointRefused`` when the controller refuses it, ``TimeoutError`` when no
    controller takes it within ``timeout_s`` (is the set running on this prefix?).
    """
    psi_rad = math.radians(psi_deg)
    if not all(math.isfinite(v) for v in (x_m, y_m, psi_rad)):
        raise ValueError("setpoint values must be finite, got x %r, y %r, psi %r" % (x_m, y_m, psi_deg))
    mode = m.setpoint_mode.STANDBY if standby else m.setpoint_mode.POSITION_HOLD
    node = node or ipc.create_node(prefix=prefix)
    publisher = ipc.Publisher(node, m.SETPOINT)
    telemetry = ipc.Subscriber(node, m.CONTROLLER_TELEMETRY)
    sp = m.Setpoint()
    sp.x_m, sp.y_m, sp.psi_rad, sp.mode = x_m, y_m, psi_rad, mode
    psi = wrap_to_pi(psi_rad)
    end = time.monotonic() + timeout_s
    next_send = time.monotonic()
    refused_before = None
    try:
        while time.monotonic() < end:
            if refused_before is None:
                # Know how many were refused before this one, to tell a refusal of ours.
                t = telemetry.latest()
                if t is None:
                    telemetry.wait(0.005)
                    continue
                refused_before = t.rejected_setpoints
            if time.monotonic() >= next_send:
                publisher.publish(sp)
                next_send = time.monotonic() + 0.25
            t = telemetry.latest()
            if t is not None:
                if t.rejected_setpoints > refused_before:
                    raise SetpointRefused(t.last_setpoint_refusal)
                same = (
                    abs(t.setpoint[0] - x_m) < 1e-9
                    and abs(t.setpoint[1] - y_m) < 1e-9
                    and abs(t.setpoint[2] - psi) < 1e-9
                )
                if same and t.mode == mode:
                    return t.cycle
            time.sleep(0.005)
    finally:
        publisher.close()
        telemetry.close()
    raise TimeoutError(
        "the controller did not take the setpoint within %.1f s: is the set running (same prefix)?" % timeout_s)
