//! The pipeline under bad input: NaN, infinite, flagged-invalid and stale states never give a
//! non-finite or out-of-bounds command; a stale state is held, then thrust ramps to zero with a
//! latched alarm; good states bring control back.

use controller::dp::CycleInputs;

mod common;

use std::path::Path;

use controller::allocation::ThrusterGeometry;
use controller::dp::{alarm, DpController};
use controller::params::ControllerParams;
use shared_types::config::VesselConfig;
use shared_types::{command_flags, validity, Setpoint, SetpointMode, ThrustCommand, VesselState};

const H: f64 = 0.1;
const NS_PER_CYCLE: u64 = 100_000_000;

fn setup() -> (DpController, VesselConfig) {
    let v = VesselConfig::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
    )
    .unwrap();
    let g = ThrusterGeometry::from_vessel(&v).unwrap();
    (
        DpController::new(
            g.clone(),
            ControllerParams::defaults(&g),
            H,
            true,
            common::observer_model(&v),
        )
        .unwrap(),
        v,
    )
}

fn state(eta: [f64; 6], flags: u32, host_ns: u64) -> VesselState {
    let mut s = VesselState {
        eta,
        validity: flags,
        ..Default::default()
    };
    s.header.host_time_ns = host_ns;
    s.header.vessel_time_s = host_ns as f64 * 1e-9;
    s
}

fn assert_command_ok(c: &ThrustCommand, v: &VesselConfig) {
    assert_eq!(c.thruster_count as usize, v.thrusters.len());
    for (i, t) in v.thrusters.iter().enumerate() {
        let (u, a) = (c.thrust_n[i], c.azimuth_rad[i]);
        assert!(
            u.is_finite() && a.is_finite(),
            "thruster {i}: {u} N at {a} rad"
        );
        assert!(
            u <= t.max_thrust_n + 1e-6 && u >= -t.max_astern_thrust_n - 1e-6,
            "thruster {i}: {u} N"
        );
        assert!(a > -std::f64::consts::PI - 1e-12 && a <= std::f64::consts::PI + 1e-12);
    }
}

/// Hostile numbers: NaN, infinities, huge and ordinary values.
struct Rng(shared_types::rng::SplitMix64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn value(&mut self) -> f64 {
        match self.next() % 8 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 1e300,
            4 => -1e12,
            _ => (self.next() % 2000) as f64 / 10.0 - 100.0,
        }
    }
}

#[test]
fn garbage_states_and_setpoints_never_give_a_bad_command() {
    let (mut dp, v) = setup();
    let mut rng = Rng(shared_types::rng::SplitMix64::new(0xDEADBEEF));
    for k in 1..5000u64 {
        let now = k * NS_PER_CYCLE;
        let eta = [
            rng.value(),
            rng.value(),
            rng.value(),
            rng.value(),
            rng.value(),
            rng.value(),
        ];
        let flags = match rng.next() % 4 {
            0 => 0,
            1 => validity::ALL | validity::STALE,
            _ => validity::ALL,
        };
        // Sometimes from the far past or the future.
        let stamp = match rng.next() % 6 {
            0 => 0,
            1 => now + 10 * NS_PER_CYCLE,
            _ => now,
        };
        let sp = (k % 97 == 0).then(|| Setpoint {
            x_m: rng.value(),
            y_m: rng.value(),
            psi_rad: rng.value(),
            mode: (rng.next() % 3) as u32,
            ..Default::default()
        });
        let s = state(eta, flags, stamp);
        let out = dp.run_cycle(&CycleInputs {
            setpoint: sp.as_ref(),
            ..CycleInputs::state(Some(&s), now)
        });
        assert_command_ok(&out.command, &v);
        let t = &out.telemetry;
        assert!(t.tau_achieved.iter().all(|x| x.is_finite()));
    }
    assert_eq!(dp.alarms() & alarm::NON_FINITE_OUTPUT, 0);
    assert!(dp.rejected_setpoints() > 0);
    assert!(dp.alarms() & alarm::BAD_SETPOINT != 0);
}

#[test]
fn stale_state_holds_then_ramps_to_zero_with_a_latched_alarm() {
    let (mut dp, v) = setup();
    // Hold position 30 m away from where the vessel is, so thrust is large.
    let far = Setpoint {
        x_m: 30.0,
        y_m: 20.0,
        psi_rad: 0.0,
        mode: SetpointMode::PositionHold as u32,
        ..Default::default()
    };
    let mut now = 0;
    for k in 0..300 {
        now += NS_PER_CYCLE;
        let s = state([0.0; 6], validity::ALL, now);
        dp.run_cycle(&CycleInputs {
            setpoint: (k == 0).then_some(&far),
            ..CycleInputs::state(Some(&s), now)
        });
    }
    let last_good = dp
        .run_cycle(&CycleInputs::state(
            Some(&state([0.0; 6], validity::ALL, now + 1)),
            now + 1,
        ))
        .command;
    let total = |c: &ThrustCommand| c.thrust_n[..4].iter().map(|u| u.abs()).sum::<f64>();
    assert!(
        total(&last_good) > 50e3,
        "thrusters working: {:?}",
        last_good.thrust_n
    );
    // The state stops: the same old sample keeps being offered.
    let stale = state([0.0; 6], validity::ALL, now + 1);
    let p = dp.params().stale;
    let hold_cycles = (p.hold_s / H).round() as usize;
    let mut held = 0;
    let mut seen_ramp = false;
    let mut previous_total = f64::MAX;
    let mut before = last_good;
    let mut held_command: Option<ThrustCommand> = None;
    for k in 0..(hold_cycles + (p.ramp_down_s / H) as usize + 50) {
        now += NS_PER_CYCLE;
        let c = dp.run_cycle(&CycleInputs::state(Some(&stale), now)).command;
        assert_command_ok(&c, &v);
        // The first few cycles are still fresh (age below stale.after_s); then the last command
        // computed from a fresh state is held unchanged.
        if c.flags & command_flags::HOLDING != 0 {
            held += 1;
            let h = *held_command.get_or_insert(before);
            assert_eq!(
                &c.thrust_n[..4],
                &h.thrust_n[..4],
                "held command at cycle {k}"
            );
        }
        before = c;
        if c.flags & command_flags::RAMPING_DOWN != 0 {
            seen_ramp = true;
            assert!(total(&c) <= previous_total + 1e-6, "ramp goes down");
            assert!(c.flags & command_flags::ALARM != 0);
        }
        previous_total = total(&c);
    }
    assert!(
        (held as i64 - hold_cycles as i64).abs() <= 1,
        "held {held} cycles, expected {hold_cycles}"
    );
    assert!(seen_ramp);
    assert_eq!(previous_total, 0.0, "thrust ends at zero");
    assert!(dp.alarms() & alarm::POSITION_REFERENCE_LOST != 0);
    // Good states return: control resumes, the alarm stays latched until reset.
    let mut resumed = 0.0;
    for _ in 0..100 {
        now += NS_PER_CYCLE;
        let c = dp
            .run_cycle(&CycleInputs::state(
                Some(&state([0.0; 6], validity::ALL, now)),
                now,
            ))
            .command;
        assert_eq!(
            c.flags & (command_flags::HOLDING | command_flags::RAMPING_DOWN),
            0
        );
        resumed = total(&c);
    }
    assert!(resumed > 10e3, "control resumed: {resumed}");
    assert!(dp.alarms() & alarm::POSITION_REFERENCE_LOST != 0);
    // Telemetry says when it latched: the vessel time of the newest state then (the stale one).
    now += NS_PER_CYCLE;
    let t = dp
        .run_cycle(&CycleInputs::state(
            Some(&state([0.0; 6], validity::ALL, now)),
            now,
        ))
        .telemetry;
    let bit = alarm::POSITION_REFERENCE_LOST.trailing_zeros() as usize;
    assert_eq!(t.alarm_latched_at_s[bit], stale.header.vessel_time_s);
    let unlatched = alarm::NON_FINITE_OUTPUT.trailing_zeros() as usize;
    assert!(t.alarm_latched_at_s[unlatched].is_nan());
    dp.reset_alarms();
    assert_eq!(dp.alarms(), 0);
    now += NS_PER_CYCLE;
    let t = dp
        .run_cycle(&CycleInputs::state(
            Some(&state([0.0; 6], validity::ALL, now)),
            now,
        ))
        .telemetry;
    assert!(t.alarm_latched_at_s.iter().all(|v| v.is_nan()), "{t:?}");
}

#[test]
fn no_state_yet_means_zero_thrust() {
    let (mut dp, v) = setup();
    for k in 1..20 {
        let c = dp
            .run_cycle(&CycleInputs::state(None, k * NS_PER_CYCLE))
            .command;
        assert_command_ok(&c, &v);
        assert!(c.thrust_n.iter().all(|u| *u == 0.0));
    }
}
