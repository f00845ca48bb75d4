#!/usr/bin/env python3
"""A PD motion controller served to Holdfast from Python (an external motion-controller stage).

    τ = −Kp Rᵀ(ψ)(η − η_d) − Kd (ν − ν_d) − Rᵀ(ψ) b̂        (X N, Y N, N N·m in {b})

η, ν, b̂ are the estimate (η̂, ν̂, b̂) when the request holds one (``estimate_valid``); without
an estimator η is the pose to regulate, ν its finite difference over the step, and there is
no bias feed-forward. η_d is the reference filter's position, ν_d = Rᵀ(ψ)·η̇_d its velocity in
{b}; the heading error goes the short way. The pose error is taken in {b} (Rᵀ(ψ)(η − η_d)),
where the inertia M = diag(M_RB + A(0)) of the request and so the gains are defined: per DOF
Kp = M ω², Kd = 2 ζ ω M (ω = 0.06 rad/s, ζ = 0.9 unless given).

Run it on the set's prefix, then select it:

    python3 python/examples/pd_controller.py --prefix holdfast_
    holdfast param set algorithm.motion_controller external
"""

import argparse
import math
import os
import sys

try:
    import holdfast  # noqa: F401  (installed: pip install ./python)
except ImportError:  # run from a checkout
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from holdfast import messages as m
from holdfast.stage import rotation_transpose, serve_stage, wrap_to_pi


class PdController:
    """The law; ``__call__(request) -> τ``. Gains given per DOF replace the inertia-based ones."""

    def __init__(self, omega=0.06, zeta=0.9, kp=None, kd=None):
        self.omega, self.zeta, self.kp, self.kd = omega, zeta, kp, kd
        self.previous_pose = None
        self.previous_cycle = None

    def gains(self, inertia):
        kp = self.kp or [mi * self.omega ** 2 for mi in inertia]
        kd = self.kd or [2.0 * self.zeta * self.omega * mi for mi in inertia]
        return kp, kd

    def __call__(self, req):
        pose = list(req.pose)
        if req.estimate_valid:
            eta, nu, bias = list(req.eta_hat), list(req.nu_hat), list(req.bias_hat)
        else:
            # The finite difference only across consecutive cycles: a new run (a campaign's
            # next, a restarted controller) or a gap starts again from rest.
            consecutive = self.previous_cycle is not None and req.cycle == self.previous_cycle + 1
            last = self.previous_pose if consecutive else pose
            h = req.step_s if req.step_s > 0 else 1.0
            rate_n = [(pose[0] - last[0]) / h, (pose[1] - last[1]) / h, wrap_to_pi(pose[2] - last[2]) / h]
            eta, nu, bias = pose, rotation_transpose(pose[2], rate_n), None
        self.previous_pose, self.previous_cycle = pose, req.cycle
        psi = eta[2]
        error_n = [
            eta[0] - req.reference_position[0],
            eta[1] - req.reference_position[1],
            wrap_to_pi(eta[2] - req.reference_position[2]),
        ]
        error_b = rotation_transpose(psi, error_n)
        nu_d = rotation_transpose(psi, list(req.reference_velocity))
        kp, kd = self.gains(req.inertia)
        tau = [-kp[k] * error_b[k] - kd[k] * (nu[k] - nu_d[k]) for k in range(3)]
        if bias is not None:
            bias_b = rotation_transpose(psi, bias)
            tau = [tau[k] - bias_b[k] for k in range(3)]
        return tau


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--prefix", help="the run's iceoryx2 prefix (default: HOLDFAST_IPC_PREFIX, else holdfast_)")
    p.add_argument("--omega", type=float, default=0.06, help="bandwidth ω (rad/s) of the default gains")
    p.add_argument("--zeta", type=float, default=0.9, help="relative damping ζ of the default gains")
    p.add_argument("--kp", type=float, nargs=3, metavar=("X", "Y", "N"), help="Kp per DOF (N/m, N/m, N·m/rad)")
    p.add_argument("--kd", type=float, nargs=3, metavar=("X", "Y", "N"), help="Kd per DOF (N·s/m, N·s/m, N·m·s/rad)")
    p.add_argument("--heartbeat", type=float, default=0.25, help="heartbeat period while idle (s)")
    a = p.parse_args(argv)
    law = PdController(a.omega, a.zeta, a.kp, a.kd)
    print("pd_controller: serving the motion controller (ω %.3g rad/s, ζ %.3g)" % (a.omega, a.zeta),
          file=sys.stderr, flush=True)
    stats = serve_stage(m.external_stage.MOTION_CONTROLLER, law, prefix=a.prefix, heartbeat_s=a.heartbeat)
    print("pd_controller: stopped, %r" % stats, file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
