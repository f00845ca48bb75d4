//! The committed Foxglove layout (docs/foxglove/holdfast.json) names only what the console
//! serves: the publish panel sends a setpoint the console accepts, every service button calls a
//! service the console offers, the 3D panel looks down on the z-up root with the scene's topics,
//! the log panel shows the alarms, and every panel of the tree is configured. Its message paths
//! are resolved by the viewer's own code against a recording and the live console
//! (launcher/tests/viewer.rs).

use recorder::views::{View, ROOT_FRAME};
use serde_json::Value;

fn layout() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/foxglove/holdfast.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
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

    let services: Vec<&str> = console::service_names().collect();
    let mut buttons = Vec::new();
    for (id, c) in config {
        let kind = id.split('!').next().unwrap();
        match kind {
            "Plot" => assert!(
                !c["paths"].as_array().unwrap().is_empty(),
                "{id}: no series"
            ),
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
            "3D" => {
                assert_eq!(
                    c["followTf"], ROOT_FRAME,
                    "the 3D view's display frame is the z-up root"
                );
                for v in [View::Scene, View::SceneTrack] {
                    assert_eq!(c["topics"][v.topic()]["visible"], true, "{id}: {v:?}");
                }
            }
            "RosOut" => assert_eq!(c["topicToRender"], View::Alarms.topic()),
            "Parameters" => {}
            other => panic!("unexpected panel kind {other}"),
        }
    }
    // Viewers show a panel's title only under this key.
    for (id, c) in config {
        assert!(
            c["title"].is_null(),
            "{id}: `title` is not read by the viewers"
        );
        assert!(c["foxglovePanelTitle"].is_string(), "{id}: no title");
    }
    buttons.sort();
    let mut all: Vec<String> = services.iter().map(|s| s.to_string()).collect();
    all.sort();
    assert_eq!(buttons, all, "one button per service");
}
