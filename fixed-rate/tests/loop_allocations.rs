//! Loop code allocates nothing after start-up (docs/realtime.md), through real shared memory: a
//! publisher's every publish (iceoryx2's loan, write, send and event notification), a
//! subscriber's every read, and a module run by the runtime that does both each cycle. Counted
//! by the project's counting allocator, installed here as in every process binary.

use std::time::Duration;

use fixed_rate::alloc_counter::{thread_allocations, CountingAllocator};
use fixed_rate::{Flow, LoopOptions, Task, Tick};
use shared_types::ipc::{self, IpcError, TopicPublisher, TopicSubscriber};
use shared_types::{ThrustCommand, VesselState};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn node(name: &str) -> ipc::IpcNode {
    let prefix = format!("hf_alloc_{name}_{}_", std::process::id());
    ipc::create_node(name, &ipc::config_for_prefix(&prefix).unwrap()).unwrap()
}

#[test]
fn publishing_and_reading_allocate_nothing_once_connected() {
    let node = node("pubsub");
    let mut states = ipc::VESSEL_STATE.publisher(&node).unwrap();
    let mut reader = ipc::VESSEL_STATE.subscriber(&node).unwrap();
    // The first publish connects the subscriber (that allocates, once).
    states.publish(VesselState::default()).unwrap();
    reader.latest().unwrap();
    let before = thread_allocations();
    for i in 0..1000 {
        let mut s = VesselState::default();
        s.header.vessel_time_s = i as f64;
        states.publish(s).unwrap();
        if i % 3 == 0 {
            assert!(reader.latest().unwrap().is_some());
        }
    }
    assert_eq!(
        thread_allocations() - before,
        0,
        "1000 publishes and 334 reads allocated"
    );
}

/// Reads states, publishes a command per cycle.
struct Relay {
    states: TopicSubscriber<VesselState>,
    commands: TopicPublisher<ThrustCommand>,
    source: TopicPublisher<VesselState>,
    cycles: u64,
}

impl Task for Relay {
    type Error = IpcError;
    fn run_cycle(&mut self, tick: &Tick) -> Result<Flow, IpcError> {
        self.source.publish(VesselState::default())?;
        if let Some(s) = self.states.latest()? {
            let mut c = ThrustCommand::default();
            c.header.vessel_time_s = s.header.vessel_time_s;
            self.commands.publish(c)?;
        }
        self.cycles = tick.cycle;
        Ok(if tick.cycle >= 200 {
            Flow::Stop
        } else {
            Flow::Continue
        })
    }
}

#[test]
fn a_module_that_reads_and_publishes_every_cycle_allocates_nothing_in_its_cycles() {
    let node = node("relay");
    let mut relay = Relay {
        states: ipc::VESSEL_STATE.subscriber(&node).unwrap(),
        commands: ipc::THRUST_COMMAND.publisher(&node).unwrap(),
        source: ipc::VESSEL_STATE.publisher(&node).unwrap(),
        cycles: 0,
    };
    let _command_reader = ipc::THRUST_COMMAND.subscriber(&node).unwrap();
    // Connected before the loop starts, as a process's setup does.
    relay.source.publish(VesselState::default()).unwrap();
    relay.states.latest().unwrap();
    relay.commands.publish(ThrustCommand::default()).unwrap();
    let options = LoopOptions::plain("relay", Duration::from_millis(1));
    let finished = fixed_rate::run(
        &options,
        &mut relay,
        ipc::LOOP_HEALTH.publisher(&node).unwrap(),
    )
    .unwrap();
    assert!(finished.outcome.is_ok());
    assert_eq!(relay.cycles, 200);
    // The first cycles publish loop health for the first time, which connects it; after
    // that, nothing.
    assert_eq!(
        finished.summary.allocations.map(|(total, _)| total),
        Some(0),
        "{}",
        finished.summary
    );
}
