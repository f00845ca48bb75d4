//! The whole DP pipeline in closed loop with a simple 3-DOF test plant defined here: constant
//! environmental force from 0° to 330° in 30° steps. The vessel must hold position and heading,
//! and after the transient at least 95 % of samples must meet the seed paper's allocation
//! criterion: force error ≤ 5 %, moment error ≤ 10 % of the demand.
//!
//! The criterion is per sample: max(|e_X|, |e_Y|) ≤ 5 % of the demanded horizontal force
//! ‖(X, Y)‖ and |e_N| ≤ 10 % of |N|, each demand floored (10 kN, 500 kN·m) so a near-zero
//! demand does not turn rounding into a failure.

use controller::dp::CycleInputs;

mod common;

use std::path::Path;

use controller::allocation::ThrusterGeometry;
use controller::dp::DpController;
use controller::params::{ControllerParams, ParamInput};
use shared_types::config::VesselConfig;
use shared_types::frames::{angle_difference, body_to_ned_planar, ned_to_body_planar, wrap_to_pi};
use shared_types::thrust::generalised_force;
use shared_types::{validity, VesselState};

const H: f64 = 0.1;

fn vessel() -> VesselConfig {
    VesselConfig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
    )
    .unwrap()
}

/// 3-DOF low-frequency test plant: inertia with added mass, linear damping, ideal thrusters.
struct TestPlant {
    inertia: [f64; 3],
    damping: [f64; 3],
    eta: [f64; 3],
    nu: [f64; 3],
}

impl TestPlant {
    fn new(v: &VesselConfig) -> Self {
        let m = v.mass.mass_kg;
        let iz = m * v.mass.radii_of_gyration_m[2].powi(2);
        let inertia = [m * 1.05, m * 1.8, iz * 1.6];
        let damping = [inertia[0] / 100.0, inertia[1] / 60.0, inertia[2] / 40.0];
        Self {
            inertia,
            damping,
            eta: [0.0; 3],
            nu: [0.0; 3],
        }
    }

    fn step(&mut self, tau: [f64; 3]) {
        for k in 0..3 {
            self.nu[k] += H * (tau[k] - self.damping[k] * self.nu[k]) / self.inertia[k];
        }
        let (n, e) = body_to_ned_planar(self.eta[2], self.nu[0], self.nu[1]);
        self.eta = [
            self.eta[0] + H * n,
            self.eta[1] + H * e,
            wrap_to_pi(self.eta[2] + H * self.nu[2]),
        ];
    }

    fn state(&self, t_s: f64, now_ns: u64) -> VesselState {
        let mut s = VesselState {
            eta: [self.eta[0], self.eta[1], 0.0, 0.0, 0.0, self.eta[2]],
            nu: [self.nu[0], self.nu[1], 0.0, 0.0, 0.0, self.nu[2]],
            validity: validity::ALL,
            ..Default::default()
        };
        s.header.vessel_time_s = t_s;
        s.header.host_time_ns = now_ns;
        s
    }
}

struct Run {
    within: usize,
    samples: usize,
    max_offset_m: f64,
    max_heading_deg: f64,
}

fn run(direction_deg: f64, allocator: &str, duration_s: f64) -> Run {
    let v = vessel();
    let geometry = ThrusterGeometry::from_vessel(&v).unwrap();
    let positions: Vec<[f64; 2]> = v.thrusters.iter().map(|t| [t.x_m, t.y_m]).collect();
    let mut dp = DpController::new(
        geometry.clone(),
        ControllerParams::defaults(&geometry),
        H,
        true,
        common::observer_model(&v),
    )
    .unwrap();
    dp.set_param("algorithm.allocator", ParamInput::Text(allocator))
        .unwrap();
    let mut plant = TestPlant::new(&v);
    // 200 kN towards `direction` in {n}, acting 10 m forward of the CoG.
    let beta = direction_deg.to_radians();
    let (f_n, f_e) = (200e3 * beta.cos(), 200e3 * beta.sin());
    let mut r = Run {
        within: 0,
        samples: 0,
        max_offset_m: 0.0,
        max_heading_deg: 0.0,
    };
    let steps = (duration_s / H) as usize;
    for k in 0..steps {
        let t = k as f64 * H;
        let now_ns = (t * 1e9) as u64 + 1;
        let out = dp.run_cycle(&CycleInputs::state(Some(&plant.state(t, now_ns)), now_ns));
        let c = &out.command;
        let n = c.thruster_count as usize;
        assert!(c.thrust_n[..n]
            .iter()
            .chain(&c.azimuth_rad[..n])
            .all(|x| x.is_finite()));
        let thrust = generalised_force(&positions, &c.thrust_n[..n], &c.azimuth_rad[..n]);
        let (ex, ey) = ned_to_body_planar(plant.eta[2], f_n, f_e);
        let env = [ex, ey, 10.0 * ey];
        plant.step([thrust[0] + env[0], thrust[1] + env[1], thrust[2] + env[2]]);
        if t >= duration_s / 2.0 {
            let tel = &out.telemetry;
            let d = tel.tau_demanded;
            let e: Vec<f64> = (0..3).map(|i| d[i] - tel.tau_achieved[i]).collect();
            let f_dem = d[0].hypot(d[1]).max(10e3);
            let ok = e[0].abs().max(e[1].abs()) <= 0.05 * f_dem
                && e[2].abs() <= 0.10 * d[2].abs().max(500e3);
            r.within += ok as usize;
            r.samples += 1;
            r.max_offset_m = r.max_offset_m.max(plant.eta[0].hypot(plant.eta[1]));
            r.max_heading_deg = r
                .max_heading_deg
                .max(angle_difference(plant.eta[2], 0.0).abs().to_degrees());
        }
    }
    r
}

#[test]
fn holds_position_against_a_rotating_environment_with_the_qp() {
    for i in 0..12 {
        let dir = i as f64 * 30.0;
        let r = run(dir, "qp", 1200.0);
        let frac = r.within as f64 / r.samples as f64;
        println!(
            "{dir:5.0}°: {:.1} % within criterion, max offset {:.2} m, max heading {:.2}°",
            100.0 * frac,
            r.max_offset_m,
            r.max_heading_deg
        );
        assert!(
            frac >= 0.95,
            "{dir}°: only {:.1} % of samples within the allocation criterion",
            100.0 * frac
        );
        assert!(
            r.max_offset_m < 5.0,
            "{dir}°: offset {:.2} m",
            r.max_offset_m
        );
        assert!(
            r.max_heading_deg < 2.0,
            "{dir}°: heading error {:.2}°",
            r.max_heading_deg
        );
    }
}

#[test]
fn power_cone_and_pseudo_inverse_also_hold_position() {
    for (alloc, dir) in [
        ("power-cone", 45.0),
        ("power-cone", 90.0),
        ("pseudo-inverse", 90.0),
        ("pseudo-inverse", 200.0),
    ] {
        let r = run(dir, alloc, 900.0);
        assert!(
            r.max_offset_m < 6.0,
            "{alloc} at {dir}°: offset {:.2} m",
            r.max_offset_m
        );
        assert!(
            r.max_heading_deg < 3.0,
            "{alloc} at {dir}°: heading {:.2}°",
            r.max_heading_deg
        );
    }
}
