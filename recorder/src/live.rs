//! Every topic of a running set, drained into one sink: the recorder process writes them to
//! MCAP, the live console sends them to a viewer. Both see the same topics in the same order.

use shared_types::ipc::{
    IpcError, IpcNode, TopicSubscriber, ZeroCopySend, CONTROLLER_CYCLE_INPUTS,
    CONTROLLER_TELEMETRY, ENVIRONMENT_TRUTH, LOOP_HEALTH, PARAMETER_CHANGE, SETPOINT_RECEIVED,
    STATE_ESTIMATE, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE,
};

use crate::json::Recordable;

/// Where drained messages go.
pub trait MessageSink {
    type Error;
    fn message<T: Recordable>(&mut self, m: &T) -> Result<(), Self::Error>;
}

/// A drain failed: reading shared memory, or the sink.
#[derive(Debug, thiserror::Error)]
pub enum DrainError<E: std::error::Error + 'static> {
    #[error(transparent)]
    Ipc(#[from] IpcError),
    #[error(transparent)]
    Sink(E),
}

/// One subscriber per topic of the set.
pub struct LiveTopics {
    states: TopicSubscriber<shared_types::VesselState>,
    commands: TopicSubscriber<shared_types::ThrustCommand>,
    feedback: TopicSubscriber<shared_types::ThrusterFeedback>,
    setpoints: TopicSubscriber<shared_types::Setpoint>,
    telemetry: TopicSubscriber<shared_types::ControllerTelemetry>,
    estimates: TopicSubscriber<shared_types::StateEstimate>,
    truth: TopicSubscriber<shared_types::EnvironmentTruth>,
    health: TopicSubscriber<shared_types::LoopHealth>,
    cycle_inputs: TopicSubscriber<shared_types::ControllerCycleInputs>,
    parameter_changes: TopicSubscriber<shared_types::ParameterChange>,
}

fn drain<T: Recordable + std::fmt::Debug + ZeroCopySend, S: MessageSink>(
    sub: &mut TopicSubscriber<T>,
    sink: &mut S,
) -> Result<(), DrainError<S::Error>>
where
    S::Error: std::error::Error + 'static,
{
    let mut result = Ok(());
    sub.drain(|m| {
        if result.is_ok() {
            result = sink.message(m);
        }
    })?;
    result.map_err(DrainError::Sink)
}

impl LiveTopics {
    pub fn open(node: &IpcNode) -> Result<Self, IpcError> {
        Ok(Self {
            states: VESSEL_STATE.subscriber(node)?,
            commands: THRUST_COMMAND.subscriber(node)?,
            feedback: THRUSTER_FEEDBACK.subscriber(node)?,
            setpoints: SETPOINT_RECEIVED.subscriber(node)?,
            telemetry: CONTROLLER_TELEMETRY.subscriber(node)?,
            estimates: STATE_ESTIMATE.subscriber(node)?,
            truth: ENVIRONMENT_TRUTH.subscriber(node)?,
            health: LOOP_HEALTH.subscriber(node)?,
            cycle_inputs: CONTROLLER_CYCLE_INPUTS.subscriber(node)?,
            parameter_changes: PARAMETER_CHANGE.subscriber(node)?,
        })
    }

    /// Everything that arrived since the last drain, topic by topic (parameter changes and
    /// setpoints first: a replay applies them before the cycle they precede).
    pub fn drain_into<S: MessageSink>(&mut self, sink: &mut S) -> Result<(), DrainError<S::Error>>
    where
        S::Error: std::error::Error + 'static,
    {
        drain(&mut self.parameter_changes, sink)?;
        drain(&mut self.setpoints, sink)?;
        drain(&mut self.states, sink)?;
        drain(&mut self.commands, sink)?;
        drain(&mut self.feedback, sink)?;
        drain(&mut self.telemetry, sink)?;
        drain(&mut self.estimates, sink)?;
        drain(&mut self.truth, sink)?;
        drain(&mut self.cycle_inputs, sink)?;
        drain(&mut self.health, sink)
    }
}
