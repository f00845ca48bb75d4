//! The safety layer after every stage: a plug-in motion controller or allocator that returns
//! NaN, absurd thrust or steps beyond a thruster's rate never reaches the thrusters — the cycle
//! holds or clamps, counts it and latches the alarm "stage output invalid" — while the built-in
//! stages pass through it untouched.

mod common;

use controller::allocation::{Actuation, ThrusterGeometry};
use controller::dp::{alarm, CycleInputs, DpController};
use controller::params::{ParamInput, ParamTable};
use controller::stage::{
    AllocationInput, AllocationPlugin, AllocationStage, MotionControlPlugin, MotionControlStage,
    MotionInput, Reference, ReferenceInput, ReferencePlugin, ReferenceStage, Registry, StageParam,
    StageSetup,
};
use shared_types::config::VesselConfig;
use shared_types::{validity, ThrustCommand, VesselState};

const H: f64 = 0.1;
const NS: u64 = 100_000_000;

/// How a hostile stage misbehaves (its parameter `mode`).
const NAN: f64 = 0.0;
const HUGE: f64 = 1.0;
const JUMP: f64 = 2.0;
// Mode 3 (the default): behaves.

const MODE: &[StageParam] = &[StageParam {
    name: "mode",
    unit: "-",
    min: 0.0,
    max: 3.0,
    default: 3.0, // behaves
    description: "0 NaN, 1 1e12, 2 jumps beyond the rates, 3 behaves",
}];

struct HostileMotion;

impl MotionControlPlugin for HostileMotion {
    const NAME: &'static str = "hostile-motion";
    const DESCRIPTION: &'static str = "returns what its mode says";
    const PARAMS: &'static [StageParam] = MODE;
    fn configure(_: &StageSetup<'_>) -> Self {
        Self
    }
}

impl MotionControlStage for HostileMotion {
    fn activate(&mut self) {}
    fn update(&mut self, input: &MotionInput<'_>, p: &[f64]) -> [f64; 3] {
        match p[0] {
            NAN => [f64::NAN, 0.0, 0.0],
            HUGE => [1e12, -1e12, 1e15],
            _ => [0, 1, 2].map(|k| -1e5 * (input.pose[k] - input.reference_position[k])),
        }
    }
}

struct HostileAllocator;

impl AllocationPlugin for HostileAllocator {
    const NAME: &'static str = "hostile-allocator";
    const DESCRIPTION: &'static str = "returns what its mode says";
    const PARAMS: &'static [StageParam] = MODE;
    fn configure(_: &StageSetup<'_>) -> Self {
        Self
    }
}

impl AllocationStage for HostileAllocator {
    fn activate(&mut self, _: &Actuation) {}
    fn update(&mut self, input: &AllocationInput<'_>, p: &[f64]) -> Actuation {
        let mut a = *input.previous;
        for i in 0..a.count {
            match p[0] {
                NAN => a.thrust_n[i] = f64::NAN,
                HUGE => {
                    a.thrust_n[i] = 1e12;
                    a.azimuth_rad[i] = 3.0;
                }
                JUMP => {
                    // Full thrust at once, and the azimuth half a turn away.
                    a.thrust_n[i] = input.thrusters[i].max_thrust_n;
                    a.azimuth_rad[i] += std::f64::consts::PI * 0.9;
                }
                _ => {}
            }
        }
        a
    }
}

/// A reference that moves north 0.1 m a cycle from where it was activated (NaN in mode 0).
struct Ramp {
    at: [f64; 3],
}

impl ReferencePlugin for Ramp {
    const NAME: &'static str = "ramp";
    const DESCRIPTION: &'static str = "0.1 m north per cycle";
    const PARAMS: &'static [StageParam] = MODE;
    fn configure(_: &StageSetup<'_>) -> Self {
        Self { at: [0.0; 3] }
    }
}

impl ReferenceStage for Ramp {
    fn activate(&mut self, pose: [f64; 3]) {
        self.at = pose;
    }
    fn update(&mut self, _: &ReferenceInput<'_>, p: &[f64]) -> Reference {
        self.at[0] += 0.1;
        Reference {
            position: if p[0] == NAN { [f64::NAN; 3] } else { self.at },
            ..Default::default()
        }
    }
}

fn registry() -> &'static Registry {
    let mut r = Registry::builtin();
    r.add_motion_controller::<HostileMotion>().unwrap();
    r.add_allocator::<HostileAllocator>().unwrap();
    r.add_reference_filter::<Ramp>().unwrap();
    Box::leak(Box::new(r))
}

fn controller(reg: &'static Registry) -> (DpController, VesselConfig) {
    let v = common::vessel_config();
    let g = ThrusterGeometry::from_vessel(&v).unwrap();
    let model = common::observer_model(&v);
    let params = ParamTable::with_registry(&g, model.inertia, reg).defaults();
    (
        DpController::with_registry(g, params, H, true, model, reg).unwrap(),
        v,
    )
}

fn state(k: u64) -> VesselState {
    // 8 m off the first position after a while: the controller works hard.
    let x = if k > 20 { 8.0 } else { 0.0 };
    let mut s = VesselState {
        eta: [x, -x / 2.0, 0.0, 0.0, 0.0, 0.05],
        validity: validity::ALL,
        ..Default::default()
    };
    s.header.host_time_ns = k * NS;
    s.header.vessel_time_s = k as f64 * H;
    s
}

/// Every thruster within its rating and within one step's rate and slew of `previous`.
fn assert_within_limits(c: &ThrustCommand, previous: &ThrustCommand, v: &VesselConfig, what: &str) {
    for (i, t) in v.thrusters.iter().enumerate() {
        let (u, a) = (c.thrust_n[i], c.azimuth_rad[i]);
        assert!(
            u.is_finite() && a.is_finite(),
            "{what}: thruster {i}: {u} N at {a} rad"
        );
        assert!(
            u <= t.max_thrust_n + 1.0 && u >= -t.max_astern_thrust_n - 1.0,
            "{what}: thruster {i}: {u} N"
        );
        let du = (u - previous.thrust_n[i]).abs();
        assert!(
            du <= t.thrust_rate_n_per_s * H + 2.0,
            "{what}: thruster {i}: step {du} N"
        );
        let da = shared_types::frames::wrap_to_pi(a - previous.azimuth_rad[i]).abs();
        assert!(
            da <= t.slew_rate_rad_per_s * H + 1e-3,
            "{what}: thruster {i}: slew {da} rad"
        );
    }
}

/// Runs `cycles` cycles; returns whether the safety layer alarmed.
fn run(dp: &mut DpController, v: &VesselConfig, from: u64, cycles: u64, what: &str) -> bool {
    let mut previous = None::<ThrustCommand>;
    for k in from..from + cycles {
        let s = state(k);
        let out = dp.run_cycle(&CycleInputs::state(Some(&s), k * NS));
        if let Some(p) = &previous {
            assert_within_limits(&out.command, p, v, what);
        }
        previous = Some(out.command);
    }
    dp.alarms() & alarm::STAGE_OUTPUT_INVALID != 0
}

#[test]
fn the_builtin_stages_pass_the_safety_layer_untouched() {
    let (mut dp, v) = controller(registry());
    for allocator in ["qp", "power-cone", "pseudo-inverse"] {
        dp.set_param("algorithm.allocator", ParamInput::Text(allocator))
            .unwrap();
        assert!(
            !run(&mut dp, &v, 0, 300, allocator),
            "{allocator}: {:?}",
            dp.stage_faults()
        );
    }
    assert_eq!(dp.stage_faults(), Default::default());
}

#[test]
fn a_motion_controller_returning_nan_or_absurd_force_never_reaches_the_thrusters() {
    let reg = registry();
    let (mut dp, v) = controller(reg);
    dp.set_param(
        "algorithm.motion_controller",
        ParamInput::Text("hostile-motion"),
    )
    .unwrap();
    assert!(
        !run(&mut dp, &v, 0, 50, "behaving"),
        "{:?}",
        dp.stage_faults()
    );

    dp.set_param("hostile-motion.mode", ParamInput::Number(NAN))
        .unwrap();
    let before = dp
        .run_cycle(&CycleInputs::state(Some(&state(50)), 50 * NS))
        .command;
    assert!(run(&mut dp, &v, 51, 50, "NaN demand"));
    let held = dp
        .run_cycle(&CycleInputs::state(Some(&state(101)), 101 * NS))
        .command;
    assert_eq!(
        held.thrust_n, before.thrust_n,
        "a NaN demand holds the command"
    );
    assert!(
        dp.stage_faults().invalid_demand >= 50,
        "{:?}",
        dp.stage_faults()
    );

    // 1e12 N is finite: the allocators saturate it within every limit (no fault, no NaN),
    // with each allocator.
    dp.reset_alarms();
    dp.set_param("hostile-motion.mode", ParamInput::Number(HUGE))
        .unwrap();
    for allocator in ["qp", "pseudo-inverse", "hostile-allocator"] {
        dp.set_param("algorithm.allocator", ParamInput::Text(allocator))
            .unwrap();
        run(&mut dp, &v, 102, 100, allocator);
    }
    assert!(alarm::describe(alarm::STAGE_OUTPUT_INVALID).contains("stage output invalid"));
}

#[test]
fn an_allocator_returning_nan_absurd_or_too_fast_commands_is_held_or_clamped_and_alarmed() {
    let reg = registry();
    for (mode, what) in [(NAN, "NaN"), (HUGE, "1e12 N"), (JUMP, "beyond the rates")] {
        let (mut dp, v) = controller(reg);
        // Some cycles of the built-in allocator first, so the thrusters are working.
        assert!(!run(&mut dp, &v, 0, 40, "qp"));
        dp.set_param("algorithm.allocator", ParamInput::Text("hostile-allocator"))
            .unwrap();
        dp.set_param("hostile-allocator.mode", ParamInput::Number(mode))
            .unwrap();
        assert!(run(&mut dp, &v, 40, 60, what), "{what}: no alarm");
        let f = dp.stage_faults();
        if mode == NAN {
            assert!(
                f.invalid_command >= 60 && f.clamped_command == 0,
                "{what}: {f:?}"
            );
        } else {
            assert!(
                f.clamped_command >= 60 && f.invalid_command == 0,
                "{what}: {f:?}"
            );
        }
        // Back to the built-in allocator: it continues from what was commanded.
        dp.set_param("algorithm.allocator", ParamInput::Text("qp"))
            .unwrap();
        dp.reset_alarms();
        assert!(!run(&mut dp, &v, 100, 100, "qp again"), "{what}");
    }
}

#[test]
fn a_plugin_reference_filter_drives_the_reference_and_its_nan_is_never_used() {
    let (mut dp, v) = controller(registry());
    run(&mut dp, &v, 0, 30, "third-order");
    dp.set_param("algorithm.reference_filter", ParamInput::Text("ramp"))
        .unwrap();
    let t0 = dp
        .run_cycle(&CycleInputs::state(Some(&state(30)), 30 * NS))
        .telemetry;
    assert_eq!(
        t0.reference_filter, 2,
        "the plug-in after third-order and off"
    );
    let t1 = dp
        .run_cycle(&CycleInputs::state(Some(&state(31)), 31 * NS))
        .telemetry;
    assert!(
        (t1.eta_desired[0] - t0.eta_desired[0] - 0.1).abs() < 1e-9,
        "{t0:?} {t1:?}"
    );
    assert!(!run(&mut dp, &v, 32, 20, "ramp"));
    dp.set_param("ramp.mode", ParamInput::Number(NAN)).unwrap();
    let before = dp
        .run_cycle(&CycleInputs::state(Some(&state(52)), 52 * NS))
        .telemetry;
    assert!(run(&mut dp, &v, 53, 20, "NaN reference"));
    let after = dp
        .run_cycle(&CycleInputs::state(Some(&state(73)), 73 * NS))
        .telemetry;
    assert_eq!(
        after.eta_desired, before.eta_desired,
        "a NaN reference is not taken"
    );
    assert!(after.eta_desired.iter().all(|x| x.is_finite()));
}

#[test]
fn a_plugin_with_a_bad_declaration_is_refused_at_registration() {
    struct Bad;
    impl MotionControlPlugin for Bad {
        const NAME: &'static str = "pid";
        const DESCRIPTION: &'static str = "";
        const PARAMS: &'static [StageParam] = &[];
        fn configure(_: &StageSetup<'_>) -> Self {
            Self
        }
    }
    impl MotionControlStage for Bad {
        fn activate(&mut self) {}
        fn update(&mut self, _: &MotionInput<'_>, _: &[f64]) -> [f64; 3] {
            [0.0; 3]
        }
    }
    let e = Registry::builtin()
        .add_motion_controller::<Bad>()
        .unwrap_err();
    assert!(e.to_string().contains("`pid` is taken"), "{e}");
}
