#!/usr/bin/env python3
"""Hydrodynamic databases of the bundled vessels, solved with Capytaine (BEM).

One generator for every bundled hull (`--vessel`); each hull is a row of HULLS below:
- `tanker`: the seed shuttle tanker (Lpp 134.6 m, B 22.8 m, T 8.655 m, 21 402 t) into
  data/hydro/shuttle_tanker;
- `psv`: a platform supply vessel (Lpp 85 m, B 19 m, T 6 m) into data/hydro/supply_vessel.

Each hull is a parallel midbody with a bilge radius, a raked bow whose waterline closes to a
narrow stem and a transom stern with rising buttocks; the ends' fullness is fitted so the
displaced volume matches the hull's displacement. Sections are meshed by arc length. KG is set
from the hull's own KM for the hull's GM_T. It meshes the hull with an interior lid (removes
irregular frequencies), solves radiation and diffraction on a frequency and heading grid plus
the omega = 0 and omega = inf limits, computes hydrostatics and far-field mean drift, and writes
WAMIT numeric files (.1 .3 .hst .8), a metadata file (TOML, with the DNV-ST-0111 Level 1 hull
particulars of the vessel file's [hull]) and a few dimensional values picked straight from the
dataset for the reader's tests (check_values.json).

    python3 -m venv .venv-hydro && .venv-hydro/bin/pip install -r scripts/hydro/requirements.txt
    .venv-hydro/bin/python scripts/hydro/generate_hydro_db.py --vessel tanker  # ~9 min on 2 cores
    .venv-hydro/bin/python scripts/hydro/generate_hydro_db.py --vessel psv     # ~5-7 min
    .venv-hydro/bin/python scripts/hydro/generate_hydro_db.py --vessel psv --quick  # coarse, into /tmp
    .venv-hydro/bin/python scripts/hydro/generate_hydro_db.py --vessel psv --particulars  # no solve

Conventions of the files written (see data/hydro/*/metadata.toml):
- reference point: the centre of gravity projected on the calm waterline (x = 0 is midships
  between the perpendiculars, where the CoG is put); the files are written in Capytaine's
  right-handed frame x forward, y port, z up, as WAMIT expects;
- wave direction beta: propagation direction measured from +x (0 = following seas,
  180 = head seas), degrees;
- complex amplitudes in WAMIT's e^{+i omega t} convention (Capytaine writes the conjugate of
  its own e^{-i omega t} values).
"""
import argparse
import json
import math
import pathlib
import time
from types import SimpleNamespace

import numpy as np
import xarray as xr
import capytaine as cpt

RHO = 1025.0
G = 9.81

# The hulls. x is measured from midships (forward +), in metres; fractions as stated.
HULLS = {
    "tanker": SimpleNamespace(
        title="shuttle tanker",
        out="data/hydro/shuttle_tanker", stem="tanker",
        lpp=134.6, beam=22.8, draught=8.655,
        displacement_kg=21.402e6,          # the seed paper's (Hu et al.): Cb 0.786
        # Not in the paper: KG chosen so that GM_T = 2.5 m, typical of a loaded shuttle tanker:
        # the script computes KM of the hull from its hydrostatics and sets KG = KM - GM_T.
        gm_t=2.5,
        radii_fractions=(0.35, 0.25, 0.25),   # of B, Lpp, Lpp
        parallel_aft=-30.0, parallel_fwd=36.0,   # midbody 66 m, 49 % of Lpp
        bilge_radius=2.2,
        stem_half_breadth=0.03,       # waterline half-breadth at the FP, fraction of B/2
        transom_half_breadth=0.62,    # ... at the AP (transom)
        transom_depth=0.18,           # immersed transom depth, fraction of T
        forefoot_depth=0.55,          # draught at the stem (the bow's rake), fraction of T
        waterline_exponent=2.0,       # waterline half-breadth 1 - t^e towards the ends: Cwp 0.89
        # The roll natural frequency the viscous roll damping of the drift RAO is set at (the
        # bundled data were solved with this value; None: found from the data).
        roll_omega=0.56,
        # Interior lid (irregular frequencies) at z (m, up); None: Capytaine's lowest position
        # for omega_max, here -1.44 m, above the 1.56 m immersed transom.
        lid_z=None,
        mesh=(90, 16), quick_mesh=(30, 8),
    ),
    # A platform supply vessel of the common 80-90 m DP2 class: full midbody, a wide flat
    # transom (deck cargo aft), a raked bow without bulb. Main dimensions and Cb 0.70 are
    # typical of the class, not of one ship.
    "psv": SimpleNamespace(
        title="platform supply vessel",
        out="data/hydro/supply_vessel", stem="psv",
        lpp=85.0, beam=19.0, draught=6.0,
        displacement_kg=6.95e6,       # Cb 0.70
        gm_t=2.0,                     # a loaded PSV: 1.5-2.5 m
        radii_fractions=(0.35, 0.25, 0.25),
        parallel_aft=-14.0, parallel_fwd=10.0,   # midbody 24 m, 28 % of Lpp
        bilge_radius=1.2,
        stem_half_breadth=0.03,
        transom_half_breadth=0.88,    # the transom nearly full beam, as on a PSV's open deck
        transom_depth=0.12,
        forefoot_depth=0.45,
        waterline_exponent=2.0,
        roll_omega=None,
        # Above the 0.72 m immersed transom, so the lid closes the interior all the way aft:
        # Capytaine's lowest position (-1.45 m) lies below the transom and left an irregular
        # frequency at 2.35 rad/s (heave damping < 0); at -0.3 m B(omega) is smooth to 2.5 rad/s.
        lid_z=-0.3,
        # Coarser than the tanker (panel length 1.5 m, ~ lambda/6 at 2.5 rad/s) so the solve
        # takes a few minutes on 2 cores.
        mesh=(56, 14), quick_mesh=(24, 8),
    ),
}


def ends(h, x):
    """(t, end) where t in [0, 1] runs from the midbody to the perpendicular at x."""
    if x > h.parallel_fwd:
        return (x - h.parallel_fwd) / (h.lpp / 2 - h.parallel_fwd), "bow"
    if x < h.parallel_aft:
        return (h.parallel_aft - x) / (h.parallel_aft + h.lpp / 2), "stern"
    return 0.0, "mid"


def section_parameters(h, x, fullness):
    """Half-breadth b, depth d and the section exponent q at x. `fullness` (fitted to the
    displacement) sets how fast the sections turn from U (q ≈ 10) to V (q ≈ 2) towards the
    ends: smaller is fuller."""
    t, end = ends(h, x)
    if end == "mid":
        return 0.5 * h.beam, h.draught, None
    if end == "bow":
        # Waterline: full, closing to the stem; sections become V-shaped; forefoot cut back.
        b = h.stem_half_breadth + (1 - h.stem_half_breadth) * (1 - t ** h.waterline_exponent)
        d = h.draught * (1 - (1 - h.forefoot_depth) * t ** 3)
        q = 2.0 + 8.0 * (1 - t) ** fullness
    else:
        # Stern: waterline stays wide to the transom; buttocks rise (keel lifts) towards it.
        b = h.transom_half_breadth + (1 - h.transom_half_breadth) * (1 - t ** h.waterline_exponent)
        d = h.draught * (1 - (1 - h.transom_depth) * t ** 1.6)
        q = 1.6 + 8.4 * (1 - t) ** fullness
    return 0.5 * h.beam * b, d, q


def section_curve(h, x, fullness, n=400):
    """Dense half-section from the keel centreline (y=0, z=-d) to the waterline (y=b, z=0)."""
    b, d, q = section_parameters(h, x, fullness)
    pts = []
    if q is None:
        # Rectangle with a bilge radius r: bottom, quarter circle, side.
        r = h.bilge_radius
        for y in np.linspace(0.0, b - r, n // 3, endpoint=False):
            pts.append((y, -d))
        for th in np.linspace(-math.pi / 2, 0.0, n // 3, endpoint=False):
            pts.append((b - r + r * math.cos(th), -d + r + r * math.sin(th)))
        for z in np.linspace(-d + r, 0.0, n // 3):
            pts.append((b, z))
        return pts
    for j in range(n + 1):
        th = (math.pi / 2) * (1.0 - j / n)
        c, s_ = math.cos(th), math.sin(th)
        y = b * (c ** (2.0 / q) if c > 0 else 0.0)
        z = -d * (s_ ** (2.0 / q) if s_ > 0 else 0.0)
        pts.append((y, z))
    return pts


def resample_by_arc_length(pts, ns):
    """ns + 1 points equally spaced along the curve (so no panel is much larger than another)."""
    p = np.array(pts)
    seg = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    s_ = np.concatenate([[0.0], np.cumsum(seg)])
    targets = np.linspace(0.0, s_[-1], ns + 1)
    return [(float(np.interp(t, s_, p[:, 0])), float(np.interp(t, s_, p[:, 1]))) for t in targets]


def half_hull(h, fullness, nx, ns):
    """Vertices and quad faces of the y >= 0 half of the hull, with the end faces (stem and
    transom). Sections every Lpp / nx, each resampled by arc length."""
    xs = np.linspace(-h.lpp / 2, h.lpp / 2, nx + 1)
    verts, faces = [], []
    grid = []
    for x in xs:
        row = []
        for (y, z) in resample_by_arc_length(section_curve(h, x, fullness), ns):
            row.append(len(verts))
            verts.append((x, y, z))
        grid.append(row)
    for i in range(nx):
        for j in range(ns):
            faces.append([grid[i][j], grid[i][j + 1], grid[i + 1][j + 1], grid[i + 1][j]])
    for end, row in ((0, grid[0]), (nx, grid[nx])):
        x = xs[end]
        centre = []
        for j in range(ns + 1):
            z = verts[row[j]][2]
            centre.append(len(verts))
            verts.append((x, 0.0, z))
        for j in range(ns):
            quad = [centre[j], row[j], row[j + 1], centre[j + 1]]
            faces.append(quad if end == nx else quad[::-1])
    return np.array(verts), np.array(faces)


def section_area(h, x, fullness):
    pts = section_curve(h, x, fullness)
    area = 0.0
    for (y0, z0), (y1, z1) in zip(pts[:-1], pts[1:]):
        area += 0.5 * (y0 + y1) * (z1 - z0)
    return 2.0 * area


def volume(h, fullness, nx=400):
    xs = np.linspace(-h.lpp / 2, h.lpp / 2, nx + 1)
    return np.trapezoid([section_area(h, x, fullness) for x in xs], xs)


def waterplane_coefficient(h, fullness, nx=2000):
    xs = np.linspace(-h.lpp / 2, h.lpp / 2, nx + 1)
    return np.trapezoid([2 * section_parameters(h, x, fullness)[0] for x in xs], xs) / (h.lpp * h.beam)


def fit_fullness(h):
    """The end fullness whose displaced volume is the hull's displacement."""
    target = h.displacement_kg / RHO
    lo, hi = 0.05, 6.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if volume(h, mid) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def level1_particulars(h, fullness, nx=4000):
    """The DNV-ST-0111 Level 1 hull particulars of the vessel file's [hull], from the hull
    form: the profile under water (area, centroid), the waterplane aft of Lpp/2, and the bow
    angle atan((B/4) / (x_stem - x_B/4)). No bulb: the submerged length is Lpp."""
    xs = np.linspace(-h.lpp / 2, h.lpp / 2, nx + 1)
    depth = np.array([section_parameters(h, x, fullness)[1] for x in xs])
    half_b = np.array([section_parameters(h, x, fullness)[0] for x in xs])
    lateral = np.trapezoid(depth, xs)
    centroid = np.trapezoid(depth * xs, xs) / lateral
    aft = xs <= 0.0
    aft_wp = np.trapezoid(2 * half_b[aft], xs[aft])
    bow = xs >= h.parallel_fwd
    # Half-breadth falls monotonically along the bow: interpolate where it is B/4.
    x_quarter = float(np.interp(h.beam / 4, half_b[bow][::-1], xs[bow][::-1]))
    bow_angle = math.degrees(math.atan((h.beam / 4) / (h.lpp / 2 - x_quarter)))
    return {
        "submerged_length_m": h.lpp,
        "submerged_length_centre_x_m": 0.0,
        "lateral_underwater_area_m2": float(lateral),
        "lateral_underwater_centroid_x_m": float(centroid),
        "aft_waterplane_area_m2": float(aft_wp),
        "bow_angle_deg": bow_angle,
    }


DOF_NUMBER = {"Surge": 1, "Sway": 2, "Heave": 3, "Roll": 4, "Pitch": 5, "Yaw": 6}


def length_exponent(i, j):
    """k of rho L^k: 3 translation-translation, 4 mixed, 5 rotation-rotation."""
    return 3 + (i > 3) + (j > 3)


def write_wamit_1(ds, ds_lim, dofs, path, rho):
    """Added mass and damping, WAMIT .1: PER I J A/(rho L^k) [B/(omega rho L^k)], L = 1.
    I is the influenced (force) mode, J the radiating (motion) mode; PER = -1 is omega = 0 and
    PER = 0 is omega = infinity (added mass only)."""
    with open(path, "w") as f:
        for w_, per in ((0.0, -1.0), (np.inf, 0.0)):
            for di in dofs:
                for dj in dofs:
                    a = float(ds_lim["added_mass"].sel(omega=w_, influenced_dof=di, radiating_dof=dj))
                    f.write(f"{per:14.6e} {DOF_NUMBER[di]:5d} {DOF_NUMBER[dj]:5d} {a / rho:14.6e}\n")
        for w_ in sorted(ds.coords["omega"].values, reverse=True):
            per = 2 * math.pi / w_
            for di in dofs:
                for dj in dofs:
                    i, j = DOF_NUMBER[di], DOF_NUMBER[dj]
                    a = float(ds["added_mass"].sel(omega=w_, influenced_dof=di, radiating_dof=dj))
                    b = float(ds["radiation_damping"].sel(omega=w_, influenced_dof=di, radiating_dof=dj))
                    k = length_exponent(i, j)
                    f.write(f"{per:14.6e} {i:5d} {j:5d} {a / rho:14.6e} {b / (w_ * rho):14.6e}\n")


def write_wamit_8(drift, path, rho, g):
    """Unidirectional mean drift (BETA1 = BETA2) of surge, sway and yaw, WAMIT .8 format."""
    k_exp = {"Surge": 1, "Sway": 1, "Yaw": 2}
    index = {"Surge": 1, "Sway": 2, "Yaw": 6}
    with open(path, "w") as f:
        omegas = drift.coords["omega"].values
        for w_ in sorted(omegas, reverse=True):  # increasing period
            if w_ == 0 or not np.isfinite(w_):
                continue
            per = 2 * math.pi / w_
            for beta in drift.coords["wave_direction_k"].values:
                for dof, var in (("Surge", "drift_force_surge"), ("Sway", "drift_force_sway"), ("Yaw", "drift_force_yaw")):
                    v = complex(drift[var].sel(omega=w_, wave_direction_k=beta, wave_direction_l=beta).values)
                    # Mean drift is real; keep the real part (the imaginary part is round-off).
                    val = v.real / (rho * g * 1.0 ** k_exp[dof])
                    mod, pha = abs(val), (0.0 if val >= 0 else 180.0)
                    f.write(f"{per:14.6e} {math.degrees(beta):10.4f} {math.degrees(beta):10.4f} {index[dof]:3d} "
                            f"{mod:14.6e} {pha:10.4f} {val:14.6e} {0.0:14.6e}\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--vessel", choices=sorted(HULLS), required=True, help="which bundled hull")
    ap.add_argument("--quick", action="store_true", help="coarse mesh, few frequencies, into /tmp")
    ap.add_argument("--particulars", action="store_true",
                    help="print the hull's coefficients and Level 1 particulars, solve nothing")
    ap.add_argument("--out", default=None)
    ap.add_argument("--jobs", type=int, default=2, help="parallel BEM solves (joblib)")
    args = ap.parse_args()
    h = HULLS[args.vessel]
    LPP, BEAM, DRAUGHT = h.lpp, h.beam, h.draught
    t0 = time.time()

    fullness = fit_fullness(h)
    cb = h.displacement_kg / RHO / (LPP * BEAM * DRAUGHT)
    cwp = waterplane_coefficient(h, fullness)
    level1 = level1_particulars(h, fullness)
    print(f"end fullness {fullness:.3f}: Cb {cb:.3f}, Cwp {cwp:.3f}", flush=True)
    print("Level 1 particulars:", json.dumps(level1), flush=True)
    nx, ns = h.quick_mesh if args.quick else h.mesh
    verts, faces = half_hull(h, fullness, nx, ns)
    half = cpt.Mesh(vertices=verts, faces=faces, name=f"{h.stem}_half")
    mesh = cpt.ReflectionSymmetricMesh(half, plane="xOz", name=h.stem)
    omega_max = 2.5
    lid_z = mesh.lowest_lid_position(omega_max=omega_max) if h.lid_z is None else h.lid_z
    lid = mesh.generate_lid(z=lid_z)
    # KM from the hull's hydrostatics (any trial centre of mass gives the same KB and BM).
    trial = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                             center_of_mass=(0.0, 0.0, -DRAUGHT / 2), name="trial")
    th = trial.compute_hydrostatics(rho=RHO, g=G)
    kb = DRAUGHT + float(th["center_of_buoyancy"][2])
    lcb = float(th["center_of_buoyancy"][0])
    bm_t = float(th["transversal_metacentric_radius"])
    wetted = float(th["wet_surface_area"])
    kg = kb + bm_t - h.gm_t
    print(f"KB {kb:.3f} m, BM_T {bm_t:.3f} m, KM {kb + bm_t:.3f} m -> KG {kg:.3f} m for GM_T {h.gm_t} m; "
          f"LCB {lcb:.3f} m; wetted surface {wetted:.1f} m2; "
          f"{mesh.nb_faces} hull panels, {lid.nb_faces} lid panels", flush=True)
    if args.particulars:
        return
    out = pathlib.Path(args.out or (f"/tmp/hydro_quick_{args.vessel}" if args.quick else
                                    pathlib.Path(__file__).resolve().parents[2] / h.out))
    out.mkdir(parents=True, exist_ok=True)
    R44, R55, R66 = h.radii_fractions[0] * BEAM, h.radii_fractions[1] * LPP, h.radii_fractions[2] * LPP
    cog = (0.0, 0.0, kg - DRAUGHT)   # reference point on the waterline; z up in Capytaine
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            center_of_mass=cog, name=h.out.rsplit("/", 1)[-1])
    hydro = body.compute_hydrostatics(rho=RHO, g=G)
    mass = RHO * hydro["disp_volume"]
    body.mass = mass
    # Rigid-body inertia about the reference point (compute_hydrostatics overwrote it).
    zg = cog[2]
    ixx, iyy, izz = mass * R44 ** 2 + mass * zg ** 2, mass * R55 ** 2 + mass * zg ** 2, mass * R66 ** 2
    M = np.zeros((6, 6))
    M[0, 0] = M[1, 1] = M[2, 2] = mass
    M[0, 4] = M[4, 0] = mass * zg
    M[1, 3] = M[3, 1] = -mass * zg
    M[3, 3], M[4, 4], M[5, 5] = ixx, iyy, izz
    body.inertia_matrix = body.add_dofs_labels_to_matrix(M)
    body.hydrostatic_stiffness = body.add_dofs_labels_to_matrix(hydro["hydrostatic_stiffness"])

    if args.quick:
        omegas = np.concatenate([[0.0], np.linspace(0.2, 2.0, 4), [np.inf]])
        betas = np.radians(np.arange(0, 360, 90))
    else:
        omegas = np.concatenate([[0.0], np.linspace(0.05, 2.5, 50), [np.inf]])
        betas = np.radians(np.arange(0, 360, 15))
    # Far-field drift integrates over this angular grid: 1° (a 5° grid under-predicts short-wave
    # drift by a factor of 3; docs/hydrodynamics.md).
    # (Extended past both ends: Capytaine wants every wave direction inside the interval.)
    theta = np.linspace(-np.radians(6), 2 * np.pi + np.radians(6), 373 if not args.quick else 85)
    solver = cpt.BEMSolver()
    finite = omegas[np.isfinite(omegas) & (omegas > 0)]
    test_matrix = xr.Dataset(coords={"omega": finite, "wave_direction": betas,
                                     "radiating_dof": list(body.dofs), "water_depth": [np.inf], "rho": [RHO], "g": [G],
                                     "theta": theta})
    ds = solver.fill_dataset(test_matrix, body, n_jobs=args.jobs)
    limits = xr.Dataset(coords={"omega": [0.0, np.inf], "radiating_dof": list(body.dofs),
                                "water_depth": [np.inf], "rho": [RHO], "g": [G]})
    ds_lim = solver.fill_dataset(limits, body, n_jobs=1)
    solve_s = time.time() - t0
    print(f"solved in {solve_s:.0f} s", flush=True)

    # Viscous roll damping, 5 % of critical at the roll natural frequency, for the RAO used by
    # the far-field drift (the plant adds the same damping in the time domain).
    c44 = float(body.hydrostatic_stiffness.sel(influenced_dof="Roll", radiating_dof="Roll"))
    a44_of = lambda w_: float(ds["added_mass"].sel(radiating_dof="Roll", influenced_dof="Roll").interp(omega=w_))
    roll_omega = h.roll_omega
    if roll_omega is None:
        # omega_n = sqrt(C44 / (I44 + A44(omega_n))), by fixed-point iteration from A(inf).
        roll_omega = math.sqrt(c44 / M[3, 3])
        for _ in range(20):
            roll_omega = math.sqrt(c44 / (M[3, 3] + a44_of(roll_omega)))
    a44 = a44_of(roll_omega)
    b44_visc = 0.05 * 2 * math.sqrt(c44 * (M[3, 3] + a44))
    print(f"roll natural frequency {roll_omega:.4f} rad/s, viscous B44 {b44_visc:.4e}", flush=True)
    dissipation = body.add_dofs_labels_to_matrix(np.diag([0, 0, 0, b44_visc, 0, 0]))
    rao = cpt.post_pro.rao(ds, dissipation=dissipation)
    drift = cpt.post_pro.far_field_mean_drift_force(rao, ds)
    print("drift variables:", list(drift.data_vars) if hasattr(drift, "data_vars") else type(drift), flush=True)

    from capytaine.io import wamit
    write_wamit_1(ds, ds_lim, list(body.dofs), out / f"{h.stem}.1", RHO)
    exc = ds.copy()
    exc["forward_speed"] = 0.0
    wamit.export_wamit_3(exc, str(out / f"{h.stem}.3"))
    hst = xr.Dataset({"hydrostatic_stiffness": body.hydrostatic_stiffness}, coords={"rho": RHO, "g": G})
    hst = hst.assign(rho=RHO, g=G)
    wamit.export_wamit_hst(hst, str(out / f"{h.stem}.hst"))
    write_wamit_8(drift, out / f"{h.stem}.8", RHO, G)

    # Values for the reader's tests, straight from the dataset (dimensional, Capytaine's frame).
    def pick(var, **sel):
        return complex(var.sel(**sel).values)
    w_i = float(finite[len(finite) // 3])
    checks = {
        "omega": w_i,
        "A33": pick(ds["added_mass"], omega=w_i, influenced_dof="Heave", radiating_dof="Heave").real,
        "B22": pick(ds["radiation_damping"], omega=w_i, influenced_dof="Sway", radiating_dof="Sway").real,
        "A15": pick(ds["added_mass"], omega=w_i, influenced_dof="Surge", radiating_dof="Pitch").real,
        "A_inf_22": pick(ds_lim["added_mass"], omega=np.inf, influenced_dof="Sway", radiating_dof="Sway").real,
        "A_zero_22": pick(ds_lim["added_mass"], omega=0.0, influenced_dof="Sway", radiating_dof="Sway").real,
        "C33": float(body.hydrostatic_stiffness.sel(influenced_dof="Heave", radiating_dof="Heave")),
        "C44": c44,
        "C55": float(body.hydrostatic_stiffness.sel(influenced_dof="Pitch", radiating_dof="Pitch")),
        "beta_deg": 90.0 if not args.quick else 90.0,
        "X3_re_im_capytaine": [pick(ds["excitation_force"], omega=w_i, wave_direction=np.radians(90), influenced_dof="Heave").real,
                                pick(ds["excitation_force"], omega=w_i, wave_direction=np.radians(90), influenced_dof="Heave").imag],
        "X2_re_im_capytaine": [pick(ds["excitation_force"], omega=w_i, wave_direction=np.radians(90), influenced_dof="Sway").real,
                                pick(ds["excitation_force"], omega=w_i, wave_direction=np.radians(90), influenced_dof="Sway").imag],
        "drift_sway_beta90": float(np.real(drift["drift_force_sway"].sel(omega=w_i, wave_direction_k=np.radians(90), wave_direction_l=np.radians(90)).values)),
        "mass_kg": mass,
        "b44_viscous": b44_visc,
    }
    (out / "check_values.json").write_text(json.dumps(checks, indent=2))
    level1_toml = "\n".join(f"{k} = {v:.4f}" for k, v in level1.items())
    meta = f'''# Metadata of the hydrodynamic database in this folder (written by
# scripts/hydro/generate_hydro_db.py --vessel {args.vessel} with capytaine {cpt.__version__}).
generator = "capytaine {cpt.__version__}"
vessel = "{h.title}"
rho_kg_m3 = {RHO}
g_m_s2 = {G}
length_scale_m = 1.0
# Reference point: centre of gravity projected on the calm waterline. Files are in Capytaine's
# frame (x forward, y to port, z up); the plant turns them into the body frame x forward,
# y starboard, z down.
frame = "x-forward-y-port-z-up"
# WAMIT conventions: PER = -1 is omega = 0, PER = 0 is omega = infinity; complex amplitudes in
# e^(+i omega t); beta = wave propagation direction from +x, degrees (0 following, 180 head).
time_convention = "exp(+i omega t)"
lpp_m = {LPP}
beam_m = {BEAM}
draught_m = {DRAUGHT}
mass_kg = {mass:.6e}
displacement_target_kg = {h.displacement_kg:.6e}
parallel_midbody_m = [{h.parallel_aft}, {h.parallel_fwd}]
bilge_radius_m = {h.bilge_radius}
transom_half_breadth_fraction = {h.transom_half_breadth}
transom_depth_fraction = {h.transom_depth}
forefoot_depth_fraction = {h.forefoot_depth}
end_fullness = {fullness:.6f}
block_coefficient = {cb:.4f}
waterplane_coefficient = {cwp:.4f}
kb_m = {kb:.4f}
bm_t_m = {bm_t:.4f}
lcb_m = {lcb:.4f}
wetted_surface_m2 = {wetted:.1f}
gm_t_m = {h.gm_t}
kg_above_keel_m = {kg:.4f}
centre_of_gravity_z_up_m = {cog[2]}
radii_of_gyration_m = [{R44}, {R55}, {R66}]
viscous_roll_damping_fraction = 0.05
roll_natural_omega_rad_s = {roll_omega:.4f}
viscous_roll_damping_n_m_s = {b44_visc:.6e}
panels_hull = {mesh.nb_faces}
panels_lid = {lid.nb_faces}
lid_z_m = {lid_z:.4f}
mesh_sections = {nx}
mesh_panels_per_half_section = {ns}
frequencies = {len(finite)}
omega_min_rad_s = {finite.min()}
omega_max_rad_s = {finite.max()}
headings = {len(betas)}
solve_seconds = {solve_s:.0f}

# DNV-ST-0111 Level 1 hull particulars from the hull form (the vessel file's [hull]).
[level1]
{level1_toml}
'''
    (out / "metadata.toml").write_text(meta)
    print(f"wrote {out} in {time.time() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
