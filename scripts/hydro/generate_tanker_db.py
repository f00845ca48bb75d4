#!/usr/bin/env python3
"""Hydrodynamic database of the seed shuttle tanker, solved with Capytaine (BEM).

Builds a tanker-form hull with the tanker's main dimensions (Lpp 134.6 m, B 22.8 m,
T 8.655 m): a parallel midbody with bilge radius, a raked bow, a transom stern with rising
buttocks; the ends' fullness is fitted so the displaced volume matches the paper's 21 402 t
(Cb 0.786; the waterplane comes out near 0.9). Sections are meshed by arc length. KG is set
from the hull's own KM for GM_T = 2.5 m. It meshes the hull with an interior lid
(removes irregular frequencies), solves radiation and diffraction on a frequency and heading
grid plus the omega = 0 and omega = inf limits, computes hydrostatics and far-field mean drift,
and writes WAMIT numeric files (.1 .3 .hst .8), a metadata file (TOML), the Capytaine dataset
(NetCDF) and a few dimensional values picked straight from it for the reader's tests.

    python3 -m venv .venv-hydro && .venv-hydro/bin/pip install -r scripts/hydro/requirements.txt
    .venv-hydro/bin/python scripts/hydro/generate_tanker_db.py   # full database, ~9 min on 2 cores
    .venv-hydro/bin/python scripts/hydro/generate_tanker_db.py --quick   # coarse smoke run into /tmp

Conventions of the files written (see data/hydro/shuttle_tanker/metadata.toml):
- reference point: the centre of gravity projected on the calm waterline; x forward, y to
  port in Capytaine's frame... (see `frame` below: the files are written in Capytaine's
  right-handed frame x forward, y port, z up, as WAMIT expects);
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

import numpy as np
import xarray as xr
import capytaine as cpt

RHO = 1025.0
G = 9.81
LPP, BEAM, DRAUGHT = 134.6, 22.8, 8.655
DISPLACEMENT_KG = 21.402e6
# Not in the paper: KG chosen so that GM_T = 2.5 m, typical of a loaded shuttle tanker: the
# script computes KM of the hull from its hydrostatics and sets KG = KM - GM_T_TARGET.
GM_T_TARGET = 2.5
R44_FRACTION, R55_FRACTION, R66_FRACTION = 0.35, 0.25, 0.25   # of B, Lpp, Lpp

# The hull: a tanker form — a parallel midbody with a rectangular section and bilge radius, a
# raked bow whose waterline closes to a narrow stem, and a transom stern whose buttocks rise
# to a shallow immersed transom. x is measured from midships (forward +), in metres.
PARALLEL_AFT_M = -30.0        # midbody from here ...
PARALLEL_FWD_M = 36.0         # ... to here (66 m, 49 % of Lpp)
BILGE_RADIUS_M = 2.2
STEM_HALF_BREADTH = 0.03      # waterline half-breadth at the FP, fraction of B/2
TRANSOM_HALF_BREADTH = 0.62   # ... at the AP (transom)
TRANSOM_DEPTH = 0.18          # immersed transom depth, fraction of T
FOREFOOT_DEPTH = 0.55         # draught at the stem (the bow's rake), fraction of T
WATERLINE_EXPONENT = 2.0      # waterline half-breadth 1 - t^e towards the ends: Cwp ≈ 0.89


def ends(x, fullness):
    """(t, end) where t in [0, 1] runs from the midbody to the perpendicular at x."""
    if x > PARALLEL_FWD_M:
        return (x - PARALLEL_FWD_M) / (LPP / 2 - PARALLEL_FWD_M), "bow"
    if x < PARALLEL_AFT_M:
        return (PARALLEL_AFT_M - x) / (PARALLEL_AFT_M + LPP / 2), "stern"
    return 0.0, "mid"


def section_parameters(x, fullness):
    """Half-breadth b, depth d and the section exponent q at x. `fullness` (fitted to the
    displacement) sets how fast the sections turn from U (q ≈ 10) to V (q ≈ 2) towards the
    ends: smaller is fuller."""
    t, end = ends(x, fullness)
    if end == "mid":
        return 0.5 * BEAM, DRAUGHT, None
    if end == "bow":
        # Waterline: full, closing to the stem; sections become V-shaped; forefoot cut back.
        b = STEM_HALF_BREADTH + (1 - STEM_HALF_BREADTH) * (1 - t ** WATERLINE_EXPONENT)
        d = DRAUGHT * (1 - (1 - FOREFOOT_DEPTH) * t ** 3)
        q = 2.0 + 8.0 * (1 - t) ** fullness
    else:
        # Stern: waterline stays wide to the transom; buttocks rise (keel lifts) towards it.
        b = TRANSOM_HALF_BREADTH + (1 - TRANSOM_HALF_BREADTH) * (1 - t ** WATERLINE_EXPONENT)
        d = DRAUGHT * (1 - (1 - TRANSOM_DEPTH) * t ** 1.6)
        q = 1.6 + 8.4 * (1 - t) ** fullness
    return 0.5 * BEAM * b, d, q


def section_curve(x, fullness, n=400):
    """Dense half-section from the keel centreline (y=0, z=-d) to the waterline (y=b, z=0)."""
    b, d, q = section_parameters(x, fullness)
    pts = []
    if q is None:
        # Rectangle with a bilge radius r: bottom, quarter circle, side.
        r = BILGE_RADIUS_M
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


def half_hull(fullness, nx, ns):
    """Vertices and quad faces of the y >= 0 half of the hull, with the end faces (stem and
    transom). Sections every Lpp / nx, each resampled by arc length."""
    xs = np.linspace(-LPP / 2, LPP / 2, nx + 1)
    verts, faces = [], []
    grid = []
    for x in xs:
        row = []
        for (y, z) in resample_by_arc_length(section_curve(x, fullness), ns):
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


def section_area(x, fullness):
    pts = section_curve(x, fullness)
    area = 0.0
    for (y0, z0), (y1, z1) in zip(pts[:-1], pts[1:]):
        area += 0.5 * (y0 + y1) * (z1 - z0)
    return 2.0 * area


def volume(fullness, nx=400):
    xs = np.linspace(-LPP / 2, LPP / 2, nx + 1)
    return np.trapezoid([section_area(x, fullness) for x in xs], xs)


def waterplane_coefficient(fullness, nx=2000):
    xs = np.linspace(-LPP / 2, LPP / 2, nx + 1)
    return np.trapezoid([2 * section_parameters(x, fullness)[0] for x in xs], xs) / (LPP * BEAM)


def fit_fullness():
    """The end fullness whose displaced volume is the paper's displacement."""
    target = DISPLACEMENT_KG / RHO
    lo, hi = 0.05, 6.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if volume(mid) > target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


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
    ap.add_argument("--quick", action="store_true", help="coarse mesh, few frequencies, into /tmp")
    ap.add_argument("--out", default=None)
    ap.add_argument("--jobs", type=int, default=2, help="parallel BEM solves (joblib)")
    args = ap.parse_args()
    out = pathlib.Path(args.out or ("/tmp/hydro_quick" if args.quick else
                                    pathlib.Path(__file__).resolve().parents[2] / "data/hydro/shuttle_tanker"))
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()

    fullness = fit_fullness()
    cb = DISPLACEMENT_KG / RHO / (LPP * BEAM * DRAUGHT)
    cwp = waterplane_coefficient(fullness)
    print(f"end fullness {fullness:.3f}: Cb {cb:.3f}, Cwp {cwp:.3f}", flush=True)
    nx, ns = (30, 8) if args.quick else (90, 16)
    verts, faces = half_hull(fullness, nx, ns)
    half = cpt.Mesh(vertices=verts, faces=faces, name="tanker_half")
    mesh = cpt.ReflectionSymmetricMesh(half, plane="xOz", name="tanker")
    omega_max = 2.5
    lid = mesh.generate_lid(z=mesh.lowest_lid_position(omega_max=omega_max))
    # KM from the hull's hydrostatics (any trial centre of mass gives the same KB and BM).
    trial = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                             center_of_mass=(0.0, 0.0, -DRAUGHT / 2), name="trial")
    th = trial.compute_hydrostatics(rho=RHO, g=G)
    kb = DRAUGHT + float(th["center_of_buoyancy"][2])
    bm_t = float(th["transversal_metacentric_radius"])
    kg = kb + bm_t - GM_T_TARGET
    print(f"KB {kb:.3f} m, BM_T {bm_t:.3f} m, KM {kb + bm_t:.3f} m -> KG {kg:.3f} m for GM_T {GM_T_TARGET} m", flush=True)
    R44, R55, R66 = R44_FRACTION * BEAM, R55_FRACTION * LPP, R66_FRACTION * LPP
    cog = (0.0, 0.0, kg - DRAUGHT)   # reference point on the waterline; z up in Capytaine
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            center_of_mass=cog, name="shuttle_tanker")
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
    print(f"solved in {time.time() - t0:.0f} s", flush=True)

    # Viscous roll damping, 5 % of critical at the roll natural frequency, for the RAO used by
    # the far-field drift (the plant adds the same damping in the time domain).
    c44 = float(body.hydrostatic_stiffness.sel(influenced_dof="Roll", radiating_dof="Roll"))
    a44 = float(ds["added_mass"].sel(radiating_dof="Roll", influenced_dof="Roll").interp(omega=0.56))
    b44_visc = 0.05 * 2 * math.sqrt(c44 * (M[3, 3] + a44))
    dissipation = body.add_dofs_labels_to_matrix(np.diag([0, 0, 0, b44_visc, 0, 0]))
    rao = cpt.post_pro.rao(ds, dissipation=dissipation)
    drift = cpt.post_pro.far_field_mean_drift_force(rao, ds)
    print("drift variables:", list(drift.data_vars) if hasattr(drift, "data_vars") else type(drift), flush=True)

    from capytaine.io import wamit
    write_wamit_1(ds, ds_lim, list(body.dofs), out / "tanker.1", RHO)
    exc = ds.copy()
    exc["forward_speed"] = 0.0
    wamit.export_wamit_3(exc, str(out / "tanker.3"))
    hst = xr.Dataset({"hydrostatic_stiffness": body.hydrostatic_stiffness}, coords={"rho": RHO, "g": G})
    hst = hst.assign(rho=RHO, g=G)
    wamit.export_wamit_hst(hst, str(out / "tanker.hst"))
    write_wamit_8(drift, out / "tanker.8", RHO, G)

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
    meta = f'''# Metadata of the hydrodynamic database in this folder (written by
# scripts/hydro/generate_tanker_db.py with capytaine {cpt.__version__}).
generator = "capytaine {cpt.__version__}"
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
mass_kg = {mass:.6e}
displacement_target_kg = {DISPLACEMENT_KG:.6e}
parallel_midbody_m = [{PARALLEL_AFT_M}, {PARALLEL_FWD_M}]
end_fullness = {fullness:.6f}
block_coefficient = {cb:.4f}
waterplane_coefficient = {cwp:.4f}
kb_m = {kb:.4f}
bm_t_m = {bm_t:.4f}
gm_t_m = {GM_T_TARGET}
kg_above_keel_m = {kg:.4f}
centre_of_gravity_z_up_m = {cog[2]}
radii_of_gyration_m = [{R44}, {R55}, {R66}]
viscous_roll_damping_fraction = 0.05
viscous_roll_damping_n_m_s = {b44_visc:.6e}
panels_hull = {mesh.nb_faces}
panels_lid = {lid.nb_faces}
frequencies = {len(finite)}
omega_min_rad_s = {finite.min()}
omega_max_rad_s = {finite.max()}
headings = {len(betas)}
solve_seconds = {time.time() - t0:.0f}
'''
    (out / "metadata.toml").write_text(meta)
    print(f"wrote {out} in {time.time() - t0:.0f} s", flush=True)


if __name__ == "__main__":
    main()
