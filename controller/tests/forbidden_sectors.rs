//! Azimuths with forbidden sectors in closed loop under a slowly rotating environment: the
//! supervisor must get them out of edge lock so the allocation criterion still holds for at
//! least 90 % of the samples (a one-step QP alone drops far below that: see
//! docs/allocation.md).

use controller::dp::CycleInputs;

mod common;

use std::path::Path;

use controller::allocation::{AllocatorKind, ThrusterGeometry};
use controller::dp::DpController;
use controller::params::{ControllerParams, ParamInput};
use shared_types::config::VesselConfig;
use shared_types::frames::{body_to_ned_planar, ned_to_body_planar, wrap_to_pi};
use shared_types::thrust::generalised_force;
use shared_types::{validity, VesselState};

const H: f64 = 0.1;

fn vessel_with_sectors() -> VesselConfig {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
    )
    .unwrap();
    // The forward azimuth may not push aft onto the hull (150°..210°), the aft one not forward
    // (−30°..30°).
    let text = text
        .replacen(
            "name = \"T2 fwd azimuth\"",
            "name = \"T2 fwd azimuth\"\nforbidden_sectors_deg = [[150.0, 210.0]]",
            1,
        )
        .replacen(
            "name = \"T3 aft azimuth\"",
            "name = \"T3 aft azimuth\"\nforbidden_sectors_deg = [[-30.0, 30.0]]",
            1,
        );
    VesselConfig::parse(Path::new("sectors.toml"), &text).unwrap()
}

#[test]
fn sectors_are_respected_and_the_criterion_still_holds() {
    let v = vessel_with_sectors();
    let g = ThrusterGeometry::from_vessel(&v).unwrap();
    assert!(g[1].has_forbidden_sector && g[2].has_forbidden_sector);
    let positions: Vec<[f64; 2]> = v.thrusters.iter().map(|t| [t.x_m, t.y_m]).collect();
    let model = common::observer_model(&v);
    let mut dp =
        DpController::new(g.clone(), ControllerParams::defaults(&g), H, true, model).unwrap();
    dp.set_param(
        "algorithm.allocator",
        ParamInput::Text(AllocatorKind::TaylorQp.name()),
    )
    .unwrap();
    let m = v.mass.mass_kg;
    let inertia = [m * 1.05, m * 1.8, m * 33.65f64.powi(2) * 1.6];
    let damping = [inertia[0] / 100.0, inertia[1] / 60.0, inertia[2] / 40.0];
    let (mut eta, mut nu) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut within, mut samples) = (0, 0);
    let total_s = 3600.0;
    for k in 0..(total_s / H) as usize {
        let t = k as f64 * H;
        let mut s = VesselState {
            eta: [eta[0], eta[1], 0.0, 0.0, 0.0, eta[2]],
            validity: validity::ALL,
            ..Default::default()
        };
        let now = (t * 1e9) as u64 + 1;
        s.header.host_time_ns = now;
        let out = dp.run_cycle(&CycleInputs::state(Some(&s), now));
        let c = out.command;
        for (i, th) in g.iter().enumerate() {
            if th.has_forbidden_sector && c.thrust_n[i].abs() > 1.0 {
                let deg = c.azimuth_rad[i].to_degrees();
                let inside = if i == 1 {
                    deg.abs() > 150.0 + 1e-6
                } else {
                    deg.abs() < 30.0 - 1e-6
                };
                assert!(
                    !inside,
                    "{} thrusting at {deg:.2}° inside its forbidden sector",
                    th.name
                );
            }
        }
        let thrust = generalised_force(&positions, &c.thrust_n[..4], &c.azimuth_rad[..4]);
        // 180 kN turning once every 20 minutes.
        let beta = t / 1200.0 * std::f64::consts::TAU;
        let (ex, ey) = ned_to_body_planar(eta[2], 180e3 * beta.cos(), 180e3 * beta.sin());
        let tau = [thrust[0] + ex, thrust[1] + ey, thrust[2] + 10.0 * ey];
        for i in 0..3 {
            nu[i] += H * (tau[i] - damping[i] * nu[i]) / inertia[i];
        }
        let (n, e) = body_to_ned_planar(eta[2], nu[0], nu[1]);
        eta = [
            eta[0] + H * n,
            eta[1] + H * e,
            wrap_to_pi(eta[2] + H * nu[2]),
        ];
        if t > 300.0 {
            let tel = out.telemetry;
            let d = tel.tau_demanded;
            let err: Vec<f64> = (0..3).map(|i| d[i] - tel.tau_achieved[i]).collect();
            let f = d[0].hypot(d[1]).max(10e3);
            within += (err[0].abs().max(err[1].abs()) <= 0.05 * f
                && err[2].abs() <= 0.1 * d[2].abs().max(500e3)) as usize;
            samples += 1;
        }
    }
    let frac = within as f64 / samples as f64;
    println!(
        "within criterion: {:.1} %, supervisor swings: {}",
        100.0 * frac,
        dp.allocator().supervisor_swings()
    );
    assert!(
        frac >= 0.90,
        "only {:.1} % within the criterion",
        100.0 * frac
    );
}
