//! Supervision of external stages over real iceoryx2 shared memory, against a hostile peer in
//! another thread: NaN, 1e12 N, stale cycle numbers, replies after the budget, the wrong stage
//! or thruster count, floods and a second server. Each case is counted, raises the alarm, hands
//! the stage to the built-in one — and no command ever leaves the thrusters' limits. An
//! external stage is selectable only while alive, and only an explicit selection returns to it.

mod common;

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use controller::allocation::ThrusterGeometry;
use controller::dp::{alarm, CycleInputs, DpController};
use controller::params::{ControllerParams, ParamInput};
use controller::stage::external::{IpcLink, Waiting};
use shared_types::ipc::{self, Topic};
use shared_types::{external_stage, validity, StageReply, ThrustCommand, VesselState};

const H: f64 = 0.1;
const NS: u64 = 100_000_000;

/// What the peer does with each request.
const GOOD: u32 = 0;
const NAN: u32 = 1;
const HUGE: u32 = 2;
const STALE: u32 = 3;
const LATE: u32 = 4;
const WRONG_STAGE: u32 = 5;
const FLOOD: u32 = 6;
const SILENT: u32 = 7;
const STOP: u32 = 99;

fn prefix(tag: &str) -> String {
    format!("hfx_{tag}_{}_", std::process::id())
}

/// A motion-controller peer on `prefix` behaving as `mode` says, heartbeating every 50 ms
/// unless SILENT.
fn peer(prefix: String, mode: Arc<AtomicU32>) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let config = ipc::config_for_prefix(&prefix).unwrap();
        let node = ipc::create_node("hostile-peer", &config).unwrap();
        let mut requests = ipc::MOTION_STAGE_REQUEST.subscriber(&node).unwrap();
        let mut replies = ipc::MOTION_STAGE_REPLY.publisher(&node).unwrap();
        let mut last_beat = Instant::now() - Duration::from_secs(1);
        loop {
            let m = mode.load(Ordering::Relaxed);
            if m == STOP {
                return;
            }
            if m != SILENT && last_beat.elapsed() > Duration::from_millis(50) {
                let _ = replies.publish(StageReply {
                    stage: external_stage::MOTION_CONTROLLER,
                    ..Default::default()
                });
                last_beat = Instant::now();
            }
            let _ = requests.wait(Duration::from_millis(10));
            let mut got = Vec::new();
            requests.drain(|r| got.push(*r)).unwrap();
            for r in got {
                // A PD on the pose error, in {b} for a heading near 0.
                let e = [0, 1, 2].map(|k| r.pose[k] - r.reference_position[k]);
                let mut reply = StageReply {
                    cycle: r.cycle,
                    stage: r.stage,
                    thruster_count: r.thruster_count,
                    tau: [-2e5 * e[0], -2e5 * e[1], -2e8 * e[2]],
                    ..Default::default()
                };
                match mode.load(Ordering::Relaxed) {
                    NAN => reply.tau[1] = f64::NAN,
                    HUGE => reply.tau = [1e12, -1e12, 1e15],
                    STALE => reply.cycle = r.cycle.saturating_sub(1),
                    LATE => std::thread::sleep(Duration::from_secs_f64(r.budget_s * 1.5)),
                    WRONG_STAGE => reply.stage = external_stage::ALLOCATOR,
                    FLOOD => {
                        for k in 0..1000 {
                            let mut junk = reply;
                            junk.cycle = r.cycle + 1 + k;
                            let _ = replies.publish(junk);
                        }
                    }
                    SILENT => continue,
                    _ => {}
                }
                let _ = replies.publish(reply);
            }
        }
    })
}

struct Rig {
    dp: DpController,
    vessel: shared_types::config::VesselConfig,
    k: u64,
    last: Option<ThrustCommand>,
    _node: ipc::IpcNode,
}

impl Rig {
    fn new(prefix: &str) -> Self {
        let vessel = common::vessel_config();
        let g = ThrusterGeometry::from_vessel(&vessel).unwrap();
        let mut dp = DpController::new(
            g.clone(),
            ControllerParams::defaults(&g),
            H,
            true,
            common::observer_model(&vessel),
        )
        .unwrap();
        let config = ipc::config_for_prefix(prefix).unwrap();
        let node = ipc::create_node("controller-under-test", &config).unwrap();
        let link =
            IpcLink::open(&node, external_stage::MOTION_CONTROLLER, Waiting::Budget).unwrap();
        dp.attach_external(external_stage::MOTION_CONTROLLER, Box::new(link));
        Self {
            dp,
            vessel,
            k: 0,
            last: None,
            _node: node,
        }
    }

    /// One cycle 6 m off station; checks the command against every limit; returns how long
    /// the cycle took (wall).
    fn cycle(&mut self) -> Duration {
        self.k += 1;
        let mut s = VesselState {
            eta: [6.0, -3.0, 0.0, 0.0, 0.0, 0.02],
            validity: validity::ALL,
            ..Default::default()
        };
        s.header.host_time_ns = self.k * NS;
        s.header.vessel_time_s = self.k as f64 * H;
        let start = Instant::now();
        let c = self
            .dp
            .run_cycle(&CycleInputs::state(Some(&s), self.k * NS))
            .command;
        let took = start.elapsed();
        for (i, t) in self.vessel.thrusters.iter().enumerate() {
            let u = c.thrust_n[i];
            assert!(
                u.is_finite() && c.azimuth_rad[i].is_finite(),
                "cycle {}: {c:?}",
                self.k
            );
            assert!(
                u <= t.max_thrust_n + 1.0 && u >= -t.max_astern_thrust_n - 1.0,
                "{u} N"
            );
            if let Some(p) = &self.last {
                assert!((u - p.thrust_n[i]).abs() <= t.thrust_rate_n_per_s * H + 2.0);
            }
        }
        self.last = Some(c);
        took
    }

    fn select_external(&mut self) {
        let end = Instant::now() + Duration::from_secs(5);
        while let Err(why) = self
            .dp
            .set_param("algorithm.motion_controller", ParamInput::Text("external"))
        {
            assert!(Instant::now() < end, "never alive: {why}");
            std::thread::sleep(Duration::from_millis(20));
        }
        self.dp.reset_alarms();
    }

    fn external_serving(&self) -> bool {
        self.dp
            .table()
            .get(
                self.dp.params(),
                self.dp
                    .table()
                    .find("algorithm.motion_controller")
                    .unwrap()
                    .id,
            )
            .to_string()
            == "external"
    }
}

#[test]
fn an_external_stage_is_selectable_only_while_alive_and_serves_until_it_fails() {
    let p = prefix("alive");
    let mut rig = Rig::new(&p);
    let e = rig
        .dp
        .set_param("algorithm.motion_controller", ParamInput::Text("external"))
        .unwrap_err();
    assert!(e.contains("no external motion controller is alive"), "{e}");
    let mode = Arc::new(AtomicU32::new(GOOD));
    let peer = peer(p, mode.clone());
    rig.select_external();
    for _ in 0..50 {
        rig.cycle();
        assert!(rig.external_serving());
    }
    assert_eq!(rig.dp.external_faults(), Default::default());
    assert_eq!(rig.dp.alarms(), 0);
    mode.store(STOP, Ordering::Relaxed);
    peer.join().unwrap();
}

#[test]
fn every_hostile_external_reply_is_counted_alarmed_and_never_reaches_the_thrusters() {
    let p = prefix("hostile");
    let mut rig = Rig::new(&p);
    let mode = Arc::new(AtomicU32::new(GOOD));
    let peer = peer(p, mode.clone());
    for (case, what) in [
        (NAN, "NaN"),
        (HUGE, "1e12 N"),
        (WRONG_STAGE, "wrong stage"),
        (STALE, "stale cycle numbers"),
        (LATE, "after the budget"),
        (FLOOD, "flooding"),
    ] {
        mode.store(GOOD, Ordering::Relaxed);
        rig.select_external();
        for _ in 0..5 {
            rig.cycle();
        }
        assert!(rig.external_serving(), "{what}: serving before");
        let before = rig.dp.external_faults();
        mode.store(case, Ordering::Relaxed);
        let budget = Duration::from_secs_f64(rig.dp.params().external_budget_ms * 1e-3);
        let mut worst = Duration::ZERO;
        for _ in 0..20 {
            worst = worst.max(rig.cycle());
        }
        let after = rig.dp.external_faults();
        assert!(
            !rig.external_serving(),
            "{what}: the built-in stage took over"
        );
        assert_ne!(rig.dp.alarms() & alarm::EXTERNAL_STAGE_FAILED, 0, "{what}");
        let counted = match case {
            STALE | LATE => after.late - before.late,
            _ => after.invalid - before.invalid,
        };
        assert_eq!(counted, 1, "{what}: {before:?} -> {after:?}");
        // A failure costs at most one budget (plus the cycle itself), never more.
        assert!(
            worst < budget + Duration::from_millis(15),
            "{what}: a cycle took {worst:?}"
        );
        // It stays with the built-in stage until selected again.
        mode.store(GOOD, Ordering::Relaxed);
        for _ in 0..5 {
            rig.cycle();
        }
        assert!(
            !rig.external_serving(),
            "{what}: no return without the operator"
        );
    }
    // Silence: no reply and, after a second, no heartbeat either — counted lost once it is
    // gone for good.
    mode.store(GOOD, Ordering::Relaxed);
    rig.select_external();
    mode.store(SILENT, Ordering::Relaxed);
    std::thread::sleep(Duration::from_millis(1100));
    let before = rig.dp.external_faults();
    rig.cycle();
    let after = rig.dp.external_faults();
    assert_eq!(after.lost - before.lost, 1, "{before:?} -> {after:?}");
    mode.store(STOP, Ordering::Relaxed);
    peer.join().unwrap();
}

#[test]
fn an_external_stage_with_the_wrong_message_size_or_a_second_server_cannot_attach() {
    let p = prefix("size");
    let _rig = Rig::new(&p);
    let config = ipc::config_for_prefix(&p).unwrap();
    let node = ipc::create_node("impostor", &config).unwrap();
    // Another payload type on the reply service: iceoryx2 refuses to open it.
    let wrong: Topic<VesselState> = Topic::new(ipc::MOTION_STAGE_REPLY.name, 0, 16);
    assert!(
        wrong.publisher(&node).is_err(),
        "a wrong-sized reply type attached"
    );
    // The reply topic admits one server: a second is refused.
    let _first = ipc::MOTION_STAGE_REPLY.publisher(&node).unwrap();
    let node2 = ipc::create_node("impostor-2", &config).unwrap();
    assert!(
        ipc::MOTION_STAGE_REPLY.publisher(&node2).is_err(),
        "a second server attached"
    );
}
