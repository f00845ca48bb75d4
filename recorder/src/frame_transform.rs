//! The vessel's pose as Foxglove's well-known `foxglove.FrameTransform` (JSON), so a viewer's 3D
//! panel shows the vessel: from frame `ned` (x north, y east, z down) to frame `vessel`, the
//! rotation from roll, pitch and yaw. Recordings and the live console write the same bytes.

use serde_json::json;
use shared_types::VesselState;

/// Channel topic of the transforms.
pub const TOPIC: &str = "tf";
/// Foxglove's schema name.
pub const SCHEMA: &str = "foxglove.FrameTransform";

/// Foxglove's schema for a transform between two frames (JSON Schema form).
pub fn json_schema() -> serde_json::Value {
    let vec3 = json!({"type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}});
    json!({
        "title": SCHEMA,
        "type": "object",
        "properties": {
            "timestamp": {"type": "object", "properties": {
                "sec": {"type": "integer", "minimum": 0},
                "nsec": {"type": "integer", "minimum": 0}}},
            "parent_frame_id": {"type": "string"},
            "child_frame_id": {"type": "string"},
            "translation": vec3,
            "rotation": {"type": "object", "properties": {
                "x": {"type": "number"}, "y": {"type": "number"},
                "z": {"type": "number"}, "w": {"type": "number"}}},
        }
    })
}

/// Whether `s` has a pose to draw: a lost (non-finite) pose has no transform.
pub fn has_pose(s: &VesselState) -> bool {
    s.eta.iter().all(|v| v.is_finite())
}

/// Appends the transform of `s`, stamped `time_ns` (Unix ns), as one JSON object.
pub fn write_json(s: &VesselState, time_ns: u64, out: &mut String) {
    let (phi, theta, psi) = (s.eta[3] / 2.0, s.eta[4] / 2.0, s.eta[5] / 2.0);
    let (cr, sr, cp, sp, cy, sy) = (
        phi.cos(),
        phi.sin(),
        theta.cos(),
        theta.sin(),
        psi.cos(),
        psi.sin(),
    );
    let q = [
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    ];
    use std::fmt::Write;
    let _ = write!(
        out,
        "{{\"timestamp\":{{\"sec\":{},\"nsec\":{}}},\"parent_frame_id\":\"ned\",\"child_frame_id\":\"vessel\",\
         \"translation\":{{\"x\":{:?},\"y\":{:?},\"z\":{:?}}},\"rotation\":{{\"x\":{:?},\"y\":{:?},\"z\":{:?},\"w\":{:?}}}}}",
        time_ns / 1_000_000_000,
        time_ns % 1_000_000_000,
        s.eta[0],
        s.eta[1],
        s.eta[2],
        q[0],
        q[1],
        q[2],
        q[3]
    );
}
