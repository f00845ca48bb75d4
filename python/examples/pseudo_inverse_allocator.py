#!/usr/bin/env python3
"""A weighted pseudo-inverse thrust allocator served to Holdfast from Python (an external
allocator stage). Plain Python, no numpy needed.

Each thruster that may turn this step contributes two columns to B (its x and y thrust, the
"extended thrust"), one that may not a single column along its azimuth in force, so τ = B f is
linear. With W⁻¹ = diag(u_max²) (a strong thruster takes a larger share):

    f = W⁻¹Bᵀ(BW⁻¹Bᵀ)⁻¹ τ

Then each azimuth turns towards its thrust vector by at most this step's bounds and gives the
vector's component along the new azimuth; every thrust stays within this step's bounds
(``thrust_n[i] + thrust_step_min_n[i] .. + thrust_step_max_n[i]``: rating, astern limit, rate,
deselection are already in them). Deselected thrusters get no column and are driven to zero.

    python3 python/examples/pseudo_inverse_allocator.py --prefix holdfast_
    holdfast param set algorithm.allocator external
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
from holdfast.stage import serve_stage, wrap_to_pi

# A step range narrower than this (rad) means the azimuth cannot turn this step.
FIXED_SPAN_RAD = 1e-9


def inverse3(a):
    """Inverse of a 3×3 matrix (rows), or None when singular."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    c00 = a11 * a22 - a12 * a21
    c01 = a12 * a20 - a10 * a22
    c02 = a10 * a21 - a11 * a20
    det = a00 * c00 + a01 * c01 + a02 * c02
    scale = max(abs(v) for row in a for v in row) or 1.0
    if abs(det) <= 1e-12 * scale ** 3:
        return None
    inv = [
        [c00, a02 * a21 - a01 * a22, a01 * a12 - a02 * a11],
        [c01, a00 * a22 - a02 * a20, a02 * a10 - a00 * a12],
        [c02, a01 * a20 - a00 * a21, a00 * a11 - a01 * a10],
    ]
    return [[v / det for v in row] for row in inv]


def clamp(v, lo, hi):
    return max(lo, min(hi, v))


def allocate(req):
    """(thrust_n, azimuth_rad) for ``req`` (a StageRequest of the allocator)."""
    n = req.thruster_count
    tau = list(req.demand)
    columns, weights, owner = [], [], []
    for i in range(n):
        u_max = req.max_thrust_n[i]
        if req.deselected & (1 << i) or u_max <= 0.0:
            owner.append(None)
            continue
        x, y, a0 = req.thruster_x_m[i], req.thruster_y_m[i], req.azimuth_rad[i]
        turns = req.azimuth_step_max_rad[i] - req.azimuth_step_min_rad[i] > FIXED_SPAN_RAD
        owner.append((len(columns), turns))
        w = u_max * u_max
        if turns:
            columns += [[1.0, 0.0, -y], [0.0, 1.0, x]]
            weights += [w, w]
        else:
            c, s = math.cos(a0), math.sin(a0)
            columns.append([c, s, x * s - y * c])
            weights.append(w)
    bwb = [[sum(w * col[r] * col[k] for col, w in zip(columns, weights)) for k in range(3)] for r in range(3)]
    inv = inverse3(bwb)
    if inv is None:
        f = [0.0] * len(columns)  # not enough thrusters left to give τ: ask for none
    else:
        lam = [sum(inv[r][k] * tau[k] for k in range(3)) for r in range(3)]
        f = [w * sum(col[k] * lam[k] for k in range(3)) for col, w in zip(columns, weights)]
    thrust, azimuth = [], []
    for i in range(n):
        u0, a0 = req.thrust_n[i], req.azimuth_rad[i]
        a = a0
        if owner[i] is None:
            wanted = 0.0
        else:
            j, turns = owner[i]
            if turns:
                fx, fy = f[j], f[j + 1]
                if math.hypot(fx, fy) > 0.0:
                    step = wrap_to_pi(math.atan2(fy, fx) - a0)
                    # Turning is never wrapped back: the step relative to the command in force is
                    # what the bounds (and the controller) check.
                    a = a0 + clamp(step, req.azimuth_step_min_rad[i], req.azimuth_step_max_rad[i])
                wanted = fx * math.cos(a) + fy * math.sin(a)
            else:
                wanted = f[j]
        thrust.append(u0 + clamp(wanted - u0, req.thrust_step_min_n[i], req.thrust_step_max_n[i]))
        azimuth.append(a)
    return thrust, azimuth


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--prefix", help="the run's iceoryx2 prefix (default: HOLDFAST_IPC_PREFIX, else holdfast_)")
    p.add_argument("--heartbeat", type=float, default=0.25, help="heartbeat period while idle (s)")
    a = p.parse_args(argv)
    print("pseudo_inverse_allocator: serving the allocator", file=sys.stderr, flush=True)
    stats = serve_stage(
        m.external_stage.ALLOCATOR,
        lambda req: dict(zip(("thrust_n", "azimuth_rad"), allocate(req))),
        prefix=a.prefix,
        heartbeat_s=a.heartbeat,
    )
    print("pseudo_inverse_allocator: stopped, %r" % stats, file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
