//! Thrust allocation on the seed vessel: feasibility, bounds, slack, power, singularity.

use std::path::Path;

use controller::allocation::{
    Actuation, AllocationSettings, AllocationStatus, Allocator, AllocatorKind, ThrusterGeometry,
};
use shared_types::config::VesselConfig;

const H: f64 = 0.1;

fn tanker() -> Vec<ThrusterGeometry> {
    let v = VesselConfig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
    )
    .unwrap();
    ThrusterGeometry::from_vessel(&v).unwrap()
}

use shared_types::rng::SplitMix64 as Rng;

/// Checks every magnitude, rate, angle and slew bound between two successive actuations.
fn assert_within_bounds(t: &[ThrusterGeometry], prev: &Actuation, next: &Actuation) {
    assert!(next.is_finite());
    for (i, th) in t.iter().enumerate() {
        let u = next.thrust_n[i];
        assert!(
            u <= th.max_thrust_n * (1.0 + 1e-9) + 1e-6,
            "{}: {u} above max",
            th.name
        );
        assert!(
            u >= -th.max_astern_thrust_n * (1.0 + 1e-9) - 1e-6,
            "{}: {u} below astern limit",
            th.name
        );
        let du = (u - prev.thrust_n[i]).abs();
        assert!(
            du <= th.thrust_rate_n_per_s * H * (1.0 + 1e-9) + 1e-6,
            "{}: thrust rate {du}",
            th.name
        );
        if th.rotatable {
            let da =
                shared_types::frames::angle_difference(next.azimuth_rad[i], prev.azimuth_rad[i])
                    .abs();
            assert!(
                da <= th.slew_rate_rad_per_s * H * (1.0 + 1e-6) + 1e-9,
                "{}: slew {da}",
                th.name
            );
        } else {
            assert_eq!(next.azimuth_rad[i], th.fixed_azimuth_rad);
        }
    }
}

/// Runs `cycles` allocations of a constant τ, checking bounds at every step.
fn converge(
    a: &mut Allocator,
    kind: AllocatorKind,
    tau: [f64; 3],
    cycles: usize,
    s: &AllocationSettings,
) -> controller::allocation::AllocationOutcome {
    let mut last = None;
    for _ in 0..cycles {
        let prev = *a.actuation();
        let o = a.allocate(kind, tau, H, s);
        assert_within_bounds(a.thrusters(), &prev, a.actuation());
        last = Some(o);
    }
    last.unwrap()
}

fn power(a: &Actuation) -> f64 {
    a.thrust_n[..a.count]
        .iter()
        .map(|u| (u.abs() / 1e3).powf(1.5))
        .sum()
}

#[test]
fn random_feasible_demands_are_met_within_bounds() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut rng = Rng::new(0x9E3779B97F4A7C15);
    for kind in [AllocatorKind::TaylorQp, AllocatorKind::PowerCone] {
        let mut a = Allocator::new(t.clone()).unwrap();
        for _ in 0..12 {
            // Well inside capacity: |X| ≤ 400 kN, |Y| ≤ 250 kN, |N| ≤ 8 MN·m.
            let tau = [
                rng.range(-400e3, 400e3),
                rng.range(-250e3, 250e3),
                rng.range(-8e6, 8e6),
            ];
            let o = converge(&mut a, kind, tau, 400, &s);
            assert!(
                o.error[0].abs() < 2e3 && o.error[1].abs() < 2e3 && o.error[2].abs() < 1e5,
                "{kind:?}: τ {tau:?} left error {:?} ({:?})",
                o.error,
                o.status
            );
        }
        assert!(a.counters.solved > 0);
        assert_eq!(a.counters.fallback, 0, "{kind:?}: {:?}", a.counters);
    }
}

#[test]
fn infeasible_demand_goes_to_slack_and_bounds_hold() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut a = Allocator::new(t.clone()).unwrap();
    // Far beyond capacity in sway: the bow tunnel and both azimuths give at most ~800 kN.
    let tau = [0.0, 3000e3, 0.0];
    let o = converge(&mut a, AllocatorKind::TaylorQp, tau, 600, &s);
    assert!(o.slack[1] > 1500e3, "slack {:?}", o.slack);
    assert!(
        (o.slack[1] - o.error[1]).abs() < 0.05 * o.slack[1],
        "slack {:?} vs error {:?}",
        o.slack,
        o.error
    );
    // Both azimuths push sideways at full thrust (the tunnel shares the yaw balance).
    let act = a.actuation();
    for i in [1, 2] {
        assert!(
            act.thrust_n[i] > 200e3 && act.azimuth_rad[i].sin() > 0.9,
            "thruster {i}: {} N at {}°",
            act.thrust_n[i],
            act.azimuth_rad[i].to_degrees()
        );
    }
}

#[test]
fn power_cone_and_taylor_power_agree_within_one_percent() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut rng = Rng::new(42);
    for _ in 0..6 {
        let tau = [
            rng.range(-300e3, 300e3),
            rng.range(-200e3, 200e3),
            rng.range(-5e6, 5e6),
        ];
        let mut taylor = Allocator::new(t.clone()).unwrap();
        let mut cone = Allocator::new(t.clone()).unwrap();
        converge(&mut taylor, AllocatorKind::TaylorQp, tau, 500, &s);
        converge(&mut cone, AllocatorKind::PowerCone, tau, 500, &s);
        let (pt, pc) = (power(taylor.actuation()), power(cone.actuation()));
        assert!(
            (pt - pc).abs() <= 0.01 * pc.max(1.0),
            "τ {tau:?}: Taylor {pt:.1} vs cone {pc:.1}"
        );
    }
}

#[test]
fn sway_demand_turns_the_azimuths_off_the_x_axis() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    for kind in [AllocatorKind::TaylorQp, AllocatorKind::PowerCone] {
        let mut a = Allocator::new(t.clone()).unwrap();
        // Start idle with both azimuths along x: the singular configuration of this layout.
        let o = converge(&mut a, kind, [0.0, 400e3, 0.0], 300, &s);
        let act = a.actuation();
        let off_axis = |i: usize| act.azimuth_rad[i].sin().abs() > 0.5;
        assert!(
            off_axis(1) || off_axis(2),
            "{kind:?}: azimuths at {:?}°",
            [
                act.azimuth_rad[1].to_degrees(),
                act.azimuth_rad[2].to_degrees()
            ]
        );
        assert!(o.error[1].abs() < 5e3, "{kind:?}: sway error {:?}", o.error);
    }
}

#[test]
fn pseudo_inverse_is_feasible_and_close_when_unsaturated() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut a = Allocator::new(t.clone()).unwrap();
    let tau = [150e3, 100e3, 2e6];
    let o = converge(&mut a, AllocatorKind::PseudoInverse, tau, 400, &s);
    assert_eq!(o.status, AllocationStatus::PseudoInverse);
    assert!(
        o.error
            .iter()
            .zip(&tau)
            .all(|(e, t)| e.abs() < 0.02 * t.abs()),
        "{:?}",
        o.error
    );
}

#[test]
fn non_finite_demand_holds_the_previous_command() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut a = Allocator::new(t.clone()).unwrap();
    converge(&mut a, AllocatorKind::TaylorQp, [100e3, 0.0, 0.0], 50, &s);
    let before = *a.actuation();
    let o = a.allocate(AllocatorKind::TaylorQp, [f64::NAN, 0.0, 0.0], H, &s);
    assert_eq!(o.status, AllocationStatus::BadDemand);
    assert_eq!(*a.actuation(), before);
    assert_eq!(a.counters.bad_demand, 1);
}

#[test]
fn lowered_thrust_limit_is_reached_at_the_rate_and_then_held() {
    let t = tanker();
    let mut s = AllocationSettings::defaults(&t);
    let mut a = Allocator::new(t.clone()).unwrap();
    converge(
        &mut a,
        AllocatorKind::TaylorQp,
        [0.0, 240e3, 240e3 * 60.59],
        300,
        &s,
    );
    let u0 = a.actuation().thrust_n[0];
    assert!(u0 > 60e3, "tunnel at {u0}");
    s.max_thrust_n[0] = 20e3;
    let prev = *a.actuation();
    a.allocate(AllocatorKind::TaylorQp, [0.0, 240e3, 240e3 * 60.59], H, &s);
    // No jump: one step down at the thrust rate.
    assert!(prev.thrust_n[0] - a.actuation().thrust_n[0] <= 24.6e3 * H + 1.0);
    converge(
        &mut a,
        AllocatorKind::TaylorQp,
        [0.0, 240e3, 240e3 * 60.59],
        300,
        &s,
    );
    assert!(a.actuation().thrust_n[0] <= 20e3 + 1.0);
}

#[test]
fn absurd_demands_are_still_solved_not_dropped_to_the_fallback() {
    let t = tanker();
    let s = AllocationSettings::defaults(&t);
    let mut a = Allocator::new(t.clone()).unwrap();
    // A 20 m position jump under the paper's gains asks for ~8 MN and ~10 GN·m.
    for tau in [[8e6, 8e6, 1e10], [-5e7, 3e7, -4e9], [1e9, -1e9, 1e12]] {
        converge(&mut a, AllocatorKind::TaylorQp, tau, 50, &s);
    }
    assert_eq!(a.counters.fallback, 0, "{:?}", a.counters);
    assert_eq!(a.counters.held, 0, "{:?}", a.counters);
}

/// A thruster limited to nothing (a deselected one) is driven to zero and takes no share: the
/// others deliver the demand, checked against B(α)u from the vessel's geometry; the QP and
/// the pseudo-inverse alike.
#[test]
fn a_thruster_limited_to_nothing_takes_no_share_and_the_others_meet_the_demand() {
    let t = tanker();
    let tau = [120e3, 60e3, 1.5e6];
    for kind in [AllocatorKind::TaylorQp, AllocatorKind::PseudoInverse] {
        let mut s = AllocationSettings::defaults(&t);
        let mut a = Allocator::new(t.clone()).unwrap();
        converge(&mut a, kind, tau, 300, &s);
        assert!(a.actuation().thrust_n[1].abs() > 10e3, "{kind:?}: T2 works");
        // T2 fwd azimuth deselected: T1 (bow) and T3 (aft) still span sway and yaw.
        s.max_thrust_n[1] = 0.0;
        converge(&mut a, kind, tau, 400, &s);
        let u = *a.actuation();
        assert!(
            u.thrust_n[1].abs() < 1.0,
            "{kind:?}: T2 at {} N",
            u.thrust_n[1]
        );
        let mut force = [0.0; 3];
        for (i, th) in t.iter().enumerate() {
            let c = shared_types::thrust::configuration_column(th.x_m, th.y_m, u.azimuth_rad[i]);
            for k in 0..3 {
                force[k] += c[k] * u.thrust_n[i];
            }
        }
        for k in 0..3 {
            assert!(
                (force[k] - tau[k]).abs() < 0.03 * tau[k].abs(),
                "{kind:?}: B(α)u = {force:?} for τ = {tau:?}"
            );
        }
    }
}
