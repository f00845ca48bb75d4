//! The DP pipeline with its estimator: dead reckoning through a dropout (stated in the command
//! flags and telemetry), then hold → ramp → alarm; a short dropout keeps the integral; a live
//! Ki change does not kick the command; a jump of the position reference restarts the
//! estimator instead of slewing the vessel.

use controller::dp::{CycleInputs, DpController, WindMeasurement};

mod common;

use controller::allocation::ThrusterGeometry;
use controller::dp::alarm;
use controller::params::ParamInput;
use shared_types::{command_flags, validity, InputState, VesselState};

const H: f64 = 0.1;
const NS: u64 = 100_000_000;

fn controller() -> DpController {
    let v = common::vessel_config();
    let g = ThrusterGeometry::from_vessel(&v).unwrap();
    let p = common::bundled_params("shuttle_tanker.toml");
    DpController::new(g, p, H, true, common::observer_model(&v)).unwrap()
}

fn state(x: f64, host_ns: u64) -> VesselState {
    let mut s = VesselState {
        eta: [x, 0.0, 0.0, 0.0, 0.0, 0.01],
        validity: validity::ALL,
        ..Default::default()
    };
    s.header.host_time_ns = host_ns;
    s.header.vessel_time_s = host_ns as f64 * 1e-9;
    s
}

#[test]
fn dead_reckoning_then_hold_then_ramp() {
    let mut dp = controller();
    let mut k = 1u64;
    // Hold at x = 0 while the vessel sits 1 m off: a steady demand.
    for _ in 0..600 {
        let out = dp.run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS));
        assert_eq!(out.telemetry.input_state, InputState::Measured as u32);
        k += 1;
    }
    let last = state(1.0, k * NS);
    let dr_cycles = 100; // stale.dead_reckoning_s = 10 s in the bundled file
    let mut seen = Vec::new();
    for i in 0..400 {
        k += 1;
        // The same old state keeps arriving: stale after 0.5 s.
        let out = dp.run_cycle(&CycleInputs::state(Some(&last), k * NS));
        seen.push((
            i,
            out.command.flags,
            out.telemetry.input_state,
            out.estimate.input_state,
        ));
        assert!(out.command.thrust_n.iter().all(|t| t.is_finite()));
    }
    let state_of = |i: usize| InputState::from_raw(seen[i].2).unwrap();
    // 0.5 s until the state counts as stale, then dead reckoning for 10 s.
    assert_eq!(state_of(2), InputState::Measured);
    let first_dr = seen
        .iter()
        .position(|s| s.2 == InputState::DeadReckoning as u32)
        .unwrap();
    let last_dr = seen
        .iter()
        .rposition(|s| s.2 == InputState::DeadReckoning as u32)
        .unwrap();
    assert_eq!(last_dr - first_dr + 1, dr_cycles);
    assert!(seen[first_dr].1 & command_flags::DEAD_RECKONING != 0);
    assert_eq!(
        seen[first_dr].3,
        InputState::DeadReckoning as u32,
        "the estimate says it too"
    );
    assert_eq!(state_of(last_dr + 1), InputState::Holding);
    assert!(seen[last_dr + 1].1 & command_flags::HOLDING != 0);
    assert!(seen.iter().any(|s| s.2 == InputState::RampingDown as u32));
    assert_eq!(state_of(399), InputState::Stopped);
    assert!(dp.alarms() & alarm::POSITION_REFERENCE_LOST != 0);
}

#[test]
fn a_short_dropout_keeps_the_integral_and_a_live_ki_change_does_not_kick() {
    let mut dp = controller();
    dp.set_param("pid.ki_x", ParamInput::Number(5e3)).unwrap();
    let mut k = 1u64;
    let mut last = None;
    for _ in 0..3000 {
        last = Some(dp.run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS)));
        k += 1;
    }
    let before = last.unwrap().telemetry.tau_demanded;
    // 3 s without states (within dead reckoning), then states again.
    let old = state(1.0, k * NS);
    for _ in 0..30 {
        dp.run_cycle(&CycleInputs::state(Some(&old), k * NS));
        k += 1;
    }
    let back = dp
        .run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS))
        .telemetry
        .tau_demanded;
    k += 1;
    assert!(
        (back[0] - before[0]).abs() < 0.05 * before[0].abs() + 2e3,
        "surge demand {:.0} N before the dropout, {:.0} N after: the integral was lost",
        before[0],
        back[0]
    );
    // Ki × 10 while running: the next command moves by one cycle's integration at most.
    let t0 = dp
        .run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS))
        .telemetry
        .tau_demanded;
    k += 1;
    dp.set_param("pid.ki_x", ParamInput::Number(5e4)).unwrap();
    let t1 = dp
        .run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS))
        .telemetry
        .tau_demanded;
    let step = (t1[0] - t0[0]).abs();
    assert!(
        step < 5e4 * H * 1.5 + 1e3,
        "Ki change kicked the surge demand by {step:.0} N"
    );
}

#[test]
fn a_jump_of_the_position_reference_restarts_the_estimator() {
    let mut dp = controller();
    let mut k = 1u64;
    for _ in 0..300 {
        dp.run_cycle(&CycleInputs::state(Some(&state(0.0, k * NS)), k * NS));
        k += 1;
    }
    // 40 m jump (a reference switched to another origin, or a glitch that passed the gateway).
    let out = dp.run_cycle(&CycleInputs::state(Some(&state(40.0, k * NS)), k * NS));
    assert!(
        (out.estimate.eta[0] - 40.0).abs() < 1e-9,
        "{:?}",
        out.estimate.eta
    );
    assert!(out.estimate.eta.iter().all(|v| v.is_finite()));
    assert_eq!(dp.estimator_resets(), 1);
}

#[test]
fn a_frozen_state_source_is_not_used_and_raises_an_alarm() {
    let mut dp = controller();
    let mut k = 1u64;
    for _ in 0..100 {
        dp.run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS));
        k += 1;
    }
    // New samples (fresh host time) whose vessel time no longer moves.
    let mut frozen = state(1.0, k * NS);
    let mut flags = Vec::new();
    for _ in 0..50 {
        frozen.header.host_time_ns = k * NS;
        flags.push(
            dp.run_cycle(&CycleInputs::state(Some(&frozen), k * NS))
                .telemetry
                .input_state,
        );
        k += 1;
    }
    assert!(dp.alarms() & alarm::STATE_FROZEN != 0);
    assert_eq!(
        flags[2],
        InputState::Measured as u32,
        "within stale.after_s it is still used"
    );
    assert_eq!(
        *flags.last().unwrap(),
        InputState::DeadReckoning as u32,
        "{flags:?}"
    );
}

#[test]
fn setpoints_too_far_away_or_with_absurd_headings_are_refused_with_the_reason() {
    use shared_types::{setpoint_refusal, Setpoint, SetpointMode};
    let mut dp = controller();
    let mut k = 1u64;
    for _ in 0..20 {
        dp.run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS));
        k += 1;
    }
    let sp = |x: f64, psi_deg: f64| Setpoint {
        x_m: x,
        y_m: 0.0,
        psi_rad: psi_deg.to_radians(),
        mode: SetpointMode::PositionHold as u32,
        ..Default::default()
    };
    // Offers a setpoint with the next cycle's state; whether it was taken.
    let offer = |dp: &mut DpController, k: &mut u64, setpoint: &Setpoint| {
        let s = state(1.0, *k * NS);
        let refused = dp.rejected_setpoints();
        dp.run_cycle(&CycleInputs {
            setpoint: Some(setpoint),
            ..CycleInputs::state(Some(&s), *k * NS)
        });
        *k += 1;
        dp.rejected_setpoints() == refused
    };
    assert!(offer(&mut dp, &mut k, &sp(50.0, 10.0)), "50 m away is fine");
    assert!(
        !offer(&mut dp, &mut k, &sp(2000.0, 10.0)),
        "2 km away is not (default 300 m)"
    );
    let t = dp
        .run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS))
        .telemetry;
    assert_eq!(
        (t.rejected_setpoints, t.last_setpoint_refusal),
        (1, setpoint_refusal::TOO_FAR)
    );
    assert_eq!(t.setpoint[0], 50.0, "the previous setpoint stays");
    // 90 "degrees" typed into a radian field: 5157°.
    let mut bad = sp(10.0, 0.0);
    bad.psi_rad = 90.0;
    assert!(!offer(&mut dp, &mut k, &bad));
    assert_eq!(dp.rejected_setpoints(), 2);
    assert!(dp.alarms() & alarm::BAD_SETPOINT != 0);
    // The limit is a parameter.
    dp.set_param("setpoint.max_distance_m", ParamInput::Number(5000.0))
        .unwrap();
    assert!(offer(&mut dp, &mut k, &sp(2000.0, 10.0)));
    let t = dp
        .run_cycle(&CycleInputs::state(Some(&state(1.0, k * NS)), k * NS))
        .telemetry;
    assert_eq!(
        t.last_setpoint_refusal,
        setpoint_refusal::ABSURD_HEADING,
        "the last refusal's reason stays"
    );
    assert_eq!(t.setpoint[0], 2000.0);
}

#[test]
fn wind_feedforward_cancels_the_measured_winds_load_while_it_is_fresh() {
    let plant = vessel_model::VesselModel::load(
        &common::vessel_config(),
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../config/plant/shuttle_tanker.toml"),
    )
    .unwrap();
    let run = |ff: f64, wind_age_ns: u64| {
        let mut dp = controller();
        dp.set_wind_model(plant.wind.clone());
        dp.set_param("control.wind_feedforward", ParamInput::Number(ff))
            .unwrap();
        let mut tau = [0.0; 3];
        for k in 100u64..103 {
            // 20 m/s blowing towards east: on a hull at heading 0, a load to starboard.
            let wind = WindMeasurement {
                speed_m_s: 20.0,
                towards_rad: std::f64::consts::FRAC_PI_2,
                host_time_ns: (k * NS).saturating_sub(wind_age_ns),
            };
            let mut s = state(0.0, k * NS);
            s.eta[5] = 0.0;
            tau = dp
                .run_cycle(&CycleInputs {
                    wind: Some(wind),
                    ..CycleInputs::state(Some(&s), k * NS)
                })
                .telemetry
                .tau_demanded;
        }
        tau
    };
    // The independent number: the model's load for the hull at rest in that wind.
    let load = plant.wind.load(0.0, -20.0);
    assert!(load[1] > 50e3, "{load:?}");
    let with = run(1.0, 0);
    let without = run(0.0, 0);
    let stale = run(1.0, 2_000_000_000);
    assert!(
        (with[1] - without[1] + load[1]).abs() < 0.02 * load[1],
        "{with:?} vs {without:?}, load {load:?}"
    );
    assert!(
        (stale[1] - without[1]).abs() < 1.0,
        "a 2 s old wind is not fed forward: {stale:?}"
    );
}
