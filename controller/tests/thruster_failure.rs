//! A thruster the feedback reports failed is deselected: the alarm latches, the command names
//! it and asks it for nothing (down at its thrust rate), the others take its share; it comes
//! back only when its fault has cleared and the operator resets the alarms.

use controller::dp::CycleInputs;

mod common;

use std::path::Path;

use controller::allocation::ThrusterGeometry;
use controller::dp::{alarm, CycleOutput, DpController};
use controller::params::ControllerParams;
use shared_types::config::VesselConfig;
use shared_types::{
    command_flags, feedback_flags, validity, Setpoint, SetpointMode, ThrusterFeedback, VesselState,
};

const H: f64 = 0.1;
const NS_PER_CYCLE: u64 = 100_000_000;
/// T1, the bow tunnel: without it T2 (forward) and T3 (aft) still span sway and yaw.
const T1: usize = 0;
/// T2, the forward azimuth.
const T2: usize = 1;

struct Run {
    dp: DpController,
    vessel: VesselConfig,
    cycle: u64,
    /// The last cycle's feedback, consumed by the next.
    feedback: Option<ThrusterFeedback>,
    /// System flags the feedback carries besides ENABLED.
    system_flags: u32,
}

impl Run {
    fn new() -> Self {
        let vessel = VesselConfig::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../config/vessels/shuttle_tanker.toml"),
        )
        .unwrap();
        let g = ThrusterGeometry::from_vessel(&vessel).unwrap();
        let dp = DpController::new(
            g.clone(),
            ControllerParams::defaults(&g),
            H,
            true,
            common::observer_model(&vessel),
        )
        .unwrap();
        Self {
            dp,
            vessel,
            cycle: 0,
            feedback: None,
            system_flags: 0,
        }
    }

    /// One cycle with the vessel held a little off its setpoint, then feedback delivering the
    /// command, with `faults` (bit i = thruster i) reported failed.
    fn cycle(&mut self, faults: u32) -> CycleOutput {
        self.cycle += 1;
        let now = self.cycle * NS_PER_CYCLE;
        let mut s = VesselState {
            eta: [1.0, -4.0, 0.0, 0.0, 0.0, 0.02],
            validity: validity::POSITION | validity::ATTITUDE,
            ..Default::default()
        };
        s.header.host_time_ns = now;
        s.header.vessel_time_s = self.cycle as f64 * H;
        // Hold the origin from the first cycle; the feedback of a cycle is the next one's input.
        let hold = Setpoint {
            mode: SetpointMode::PositionHold as u32,
            ..Default::default()
        };
        let out = self.dp.run_cycle(&CycleInputs {
            setpoint: (self.cycle == 1).then_some(&hold),
            feedback: self.feedback.as_ref(),
            ..CycleInputs::state(Some(&s), now)
        });
        let c = out.command;
        let mut fb = ThrusterFeedback {
            thruster_count: c.thruster_count,
            flags: feedback_flags::ENABLED | self.system_flags,
            commanded_thrust_n: c.thrust_n,
            commanded_azimuth_rad: c.azimuth_rad,
            thrust_n: c.thrust_n,
            azimuth_rad: c.azimuth_rad,
            ..Default::default()
        };
        for i in 0..c.thruster_count as usize {
            if faults & (1 << i) != 0 {
                fb.flags |= feedback_flags::THRUSTER_FAULT | feedback_flags::thruster_fault(i);
                fb.thrust_n[i] = 0.0;
            }
        }
        fb.header.host_time_ns = now;
        self.feedback = Some(fb);
        out
    }

    /// B(α)u of a command, from the vessel file's thruster positions.
    fn force(&self, out: &CycleOutput) -> [f64; 3] {
        let mut f = [0.0; 3];
        for (i, t) in self.vessel.thrusters.iter().enumerate() {
            let c = shared_types::thrust::configuration_column(
                t.x_m,
                t.y_m,
                out.command.azimuth_rad[i],
            );
            for k in 0..3 {
                f[k] += c[k] * out.command.thrust_n[i];
            }
        }
        f
    }
}

#[test]
fn a_failed_thruster_is_deselected_and_the_others_take_its_share() {
    let mut run = Run::new();
    let mut t1_max = 0.0f64;
    for _ in 0..100 {
        let out = run.cycle(0);
        t1_max = t1_max.max(out.command.thrust_n[T1].abs());
        assert_eq!(command_flags::deselected_thrusters(out.command.flags), 0);
    }
    assert!(t1_max > 5e3, "T1 works while healthy: {t1_max} N");
    assert_eq!(run.dp.alarms() & alarm::THRUSTER_DESELECTED, 0);

    // T1 fails (the feedback after this cycle says so): deselected on the next cycle, its
    // thrust down at its rate, never a jump.
    let rate = run.vessel.thrusters[T1].thrust_rate_n_per_s * H;
    let before = run.cycle(1 << T1);
    assert_eq!(run.dp.deselected_thrusters(), 0);
    let mut previous = run.cycle(1 << T1).command.thrust_n[T1];
    assert!((previous - before.command.thrust_n[T1]).abs() <= rate + 1.0);
    assert_eq!(run.dp.deselected_thrusters(), 1 << T1);
    assert_ne!(run.dp.alarms() & alarm::THRUSTER_DESELECTED, 0);
    let mut last = None;
    for _ in 0..200 {
        let out = run.cycle(1 << T1);
        assert_eq!(
            command_flags::deselected_thrusters(out.command.flags),
            1 << T1
        );
        let u = out.command.thrust_n[T1];
        assert!((u - previous).abs() <= rate + 1.0, "{previous} -> {u} N");
        previous = u;
        last = Some(out);
    }
    let out = last.unwrap();
    assert!(
        out.command.thrust_n[T1].abs() < 1.0,
        "T1 asked for {previous} N"
    );
    // The others deliver what the controller demands.
    let (force, demanded) = (run.force(&out), out.telemetry.tau_demanded);
    let floor = [2e3, 2e3, 1e5];
    for k in 0..3 {
        assert!(
            (force[k] - demanded[k]).abs() < 0.05 * demanded[k].abs() + floor[k],
            "B(α)u = {force:?} for τ = {demanded:?}"
        );
    }
    assert!(demanded[1].abs() > 5e3, "a real sway demand: {demanded:?}");

    // A reset while T1 is still failed keeps it out, and the alarm latches again.
    run.dp.reset_alarms();
    assert_eq!(run.dp.deselected_thrusters(), 1 << T1);
    assert_ne!(run.dp.alarms() & alarm::THRUSTER_DESELECTED, 0);
    // Its fault clears: still out until the operator resets.
    run.cycle(0);
    for _ in 0..10 {
        let out = run.cycle(0);
        assert!(out.command.thrust_n[T1].abs() < 1.0);
    }
    assert_eq!(run.dp.deselected_thrusters(), 1 << T1);
    run.dp.reset_alarms();
    assert_eq!(run.dp.deselected_thrusters(), 0);
    assert_eq!(run.dp.alarms() & alarm::THRUSTER_DESELECTED, 0);
    let mut back = 0.0f64;
    for _ in 0..100 {
        let out = run.cycle(0);
        assert_eq!(command_flags::deselected_thrusters(out.command.flags), 0);
        back = back.max(out.command.thrust_n[T1].abs());
    }
    assert!(back > 5e3, "T1 takes thrust again: {back} N");
}

#[test]
fn the_capacity_with_a_thruster_deselected_is_the_single_failure_capacity() {
    let mut run = Run::new();
    let intact = run.dp.capacity();
    run.cycle(1 << T2);
    run.cycle(1 << T2);
    let without = run.dp.capacity();
    // Surge without T2: T3 and T4 at full thrust ahead, 275 + 480 kN (the vessel file), where
    // intact it is T2 + T3 + T4, 1030 kN.
    assert!((intact[0] - 1030e3).abs() < 0.01 * 1030e3, "{intact:?}");
    assert!((without[0] - 755e3).abs() < 0.01 * 755e3, "{without:?}");
    for k in 0..3 {
        assert!(without[k] <= intact[k] + 1e-6, "{without:?} vs {intact:?}");
    }
}

#[test]
fn contradictory_plc_status_in_the_feedback_raises_its_alarm() {
    let mut run = Run::new();
    for _ in 0..20 {
        run.cycle(0);
    }
    assert_eq!(run.dp.alarms() & alarm::PLC_STATUS_INCONSISTENT, 0);
    run.system_flags = feedback_flags::PLC_STATUS_INCONSISTENT;
    run.cycle(0);
    run.cycle(0);
    assert_ne!(run.dp.alarms() & alarm::PLC_STATUS_INCONSISTENT, 0);
    assert!(alarm::describe(run.dp.alarms()).contains("PLC status bits contradict each other"));
}
