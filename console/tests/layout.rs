//! The committed Foxglove layout (docs/foxglove/holdfast.json) names only what the console
//! serves: every plotted path is a field of a channel's schema (an index within its length),
//! the publish panel sends a setpoint the console accepts, every service button calls a service
//! the console offers, and every panel of the tree is configured.

use std::collections::BTreeMap;

use recorder::Recordable;
use serde_json::Value;
use shared_types::{ControllerTelemetry, StateEstimate, ThrustCommand, VesselState};

fn layout() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/foxglove/holdfast.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn schemas() -> BTreeMap<&'static str, Value> {
    let mut m = BTreeMap::new();
    m.insert(VesselState::TOPIC, VesselState::json_schema());
    m.insert(ThrustCommand::TOPIC, ThrustCommand::json_schema());
    m.insert(
        ControllerTelemetry::TOPIC,
        ControllerTelemetry::json_schema(),
    );
    m.insert(StateEstimate::TOPIC, StateEstimate::json_schema());
    m.insert(
        console::STATION_KEEPING_TOPIC,
        serde_json::from_str(console::STATION_KEEPING_SCHEMA).unwrap(),
    );
    m
}

fn panels_in(tree: &Value, out: &mut Vec<String>) {
    match tree {
        Value::String(id) => out.push(id.clone()),
        Value::Object(o) => {
            panels_in(&o["first"], out);
            panels_in(&o["second"], out);
        }
        other => panic!("unexpected layout node {other}"),
    }
}

/// Checks `topic.field[index]` against the schemas; returns the topic.
fn check_path(path: &str, schemas: &BTreeMap<&'static str, Value>) -> String {
    let (topic, rest) = path
        .split_once('.')
        .unwrap_or_else(|| panic!("{path}: no field"));
    let schema = schemas
        .get(topic)
        .unwrap_or_else(|| panic!("{path}: the console has no channel `{topic}`"));
    let (field, index) = match rest.split_once('[') {
        Some((f, i)) => (f, Some(i.trim_end_matches(']').parse::<u64>().unwrap())),
        None => (rest, None),
    };
    let prop = &schema["properties"][field];
    assert!(prop.is_object(), "{path}: `{topic}` has no field `{field}`");
    if let Some(i) = index {
        assert_eq!(prop["type"], "array", "{path}: `{field}` is not an array");
        let len = prop["maxItems"].as_u64().unwrap();
        assert!(i < len, "{path}: index {i} beyond {len} elements");
    } else {
        assert_eq!(prop["type"], "number", "{path}: plots need a number");
    }
    topic.to_string()
}

#[test]
fn the_layout_names_only_what_the_console_serves() {
    let l = layout();
    let config = l["configById"].as_object().unwrap();
    let mut panels = Vec::new();
    panels_in(&l["layout"], &mut panels);
    let mut sorted = panels.clone();
    sorted.sort();
    let mut configured: Vec<String> = config.keys().cloned().collect();
    configured.sort();
    assert_eq!(
        sorted, configured,
        "panels in the tree vs configured panels"
    );

    let schemas = schemas();
    let mut plotted = std::collections::BTreeSet::new();
    let services: Vec<&str> = console::service_names().collect();
    let mut buttons = Vec::new();
    for (id, c) in config {
        let kind = id.split('!').next().unwrap();
        match kind {
            "Plot" => {
                for p in c["paths"].as_array().unwrap() {
                    plotted.insert(check_path(p["value"].as_str().unwrap(), &schemas));
                }
            }
            "Publish" => {
                assert_eq!(c["topicName"], console::SETPOINT_TOPIC);
                assert_eq!(c["datatype"], "holdfast.SetpointRequest");
                let sp = console::SetpointRequest::parse(c["value"].as_str().unwrap().as_bytes());
                assert!(sp.is_ok(), "the publish panel's template: {sp:?}");
            }
            "CallService" => {
                let name = c["serviceName"].as_str().unwrap();
                assert!(
                    services.contains(&name),
                    "no service `{name}` in {services:?}"
                );
                buttons.push(name.to_string());
            }
            "3D" => assert_eq!(
                c["followTf"], "vessel",
                "the 3D view follows the vessel frame"
            ),
            "Parameters" => {}
            other => panic!("unexpected panel kind {other}"),
        }
    }
    // The plots and buttons are all there.
    for topic in schemas.keys() {
        assert!(plotted.contains(*topic), "nothing plotted from `{topic}`");
    }
    buttons.sort();
    let mut all: Vec<String> = services.iter().map(|s| s.to_string()).collect();
    all.sort();
    assert_eq!(buttons, all, "one button per service");
}
