//! The Foxglove WebSocket server and its callbacks. Callbacks run on the server's threads and
//! must not block: each one queues its request to the desk ([`crate::actions`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use foxglove::websocket::service::{Handler, Request, Responder, Service, ServiceSchema};
use foxglove::websocket::{
    AnyClient, Capability, Client, ClientChannel, GetParametersResponder, Parameter,
    ParameterHandler, ServerListener, SetParametersResponder, Status,
};
use foxglove::{Schema, WebSocketServer, WebSocketServerHandle};

use crate::actions::{Action, Desk, DeskQueue, ServiceCall, SetpointRequest};
use crate::ConsoleArgs;

/// Set when a viewer connects, so that the alarm statuses in force are sent again.
static NEW_CLIENT: AtomicBool = AtomicBool::new(false);

/// Whether a viewer connected since the last call.
pub fn take_new_client_flag() -> bool {
    NEW_CLIENT.swap(false, Ordering::Relaxed)
}

struct Listener {
    queue: DeskQueue,
}

impl ServerListener for Listener {
    fn on_client_connect(&self) {
        NEW_CLIENT.store(true, Ordering::Relaxed);
    }

    fn on_client_advertise(&self, client: Client, channel: &ClientChannel) {
        if channel.topic != crate::SETPOINT_TOPIC {
            client.send_status(Status::warning(format!(
                "the console takes only `{}` from a viewer; `{}` is ignored",
                crate::SETPOINT_TOPIC,
                channel.topic
            )));
        } else if channel.encoding != "json" {
            client.send_status(Status::error(format!(
                "`{}` must be JSON-encoded, not {}",
                crate::SETPOINT_TOPIC,
                channel.encoding
            )));
        }
    }

    fn on_message_data(&self, client: Client, channel: &ClientChannel, payload: &[u8]) {
        if channel.topic != crate::SETPOINT_TOPIC || channel.encoding != "json" {
            return;
        }
        match SetpointRequest::parse(payload) {
            Ok(request) => {
                let _ = self.queue.send(Action::Setpoint { request, client });
            }
            Err(e) => client.send_status(Status::error(e.to_string())),
        }
    }
}

struct Parameters {
    queue: DeskQueue,
}

impl ParameterHandler for Parameters {
    fn get(
        &self,
        _client: AnyClient,
        names: Vec<String>,
        _request_id: Option<String>,
        responder: GetParametersResponder,
    ) {
        // If the desk is gone the responder is dropped, which tells the viewer.
        let _ = self.queue.send(Action::GetParameters { names, responder });
    }

    fn set(
        &self,
        client: AnyClient,
        parameters: Vec<Parameter>,
        _request_id: Option<String>,
        responder: SetParametersResponder,
    ) {
        let _ = self.queue.send(Action::SetParameters {
            parameters,
            client,
            responder,
        });
    }
}

struct DeskService {
    queue: DeskQueue,
    call: ServiceCall,
}

impl Handler for DeskService {
    fn call(&self, _request: Request, responder: Responder) {
        let _ = self.queue.send(Action::Service {
            call: self.call,
            responder,
        });
    }
}

fn json_schema(name: &str, schema: &'static str) -> Schema {
    Schema::new(name, "jsonschema", schema.as_bytes())
}

fn services(queue: &DeskQueue) -> Vec<Service> {
    const EMPTY: &str = r#"{"type":"object","properties":{}}"#;
    const STATE: &str = r#"{"type":"object","properties":{"state":{"type":"string","description":"the state after the action (PLC link, enable request, PLC status), or what was done"}}}"#;
    ServiceCall::ALL
        .iter()
        .map(|(name, call)| {
            let schema = ServiceSchema::new(format!("holdfast.{name}"))
                .with_request("json", json_schema("holdfast.Empty", EMPTY))
                .with_response("json", json_schema("holdfast.ActionState", STATE));
            Service::builder(*name, schema).handler(DeskService {
                queue: queue.clone(),
                call: *call,
            })
        })
        .collect()
}

/// Starts the server on `args.bind`:`args.port` with the desk behind it.
pub fn start(args: &ConsoleArgs, desk: &Desk) -> anyhow::Result<WebSocketServerHandle> {
    let queue = desk.queue();
    let server = WebSocketServer::new()
        .name("holdfast console")
        .bind(args.bind.clone(), args.port)
        .capabilities([
            Capability::ClientPublish,
            Capability::Parameters,
            Capability::Services,
        ])
        .supported_encodings(["json"])
        .listener(Arc::new(Listener {
            queue: queue.clone(),
        }))
        .parameter_handler(Arc::new(Parameters {
            queue: queue.clone(),
        }))
        .services(services(&queue))
        .start_blocking()
        .map_err(|e| {
            anyhow::anyhow!(
                "starting the Foxglove WebSocket server on {}:{}: {e} (another console on this port? try --port)",
                args.bind,
                args.port
            )
        })?;
    Ok(server)
}
