//! The operator's desk: one thread that owns an [`Operator`] and carries out what the viewer
//! asks, one request at a time, in arrival order. The server's callbacks must not block, so they
//! only queue a request with its responder; the desk answers it when the controller (or the
//! gateway) has.

use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::Context;
use foxglove::websocket::service::Responder;
use foxglove::websocket::{
    AnyClient, GetParametersResponder, Parameter, ParameterValue, SetParametersResponder, Status,
};
use operator::{Operator, ParamReport};
use shared_types::{thruster_op, SetpointMode};

/// A setpoint as the viewer publishes it on [`crate::SETPOINT_TOPIC`] (JSON).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetpointRequest {
    /// North (m).
    pub x_m: f64,
    /// East (m).
    pub y_m: f64,
    /// Heading (degrees).
    pub psi_deg: f64,
    /// Standby (zero thrust) instead of position hold.
    #[serde(default)]
    pub standby: bool,
}

/// A setpoint message from the viewer that is not a [`SetpointRequest`].
#[derive(Debug, thiserror::Error)]
#[error("setpoint not understood ({0}); publish JSON like {{\"x_m\": 0, \"y_m\": 5, \"psi_deg\": 90}} (\"standby\": true for zero thrust)")]
pub struct SetpointRequestError(#[from] serde_json::Error);

/// A parameter value from the viewer that the controller cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterValueError {
    #[error("expected a number or a choice's name")]
    NotNumberOrName,
    #[error("a parameter cannot be unset")]
    Unset,
}

impl SetpointRequest {
    /// The JSON Schema the viewer's publish panel is told about.
    pub const SCHEMA: &'static str = r#"{"title":"holdfast.SetpointRequest","type":"object","additionalProperties":false,"required":["x_m","y_m","psi_deg"],"properties":{"x_m":{"type":"number","description":"north (m)"},"y_m":{"type":"number","description":"east (m)"},"psi_deg":{"type":"number","description":"heading (deg)"},"standby":{"type":"boolean","description":"zero thrust instead of position hold"}}}"#;

    /// The setpoint in `payload`: a JSON object as the advertised schema says (serde would
    /// also take the fields as an array, `[1, 2, 3]`; a viewer's schema does not).
    pub fn parse(payload: &[u8]) -> Result<Self, SetpointRequestError> {
        let value: serde_json::Value = serde_json::from_slice(payload)?;
        if !value.is_object() {
            return Err(SetpointRequestError(serde::de::Error::custom(format!(
                "a JSON object is expected, not {value}"
            ))));
        }
        Ok(serde_json::from_value(value)?)
    }
}

/// A service the desk offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServiceCall {
    /// One of [`thruster_op`]'s actions, confirmed by the PLC's status as in the CLI.
    Thrusters(u32),
    ResetAlarms,
}

impl ServiceCall {
    /// Every service: its name in the viewer and the call.
    pub const ALL: [(&'static str, ServiceCall); 5] = [
        (
            "thrusters/enable",
            ServiceCall::Thrusters(thruster_op::ENABLE),
        ),
        (
            "thrusters/disable",
            ServiceCall::Thrusters(thruster_op::DISABLE),
        ),
        (
            "thrusters/reset",
            ServiceCall::Thrusters(thruster_op::RESET),
        ),
        (
            "thrusters/status",
            ServiceCall::Thrusters(thruster_op::STATUS),
        ),
        ("alarms/reset", ServiceCall::ResetAlarms),
    ];
}

pub enum Action {
    GetParameters {
        names: Vec<String>,
        responder: GetParametersResponder,
    },
    SetParameters {
        parameters: Vec<Parameter>,
        client: AnyClient,
        responder: SetParametersResponder,
    },
    Setpoint {
        request: SetpointRequest,
        client: foxglove::websocket::Client,
    },
    Service {
        call: ServiceCall,
        responder: Responder,
    },
    Stop,
}

/// The queue into the desk (cheap to clone; the server's callbacks each hold one).
pub type DeskQueue = mpsc::Sender<Action>;

pub struct Desk {
    queue: DeskQueue,
    thread: JoinHandle<u64>,
}

impl Desk {
    /// Attaches an operator to the set at `prefix` on the desk's own thread.
    pub fn start(prefix: &str) -> anyhow::Result<Self> {
        let (queue, requests) = mpsc::channel();
        let (ready_tx, ready) = mpsc::sync_channel(1);
        let prefix = prefix.to_string();
        let thread = std::thread::Builder::new()
            .name("console-desk".into())
            .spawn(move || {
                let op = match Operator::attach(&prefix) {
                    Ok(op) => {
                        let _ = ready_tx.send(Ok(()));
                        op
                    }
                    Err(e) => {
                        let _ = ready_tx.send(Err(e));
                        return 0;
                    }
                };
                serve(&op, &requests)
            })
            .context("starting the desk thread")?;
        ready
            .recv()
            .context("the desk thread ended before attaching")??;
        Ok(Self { queue, thread })
    }

    pub fn queue(&self) -> DeskQueue {
        self.queue.clone()
    }

    /// Finishes the request in hand, then stops; returns how many requests were served.
    pub fn stop(self) -> u64 {
        let _ = self.queue.send(Action::Stop);
        self.thread.join().unwrap_or(0)
    }
}

fn to_parameter(r: &ParamReport) -> Parameter {
    match &r.value {
        toml::Value::Float(v) => Parameter::float64(&r.name, *v),
        toml::Value::String(s) => Parameter::string(&r.name, s.clone()),
        other => Parameter::string(&r.name, other.to_string()),
    }
}

/// The text `Operator::set` takes: a number, or a choice's name.
fn value_text(v: &Option<ParameterValue>) -> Result<String, ParameterValueError> {
    match v {
        Some(ParameterValue::Float64(x)) => Ok(x.to_string()),
        Some(ParameterValue::Integer(i)) => Ok(i.to_string()),
        Some(ParameterValue::String(s)) => Ok(s.clone()),
        Some(_) => Err(ParameterValueError::NotNumberOrName),
        None => Err(ParameterValueError::Unset),
    }
}

fn serve(op: &Operator, requests: &mpsc::Receiver<Action>) -> u64 {
    let mut served = 0u64;
    while let Ok(action) = requests.recv() {
        if matches!(action, Action::Stop) {
            break;
        }
        served += 1;
        match action {
            Action::Stop => {}
            Action::GetParameters { names, responder } => match op.list() {
                Ok(list) => responder.respond(
                    list.iter()
                        .filter(|p| names.is_empty() || names.contains(&p.name))
                        .map(to_parameter)
                        .collect(),
                ),
                Err(e) => {
                    responder.client().send_error(format!("parameters: {e:#}"));
                    responder.respond(Vec::new());
                }
            },
            Action::SetParameters {
                parameters,
                client,
                responder,
            } => {
                let mut now_in_force = Vec::with_capacity(parameters.len());
                for p in &parameters {
                    let outcome = value_text(&p.value)
                        .map_err(anyhow::Error::from)
                        .and_then(|v| op.set(&p.name, &v));
                    match outcome {
                        Ok(r) => {
                            client.send_info(format!(
                                "parameter {} = {} (revision {}, from controller cycle {})",
                                r.name, r.value, r.revision, r.applied_cycle
                            ));
                            now_in_force.push(to_parameter(&r));
                        }
                        Err(e) => {
                            client.send_error(format!("parameter {} refused: {e:#}", p.name));
                            // The panel shows what is in force, not what was refused.
                            if let Ok(r) = op.get(&p.name) {
                                now_in_force.push(to_parameter(&r));
                            }
                        }
                    }
                }
                // Subscribed viewers hear of an applied change from the controller's
                // parameter_change topic (crate::channels), like a change made by the CLI.
                responder.respond(now_in_force);
            }
            Action::Setpoint { request, client } => {
                let mode = if request.standby {
                    SetpointMode::Standby
                } else {
                    SetpointMode::PositionHold
                };
                match op.setpoint(request.x_m, request.y_m, request.psi_deg.to_radians(), mode) {
                    Ok(cycle) => client.send_status(Status::info(format!(
                        "setpoint x {} m, y {} m, heading {}° ({mode:?}) in force from controller cycle {cycle}",
                        request.x_m, request.y_m, request.psi_deg
                    ))),
                    Err(e) => client.send_status(Status::error(format!("setpoint: {e:#}"))),
                }
            }
            Action::Service { call, responder } => {
                let outcome = match call {
                    ServiceCall::Thrusters(action) => op.thrusters(action),
                    ServiceCall::ResetAlarms => op.reset_alarms(),
                };
                match outcome {
                    Ok(state) => {
                        responder.respond_ok(serde_json::json!({ "state": state }).to_string())
                    }
                    Err(e) => responder.respond_err(format!("{e:#}")),
                }
            }
        }
    }
    served
}

#[cfg(test)]
mod tests {
    use super::SetpointRequest;

    #[test]
    fn a_setpoint_is_taken_only_as_the_object_its_schema_describes() {
        let sp = SetpointRequest::parse(br#"{"x_m": 1, "y_m": 2, "psi_deg": 3}"#).unwrap();
        assert_eq!(
            (sp.x_m, sp.y_m, sp.psi_deg, sp.standby),
            (1.0, 2.0, 3.0, false)
        );
        for bad in [
            &b"[1, 2, 3]"[..],
            b"[1, 2, 3, true]",
            br#"{"x_m": 1, "y_m": 2}"#,
            br#"{"x_m": 1, "y_m": 2, "psi_deg": 3, "speed": 4}"#,
            b"7",
        ] {
            let e = SetpointRequest::parse(bad).unwrap_err().to_string();
            assert!(e.contains("setpoint not understood"), "{e}");
        }
        let e = SetpointRequest::parse(b"[1, 2, 3]")
            .unwrap_err()
            .to_string();
        assert!(e.contains("a JSON object is expected"), "{e}");
    }
}
