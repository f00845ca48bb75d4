//! What a viewer shows beyond the set's own messages, derived from them here once, so that a
//! recording replays in Foxglove or Lichtblick exactly as the live console showed it (the
//! recorder and the console both feed every message through [`Views`]):
//!
//! - `tf` (`foxglove.FrameTransform`): `ned` → `vessel` at each state, and once per second of
//!   vessel time the display root `basin` → `ned`. `basin` is z-up (x north, y west, z up): NED
//!   turned half a turn about north. A viewer draws its display frame z-up and looks down on it,
//!   so with `basin` as display frame north is up, east is right and headings turn clockwise, as
//!   on a chart; with `ned` it would look from below and show the basin mirrored.
//! - `station_keeping_error` (`holdfast.StationKeepingError`, JSON): the pose against the
//!   controller's setpoint, at each state after the first telemetry.
//! - `scene` (`foxglove.SceneUpdate`), twice per second of vessel time: the hull outline from the
//!   main dimensions (frame `vessel`), one arrow per thruster along its achieved thrust, its
//!   length in proportion to thrust over rated thrust (grey when deselected or failed), and the
//!   setpoint as a green hull outline (frame `ned`).
//! - `scene_track` (`foxglove.SceneUpdate`), every 5 s of vessel time: the last 10 minutes of the
//!   vessel's measured position (the position reference) and of the reference filter's η_d.
//! - `alarms` (`foxglove.Log`): at the first telemetry the alarms latched then (or that none
//!   is), then an error when a controller alarm latches and info when it clears.
//!
//! Each message holds every entity of its topic, so the last message alone (what a viewer shows
//! after a seek) is the whole picture. After the first messages nothing is allocated: every
//! message is built once and updated in place.

use std::fmt::Write;

use foxglove::messages::{
    line_primitive, log, ArrowPrimitive, Color, FrameTransform, LinePrimitive, Log, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, Timestamp, Vector3,
};
use foxglove::{Encode, Schema};
use shared_types::config::VesselConfig;
use shared_types::{
    command_flags, feedback_flags, ControllerTelemetry, ThrustCommand, ThrusterFeedback,
    VesselState, MAX_THRUSTERS,
};

use crate::json::Recordable;

/// The frames of the scene.
pub const ROOT_FRAME: &str = "basin";
pub const NED_FRAME: &str = "ned";
pub const VESSEL_FRAME: &str = "vessel";

/// A derived channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum View {
    Transform,
    StationKeeping,
    Scene,
    SceneTrack,
    Alarms,
}

/// Schema name of the station-keeping error.
pub const STATION_KEEPING_SCHEMA_NAME: &str = "holdfast.StationKeepingError";
/// Its JSON Schema (one `type` per field: the viewers' parsers accept no other form).
pub const STATION_KEEPING_SCHEMA: &str = r#"{"title":"holdfast.StationKeepingError","type":"object","description":"the vessel's pose against the controller's setpoint, at each state (none for a lost pose or before the controller's first telemetry)","properties":{"vessel_time_s":{"type":"number","description":"s (vessel time)"},"north_error_m":{"type":"number","description":"m, north position minus setpoint"},"east_error_m":{"type":"number","description":"m, east position minus setpoint"},"offset_m":{"type":"number","description":"m, horizontal distance to the setpoint"},"heading_error_deg":{"type":"number","description":"deg, heading minus setpoint heading, within ±180"}},"required":["vessel_time_s","north_error_m","east_error_m","offset_m","heading_error_deg"]}"#;

impl View {
    pub const ALL: [View; 5] = [
        View::Transform,
        View::StationKeeping,
        View::Scene,
        View::SceneTrack,
        View::Alarms,
    ];

    pub fn topic(self) -> &'static str {
        match self {
            View::Transform => "tf",
            View::StationKeeping => "station_keeping_error",
            View::Scene => "scene",
            View::SceneTrack => "scene_track",
            View::Alarms => "alarms",
        }
    }

    /// The view of a recording's channel `topic`, if it is one.
    pub fn of_topic(topic: &str) -> Option<View> {
        View::ALL.into_iter().find(|v| v.topic() == topic)
    }

    /// Its schema: Foxglove's own (from the `foxglove` crate) for the well-known types.
    pub fn schema(self) -> Schema {
        let schema = match self {
            View::Transform => FrameTransform::get_schema(),
            View::StationKeeping => Some(Schema::new(
                STATION_KEEPING_SCHEMA_NAME,
                "jsonschema",
                STATION_KEEPING_SCHEMA.as_bytes(),
            )),
            View::Scene | View::SceneTrack => SceneUpdate::get_schema(),
            View::Alarms => Log::get_schema(),
        };
        // The crate gives a schema for every well-known type.
        schema.unwrap_or_else(|| Schema::new("", "", &[][..]))
    }

    pub fn message_encoding(self) -> &'static str {
        match self {
            View::StationKeeping => "json",
            _ => "protobuf",
        }
    }
}

/// Where derived messages go.
pub trait ViewSink {
    type Error;
    /// Whether `view` is wanted now (the console encodes nothing nobody watches).
    fn wants(&mut self, _view: View) -> bool {
        true
    }
    fn view(&mut self, view: View, log_time_ns: u64, data: &[u8]) -> Result<(), Self::Error>;
}

/// What the scene draws of a vessel: its main dimensions and thrusters.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneGeometry {
    pub lpp_m: f64,
    pub beam_m: f64,
    /// Position in {b} (x forward, y starboard; m) and rated thrust (N) of each thruster, in
    /// vessel-file order.
    pub thrusters: Vec<([f64; 2], f64)>,
}

impl SceneGeometry {
    pub fn of(vessel: &VesselConfig) -> Self {
        Self {
            lpp_m: vessel.main_dimensions.lpp_m,
            beam_m: vessel.main_dimensions.beam_m,
            thrusters: vessel
                .thrusters
                .iter()
                .map(|t| ([t.x_m, t.y_m], t.max_thrust_n.max(t.max_astern_thrust_n)))
                .collect(),
        }
    }

    /// A ship's waterline in {b}: transom aft, parallel body, a bow closing to the stem.
    fn hull_outline(&self) -> Vec<Point3> {
        let (l, b) = (self.lpp_m, self.beam_m);
        [
            (-0.5, -0.5),
            (0.2, -0.5),
            (0.38, -0.36),
            (0.5, 0.0),
            (0.38, 0.36),
            (0.2, 0.5),
            (-0.5, 0.5),
        ]
        .iter()
        .map(|&(x, y)| Point3 {
            x: x * l,
            y: y * b,
            z: 0.0,
        })
        .collect()
    }
}

/// Seconds of vessel time between scene updates, between track updates, between the track's
/// points, and between root transforms; points in a track.
const SCENE_PERIOD_S: f64 = 0.5;
const TRACK_PERIOD_S: f64 = 5.0;
const TRACK_SAMPLE_S: f64 = 5.0;
const ROOT_PERIOD_S: f64 = 1.0;
const TRACK_POINTS: usize = 120;

const THRUSTER_ACTIVE: Color = Color {
    r: 1.0,
    g: 0.55,
    b: 0.0,
    a: 1.0,
};
const THRUSTER_OFF: Color = Color {
    r: 0.55,
    g: 0.55,
    b: 0.55,
    a: 0.7,
};

fn yaw(psi: f64) -> Quaternion {
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: (psi / 2.0).sin(),
        w: (psi / 2.0).cos(),
    }
}

fn stamp(time_ns: u64) -> Option<Timestamp> {
    Some(Timestamp::new(
        (time_ns / 1_000_000_000).min(u32::MAX as u64) as u32,
        (time_ns % 1_000_000_000) as u32,
    ))
}

fn line(kind: line_primitive::Type, thickness: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(Pose {
            position: Some(Vector3::default()),
            orientation: Some(yaw(0.0)),
        }),
        thickness,
        scale_invariant: true,
        color: Some(color),
        ..Default::default()
    }
}

fn entity(frame: &str, id: &str) -> SceneEntity {
    SceneEntity {
        frame_id: frame.into(),
        id: id.into(),
        frame_locked: true,
        ..Default::default()
    }
}

/// The derived channels of one recording or console.
pub struct Views {
    geometry: Option<SceneGeometry>,
    telemetry: Option<ControllerTelemetry>,
    /// Deselected thrusters (bit i = thruster i) of the newest command.
    deselected: u32,
    have_command: bool,
    /// Newest feedback, else the newest command: the thrust and azimuth drawn.
    thrust_n: [f64; MAX_THRUSTERS],
    azimuth_rad: [f64; MAX_THRUSTERS],
    faulted: u32,
    /// Alarms as last logged (none before the first telemetry).
    alarms_logged: Option<u32>,
    next_root_s: f64,
    next_scene_s: f64,
    next_track_s: f64,
    next_sample_s: f64,
    transform: FrameTransform,
    root: FrameTransform,
    scene: SceneUpdate,
    track: SceneUpdate,
    log: Log,
    text: String,
    bytes: Vec<u8>,
}

// Entity indices in `scene` (the hull is 0) and `track`.
const THRUSTERS: usize = 1;
const SETPOINT: usize = 2;
const TRAIL: usize = 0;
const REFERENCE: usize = 1;

impl Views {
    /// Views of a set or run; without a geometry there is no scene (transforms, station-keeping
    /// error and alarms are still derived).
    pub fn new(geometry: Option<SceneGeometry>) -> Self {
        let vector = |x, y, z| Some(Vector3 { x, y, z });
        let transform = FrameTransform {
            parent_frame_id: NED_FRAME.into(),
            child_frame_id: VESSEL_FRAME.into(),
            translation: vector(0.0, 0.0, 0.0),
            rotation: Some(yaw(0.0)),
            ..Default::default()
        };
        let root = FrameTransform {
            parent_frame_id: ROOT_FRAME.into(),
            child_frame_id: NED_FRAME.into(),
            translation: vector(0.0, 0.0, 0.0),
            // Half a turn about x (north).
            rotation: Some(Quaternion {
                x: 1.0,
                y: 0.0,
                z: 0.0,
                w: 0.0,
            }),
            ..Default::default()
        };
        let mut scene = SceneUpdate::default();
        let mut track = SceneUpdate::default();
        if let Some(g) = &geometry {
            let mut hull = entity(VESSEL_FRAME, "hull");
            let mut outline = line(
                line_primitive::Type::LineLoop,
                3.0,
                Color {
                    r: 0.9,
                    g: 0.9,
                    b: 0.95,
                    a: 1.0,
                },
            );
            outline.points = g.hull_outline();
            hull.lines.push(outline.clone());
            let mut thrusters = entity(VESSEL_FRAME, "thrusters");
            let l = g.lpp_m;
            for &([x, y], _) in &g.thrusters {
                thrusters.arrows.push(ArrowPrimitive {
                    pose: Some(Pose {
                        position: vector(x, y, 0.0),
                        orientation: Some(yaw(0.0)),
                    }),
                    shaft_length: 0.0,
                    shaft_diameter: 0.012 * l,
                    head_length: 0.03 * l,
                    head_diameter: 0.025 * l,
                    color: Some(THRUSTER_OFF),
                });
            }
            let mut setpoint = entity(NED_FRAME, "setpoint");
            outline.color = Some(Color {
                r: 0.2,
                g: 0.85,
                b: 0.3,
                a: 0.8,
            });
            outline.thickness = 2.0;
            setpoint.lines.push(outline);
            scene.entities = vec![hull, thrusters, setpoint];
            let mut trail = entity(NED_FRAME, "position_trail");
            let mut trail_line = line(
                line_primitive::Type::LineStrip,
                2.0,
                Color {
                    r: 0.3,
                    g: 0.7,
                    b: 1.0,
                    a: 1.0,
                },
            );
            trail_line.points.reserve_exact(TRACK_POINTS);
            trail.lines.push(trail_line.clone());
            let mut reference = entity(NED_FRAME, "reference_track");
            trail_line.color = Some(Color {
                r: 0.2,
                g: 0.85,
                b: 0.3,
                a: 0.8,
            });
            reference.lines.push(trail_line);
            track.entities = vec![trail, reference];
        }
        Self {
            geometry,
            telemetry: None,
            deselected: 0,
            have_command: false,
            thrust_n: [0.0; MAX_THRUSTERS],
            azimuth_rad: [0.0; MAX_THRUSTERS],
            faulted: 0,
            alarms_logged: None,
            next_root_s: f64::NEG_INFINITY,
            next_scene_s: f64::NEG_INFINITY,
            next_track_s: f64::NEG_INFINITY,
            next_sample_s: f64::NEG_INFINITY,
            transform,
            root,
            scene,
            track,
            log: Log {
                name: "holdfast.controller".into(),
                message: String::with_capacity(256),
                ..Default::default()
            },
            text: String::with_capacity(256),
            bytes: Vec::with_capacity(8192),
        }
    }

    /// Derives what `m` (stamped `log_time_ns`, the time its recording or viewer gives it)
    /// implies, into `sink`.
    pub fn observe<T: Recordable, S: ViewSink>(
        &mut self,
        m: &T,
        log_time_ns: u64,
        sink: &mut S,
    ) -> Result<(), S::Error> {
        let any = m as &dyn std::any::Any;
        if let Some(s) = any.downcast_ref::<VesselState>() {
            self.state(s, log_time_ns, sink)
        } else if let Some(t) = any.downcast_ref::<ControllerTelemetry>() {
            self.telemetry = Some(*t);
            self.alarms(t, log_time_ns, sink)
        } else if let Some(c) = any.downcast_ref::<ThrustCommand>() {
            self.deselected = command_flags::deselected_thrusters(c.flags);
            if !self.have_command {
                self.thrust_n = c.thrust_n;
                self.azimuth_rad = c.azimuth_rad;
                self.have_command = true;
            }
            Ok(())
        } else if let Some(f) = any.downcast_ref::<ThrusterFeedback>() {
            self.thrust_n = f.thrust_n;
            self.azimuth_rad = f.azimuth_rad;
            self.faulted = feedback_flags::faulted_thrusters(f.flags);
            self.have_command = true;
            Ok(())
        } else {
            Ok(())
        }
    }

    fn emit<S: ViewSink>(
        bytes: &mut Vec<u8>,
        sink: &mut S,
        view: View,
        log_time_ns: u64,
        message: &impl Encode,
    ) -> Result<(), S::Error> {
        bytes.clear();
        // Encoding into a Vec cannot run out of room.
        if message.encode(bytes).is_ok() {
            sink.view(view, log_time_ns, bytes)?;
        }
        Ok(())
    }

    fn state<S: ViewSink>(
        &mut self,
        s: &VesselState,
        log_time_ns: u64,
        sink: &mut S,
    ) -> Result<(), S::Error> {
        // A lost (non-finite) pose has no transform, no error and no scene.
        if !s.eta.iter().all(|v| v.is_finite()) {
            return Ok(());
        }
        let t_s = s.header.vessel_time_s;
        if sink.wants(View::Transform) && due(&mut self.next_root_s, t_s, ROOT_PERIOD_S) {
            self.root.timestamp = stamp(log_time_ns);
            Self::emit(
                &mut self.bytes,
                sink,
                View::Transform,
                log_time_ns,
                &self.root,
            )?;
        }
        if sink.wants(View::Transform) {
            let (phi, theta, psi) = (s.eta[3] / 2.0, s.eta[4] / 2.0, s.eta[5] / 2.0);
            let (cr, sr, cp, sp, cy, sy) = (
                phi.cos(),
                phi.sin(),
                theta.cos(),
                theta.sin(),
                psi.cos(),
                psi.sin(),
            );
            self.transform.timestamp = stamp(log_time_ns);
            self.transform.translation = Some(Vector3 {
                x: s.eta[0],
                y: s.eta[1],
                z: s.eta[2],
            });
            self.transform.rotation = Some(Quaternion {
                x: sr * cp * cy - cr * sp * sy,
                y: cr * sp * cy + sr * cp * sy,
                z: cr * cp * sy - sr * sp * cy,
                w: cr * cp * cy + sr * sp * sy,
            });
            Self::emit(
                &mut self.bytes,
                sink,
                View::Transform,
                log_time_ns,
                &self.transform,
            )?;
        }
        let Some(t) = self.telemetry else {
            return Ok(());
        };
        let setpoint_known = t.setpoint.iter().all(|v| v.is_finite());
        if setpoint_known && sink.wants(View::StationKeeping) {
            let (dn, de) = (s.eta[0] - t.setpoint[0], s.eta[1] - t.setpoint[1]);
            let dpsi = shared_types::frames::angle_difference(s.eta[5], t.setpoint[2]);
            self.text.clear();
            let _ = write!(
                self.text,
                "{{\"vessel_time_s\":{t_s:?},\"north_error_m\":{dn:?},\"east_error_m\":{de:?},\"offset_m\":{:?},\"heading_error_deg\":{:?}}}",
                dn.hypot(de),
                dpsi.to_degrees()
            );
            sink.view(View::StationKeeping, log_time_ns, self.text.as_bytes())?;
        }
        if self.geometry.is_none() {
            return Ok(());
        }
        if due(&mut self.next_sample_s, t_s, TRACK_SAMPLE_S) {
            push_point(&mut self.track.entities[TRAIL], s.eta[0], s.eta[1]);
            if t.eta_desired.iter().all(|v| v.is_finite()) {
                push_point(
                    &mut self.track.entities[REFERENCE],
                    t.eta_desired[0],
                    t.eta_desired[1],
                );
            }
        }
        if sink.wants(View::SceneTrack) && due(&mut self.next_track_s, t_s, TRACK_PERIOD_S) {
            for e in &mut self.track.entities {
                e.timestamp = stamp(log_time_ns);
            }
            Self::emit(
                &mut self.bytes,
                sink,
                View::SceneTrack,
                log_time_ns,
                &self.track,
            )?;
        }
        if sink.wants(View::Scene) && due(&mut self.next_scene_s, t_s, SCENE_PERIOD_S) {
            self.update_scene(&t, log_time_ns);
            Self::emit(&mut self.bytes, sink, View::Scene, log_time_ns, &self.scene)?;
        }
        Ok(())
    }

    fn update_scene(&mut self, t: &ControllerTelemetry, log_time_ns: u64) {
        let Some(g) = &self.geometry else {
            return;
        };
        for e in &mut self.scene.entities {
            e.timestamp = stamp(log_time_ns);
        }
        let l = g.lpp_m;
        let off = self.deselected | self.faulted;
        let arrows = &mut self.scene.entities[THRUSTERS].arrows;
        for (i, (a, &(_, rated_n))) in arrows.iter_mut().zip(&g.thrusters).enumerate() {
            let (thrust, azimuth) = (self.thrust_n[i], self.azimuth_rad[i]);
            let fraction = if self.have_command && thrust.is_finite() && rated_n > 0.0 {
                (thrust.abs() / rated_n).min(1.5)
            } else {
                0.0
            };
            // Astern thrust points the other way along the thruster's axis.
            let direction = if thrust < 0.0 {
                azimuth + std::f64::consts::PI
            } else {
                azimuth
            };
            if let Some(p) = &mut a.pose {
                p.orientation = Some(yaw(if direction.is_finite() {
                    direction
                } else {
                    0.0
                }));
            }
            a.shaft_length = 0.2 * l * fraction;
            a.color = Some(if off & (1 << i) != 0 {
                THRUSTER_OFF
            } else {
                THRUSTER_ACTIVE
            });
        }
        if let Some(p) = &mut self.scene.entities[SETPOINT].lines[0].pose {
            p.position = Some(Vector3 {
                x: t.setpoint[0],
                y: t.setpoint[1],
                z: 0.0,
            });
            p.orientation = Some(yaw(t.setpoint[2]));
        }
    }

    fn alarms<S: ViewSink>(
        &mut self,
        t: &ControllerTelemetry,
        log_time_ns: u64,
        sink: &mut S,
    ) -> Result<(), S::Error> {
        let first = self.alarms_logged.is_none();
        let logged = self.alarms_logged.unwrap_or(0);
        let (raised, cleared) = (t.alarms & !logged, logged & !t.alarms);
        self.alarms_logged = Some(t.alarms);
        if !(first || raised | cleared != 0) || !sink.wants(View::Alarms) {
            return Ok(());
        }
        self.log.timestamp = stamp(log_time_ns);
        if first && t.alarms == 0 {
            self.log.message.clear();
            let _ = write!(
                self.log.message,
                "no alarm latched at vessel time {:.1} s",
                t.header.vessel_time_s
            );
            self.log.level = log::Level::Info as i32;
            return Self::emit(&mut self.bytes, sink, View::Alarms, log_time_ns, &self.log);
        }
        for (bit, name) in shared_types::alarm::NAMES {
            let level = if raised & bit != 0 {
                log::Level::Error
            } else if cleared & bit != 0 {
                log::Level::Info
            } else {
                continue;
            };
            self.log.message.clear();
            let _ = if level == log::Level::Error {
                write!(self.log.message, "ALARM {name} latched")
            } else {
                write!(self.log.message, "alarm {name} cleared")
            };
            let _ = write!(
                self.log.message,
                " at vessel time {:.1} s",
                t.header.vessel_time_s
            );
            self.log.level = level as i32;
            Self::emit(&mut self.bytes, sink, View::Alarms, log_time_ns, &self.log)?;
        }
        Ok(())
    }
}

/// Whether a message of period `period_s` is due at vessel time `t_s`; the next one is then due
/// a period after this one was (not after `t_s`, so that rounding in the state times does not
/// stretch the period by a state step now and then).
fn due(next_s: &mut f64, t_s: f64, period_s: f64) -> bool {
    if t_s + 1e-6 < *next_s {
        return false;
    }
    *next_s = if next_s.is_finite() && t_s - *next_s < period_s {
        *next_s + period_s
    } else {
        t_s + period_s
    };
    true
}

/// Appends (x, y) to the track of `e`, dropping the oldest point when full.
fn push_point(e: &mut SceneEntity, x: f64, y: f64) {
    let points = &mut e.lines[0].points;
    if points.len() == TRACK_POINTS {
        points.remove(0);
    }
    points.push(Point3 { x, y, z: 0.0 });
}

#[cfg(test)]
mod tests {
    use super::*;
    use foxglove::messages::log::Level;
    use foxglove::Decode;
    use shared_types::alarm;

    #[derive(Default)]
    struct Collect(Vec<(View, Vec<u8>)>);
    impl ViewSink for Collect {
        type Error = ();
        fn view(&mut self, view: View, _t: u64, data: &[u8]) -> Result<(), ()> {
            self.0.push((view, data.to_vec()));
            Ok(())
        }
    }
    impl Collect {
        fn of(&self, view: View) -> Vec<&[u8]> {
            self.0
                .iter()
                .filter(|(v, _)| *v == view)
                .map(|(_, d)| d.as_slice())
                .collect()
        }
    }

    /// Rotates `v` by unit quaternion `q` (v' = q v q*), written out independently of the code.
    fn rotate(q: &Quaternion, v: [f64; 3]) -> [f64; 3] {
        let (w, x, y, z) = (q.w, q.x, q.y, q.z);
        let m = [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ];
        std::array::from_fn(|i| (0..3).map(|j| m[i][j] * v[j]).sum())
    }

    /// R = Rz(ψ) Ry(θ) Rx(φ) applied to `v` (the zyx convention of the vessel's Euler angles).
    fn euler_rotate(phi: f64, theta: f64, psi: f64, v: [f64; 3]) -> [f64; 3] {
        let rx = |v: [f64; 3]| {
            [
                v[0],
                phi.cos() * v[1] - phi.sin() * v[2],
                phi.sin() * v[1] + phi.cos() * v[2],
            ]
        };
        let ry = |v: [f64; 3]| {
            [
                theta.cos() * v[0] + theta.sin() * v[2],
                v[1],
                -theta.sin() * v[0] + theta.cos() * v[2],
            ]
        };
        let rz = |v: [f64; 3]| {
            [
                psi.cos() * v[0] - psi.sin() * v[1],
                psi.sin() * v[0] + psi.cos() * v[1],
                v[2],
            ]
        };
        rz(ry(rx(v)))
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    fn geometry() -> SceneGeometry {
        SceneGeometry {
            lpp_m: 100.0,
            beam_m: 20.0,
            thrusters: vec![([40.0, 0.0], 100e3), ([-40.0, 5.0], 200e3)],
        }
    }

    fn telemetry(t_s: f64, alarms: u32) -> ControllerTelemetry {
        let mut t = ControllerTelemetry::default();
        t.header.vessel_time_s = t_s;
        t.setpoint = [10.0, -5.0, 0.3];
        t.eta_desired = [9.0, -4.0, 0.3];
        t.alarms = alarms;
        t
    }

    fn state(t_s: f64, eta: [f64; 6]) -> VesselState {
        let mut s = VesselState::default();
        s.header.vessel_time_s = t_s;
        s.eta = eta;
        s
    }

    #[test]
    fn the_scene_draws_hull_thrust_arrows_and_setpoint_under_a_z_up_root() {
        let mut views = Views::new(Some(geometry()));
        let mut out = Collect::default();
        views.observe(&telemetry(0.0, 0), 1_000, &mut out).unwrap();
        let c = ThrustCommand {
            flags: command_flags::deselected(0b10),
            ..Default::default()
        };
        views.observe(&c, 1_000, &mut out).unwrap();
        let mut f = ThrusterFeedback::default();
        f.thrust_n[..2].copy_from_slice(&[50e3, -100e3]);
        f.azimuth_rad[..2].copy_from_slice(&[std::f64::consts::FRAC_PI_2, 0.0]);
        views.observe(&f, 1_000, &mut out).unwrap();
        let (phi, theta, psi) = (0.02, -0.01, 0.1);
        views
            .observe(
                &state(0.0, [1.0, 2.0, 0.5, phi, theta, psi]),
                2_000,
                &mut out,
            )
            .unwrap();

        // The root turns NED into a z-up frame with x north, y west: down is −z, east is −y.
        let tf: Vec<FrameTransform> = out
            .of(View::Transform)
            .iter()
            .map(|d| FrameTransform::decode(*d).unwrap())
            .collect();
        assert_eq!(tf.len(), 2);
        assert_eq!(
            (
                tf[0].parent_frame_id.as_str(),
                tf[0].child_frame_id.as_str()
            ),
            (ROOT_FRAME, NED_FRAME)
        );
        let root = tf[0].rotation.unwrap();
        assert!(close(rotate(&root, [0.0, 0.0, 1.0]), [0.0, 0.0, -1.0]));
        assert!(close(rotate(&root, [0.0, 1.0, 0.0]), [0.0, -1.0, 0.0]));
        assert!(close(rotate(&root, [1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]));
        // The pose: translation η[0..3], rotation the zyx Euler angles.
        assert_eq!(
            (
                tf[1].parent_frame_id.as_str(),
                tf[1].child_frame_id.as_str()
            ),
            (NED_FRAME, VESSEL_FRAME)
        );
        let t = tf[1].translation.unwrap();
        assert_eq!((t.x, t.y, t.z), (1.0, 2.0, 0.5));
        let q = tf[1].rotation.unwrap();
        for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.3, -0.2, 0.9]] {
            assert!(close(rotate(&q, v), euler_rotate(phi, theta, psi, v)));
        }

        let scene = out.of(View::Scene);
        assert_eq!(scene.len(), 1);
        let scene = SceneUpdate::decode(scene[0]).unwrap();
        let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
        assert_eq!(ids, ["hull", "thrusters", "setpoint"]);
        // Hull: a closed outline of the main dimensions in the vessel frame.
        let hull = &scene.entities[0];
        assert_eq!(hull.frame_id, VESSEL_FRAME);
        assert_eq!(hull.lines[0].r#type, line_primitive::Type::LineLoop as i32);
        let xs = hull.lines[0].points.iter().map(|p| p.x);
        let ys = hull.lines[0].points.iter().map(|p| p.y.abs());
        assert_eq!(xs.clone().fold(f64::MIN, f64::max), 50.0);
        assert_eq!(xs.fold(f64::MAX, f64::min), -50.0);
        assert_eq!(ys.fold(0.0, f64::max), 10.0);
        // Thrusters: at their positions, along their thrust, length ∝ thrust / rated thrust.
        let arrows = &scene.entities[1].arrows;
        assert_eq!(arrows.len(), 2);
        let pose = |a: &ArrowPrimitive| a.pose.unwrap();
        let p0 = pose(&arrows[0]).position.unwrap();
        assert_eq!((p0.x, p0.y), (40.0, 0.0));
        // Thruster 1 pushes to starboard (+y in the vessel frame).
        assert!(close(
            rotate(&pose(&arrows[0]).orientation.unwrap(), [1.0, 0.0, 0.0]),
            [0.0, 1.0, 0.0]
        ));
        assert!((arrows[0].shaft_length - 0.2 * 100.0 * 0.5).abs() < 1e-12);
        assert_eq!(arrows[0].color, Some(THRUSTER_ACTIVE));
        // Thruster 2 gives astern thrust (points aft) and is deselected (grey).
        assert!(close(
            rotate(&pose(&arrows[1]).orientation.unwrap(), [1.0, 0.0, 0.0]),
            [-1.0, 0.0, 0.0]
        ));
        assert!((arrows[1].shaft_length - 0.2 * 100.0 * 0.5).abs() < 1e-12);
        assert_eq!(arrows[1].color, Some(THRUSTER_OFF));
        // The setpoint: the hull outline at the setpoint's pose in NED.
        let sp = &scene.entities[2];
        assert_eq!(sp.frame_id, NED_FRAME);
        let p = sp.lines[0].pose.unwrap();
        let at = p.position.unwrap();
        assert_eq!((at.x, at.y), (10.0, -5.0));
        assert!(close(
            rotate(&p.orientation.unwrap(), [1.0, 0.0, 0.0]),
            [0.3f64.cos(), 0.3f64.sin(), 0.0]
        ));
        assert_eq!(sp.lines[0].points, hull.lines[0].points);

        // Tracks: the position and the reference filter's output.
        let track = SceneUpdate::decode(out.of(View::SceneTrack)[0]).unwrap();
        let first = |i: usize| track.entities[i].lines[0].points[0];
        assert_eq!((first(0).x, first(0).y), (1.0, 2.0));
        assert_eq!((first(1).x, first(1).y), (9.0, -4.0));

        let e: serde_json::Value = serde_json::from_slice(out.of(View::StationKeeping)[0]).unwrap();
        assert_eq!(e["north_error_m"], -9.0);
        assert_eq!(e["east_error_m"], 7.0);
    }

    #[test]
    fn alarms_are_logged_when_they_latch_and_clear() {
        let mut views = Views::new(None);
        let mut out = Collect::default();
        for (t, bits) in [
            (0.0, 0),
            (1.0, 0),
            (2.0, alarm::BAD_SETPOINT),
            (3.0, alarm::BAD_SETPOINT),
            (4.0, 0),
        ] {
            views.observe(&telemetry(t, bits), 0, &mut out).unwrap();
        }
        let logs: Vec<(i32, String)> = out
            .of(View::Alarms)
            .iter()
            .map(|d| Log::decode(*d).unwrap())
            .map(|l| (l.level, l.message))
            .collect();
        assert_eq!(
            logs,
            [
                (
                    Level::Info as i32,
                    "no alarm latched at vessel time 0.0 s".into()
                ),
                (
                    Level::Error as i32,
                    "ALARM setpoint refused latched at vessel time 2.0 s".into()
                ),
                (
                    Level::Info as i32,
                    "alarm setpoint refused cleared at vessel time 4.0 s".into()
                ),
            ]
        );
        // No geometry: no scene, and a lost pose has no transform.
        views
            .observe(&state(5.0, [f64::NAN; 6]), 0, &mut out)
            .unwrap();
        assert!(out.of(View::Scene).is_empty() && out.of(View::Transform).is_empty());
    }
}
