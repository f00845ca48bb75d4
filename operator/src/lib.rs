//! Operator actions on a running set: parameters, setpoints, alarms, basin thrusters. They attach to
//! the run by its iceoryx2 prefix, like any other process of the set. The CLI (`holdfast param`,
//! `setpoint`, `thrusters`, `alarms`, `status`) and the Foxglove console both act through
//! [`Operator`], so the same checks and confirmations hold for both.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use controller::params::ParamTable;
use shared_types::ipc::{self, RpcClient, CONTROLLER_PARAMETERS, CONTROLLER_TELEMETRY, SETPOINT};
use shared_types::{
    param_kind, param_op, param_status, read_fixed_str, write_fixed_str, ParamRequest,
    ParamResponse, Setpoint, SetpointMode,
};

const ANSWER_TIMEOUT: Duration = Duration::from_secs(3);
/// How long a thruster action may take to show in the PLC's status.
pub const THRUSTER_CONFIRM_TIMEOUT: Duration = Duration::from_secs(3);

/// One line: PLC link, enable request and the PLC's own status bits, after an action.
fn thruster_state(r: &shared_types::ThrusterControlResponse) -> String {
    let st = r.plc_status;
    if r.link_up == 0 {
        return format!(
            "PLC link LOST; enable requested: {}; last PLC status {st:#06x}{}",
            r.enable_requested != 0,
            match read_fixed_str(&r.detail) {
                "" => String::new(),
                d => format!("; {d}"),
            }
        );
    }
    format!(
        "PLC link up; enable requested: {}; PLC status {st:#06x}: {}{}{}{}{}",
        r.enable_requested != 0,
        if st & 1 != 0 { "ENABLED" } else { "disabled" },
        if st & (1 << 8) != 0 {
            ", WATCHDOG TRIPPED (holdfast thrusters reset)"
        } else {
            ""
        },
        if st & (1 << 9) != 0 {
            ", EMERGENCY STOP"
        } else {
            ""
        },
        if st & (1 << 10) != 0 {
            ", commands clamped"
        } else {
            ""
        },
        match read_fixed_str(&r.detail) {
            "" => String::new(),
            d => format!("; {d}"),
        }
    )
}

pub struct Operator {
    node: iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    params: RpcClient<ParamRequest, ParamResponse>,
}

/// One parameter as the controller reported it.
#[derive(Debug, Clone)]
pub struct ParamReport {
    pub name: String,
    pub value: toml::Value,
    pub unit_or_choice: String,
    pub min: f64,
    pub max: f64,
    pub detail: String,
    pub revision: u64,
    pub applied_cycle: u64,
}

fn report(r: &ParamResponse) -> ParamReport {
    let text = read_fixed_str(&r.text).to_string();
    let value = if r.kind == param_kind::CHOICE {
        toml::Value::String(text.clone())
    } else {
        toml::Value::Float(r.value)
    };
    ParamReport {
        name: read_fixed_str(&r.name).to_string(),
        value,
        unit_or_choice: text,
        min: r.min,
        max: r.max,
        detail: read_fixed_str(&r.detail).to_string(),
        revision: r.revision,
        applied_cycle: r.applied_cycle,
    }
}

impl Operator {
    pub fn attach(prefix: &str) -> anyhow::Result<Self> {
        let config = ipc::config_for_prefix(prefix)?;
        let node = ipc::create_node(&ipc::tool_node_name("cli"), &config)?;
        let params = CONTROLLER_PARAMETERS.client(&node)?;
        Ok(Self { node, params })
    }

    fn call(&self, req: ParamRequest) -> anyhow::Result<ParamResponse> {
        self.params
            .call(req, ANSWER_TIMEOUT)
            .context("controller parameter service")
    }

    pub fn list(&self) -> anyhow::Result<Vec<ParamReport>> {
        let first = self.call(ParamRequest {
            op: param_op::DESCRIBE,
            index: 0,
            ..Default::default()
        })?;
        // The rest at once: the controller answers waiting requests once per cycle.
        let rest: Vec<ParamRequest> = (1..first.count)
            .map(|i| ParamRequest {
                op: param_op::DESCRIBE,
                index: i,
                ..Default::default()
            })
            .collect();
        let answers = self
            .params
            .call_all(&rest, ANSWER_TIMEOUT)
            .context("controller parameter service")?;
        Ok(std::iter::once(&first)
            .chain(&answers)
            .map(report)
            .collect())
    }

    pub fn get(&self, name: &str) -> anyhow::Result<ParamReport> {
        let mut req = ParamRequest {
            op: param_op::GET,
            ..Default::default()
        };
        write_fixed_str(&mut req.name, name);
        let r = self.call(req)?;
        if r.status != param_status::OK {
            bail!("{name}: {}", read_fixed_str(&r.detail));
        }
        Ok(report(&r))
    }

    /// Sets `name` to `value` (a number, or a choice's name). Err carries the controller's reason.
    pub fn set(&self, name: &str, value: &str) -> anyhow::Result<ParamReport> {
        let mut req = ParamRequest {
            op: param_op::SET,
            ..Default::default()
        };
        write_fixed_str(&mut req.name, name);
        match value.parse::<f64>() {
            Ok(v) => req.value = v,
            Err(_) => write_fixed_str(&mut req.text, value),
        }
        let r = self.call(req)?;
        match r.status {
            param_status::OK => Ok(report(&r)),
            _ => bail!("rejected: {}", read_fixed_str(&r.detail)),
        }
    }

    /// Resets the latched alarms; says whether they cleared, or which latched again two
    /// controller cycles later (a cause that persists latches its alarm again at once).
    pub fn reset_alarms(&self) -> anyhow::Result<String> {
        let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&self.node)?;
        let before = telemetry.latest()?.map(|t| t.cycle).unwrap_or(0);
        let r = self.call(ParamRequest {
            op: param_op::RESET_ALARMS,
            ..Default::default()
        })?;
        if r.status != param_status::OK {
            bail!("{}", read_fixed_str(&r.detail));
        }
        let end = Instant::now() + ANSWER_TIMEOUT;
        loop {
            if let Some(t) = telemetry.latest()? {
                if t.cycle >= before + 2 {
                    return Ok(match t.alarms {
                        0 => "alarms cleared".into(),
                        still => format!(
                            "alarms reset, but latched again at once (the cause persists): {}",
                            controller::dp::alarm::describe(still)
                        ),
                    });
                }
            }
            if Instant::now() >= end {
                bail!("the alarms were reset, but no controller telemetry followed within {ANSWER_TIMEOUT:?}");
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The controller's latched alarms, one line each with the vessel time it latched at
    /// ("no alarms" when none), as of its newest telemetry.
    pub fn alarms(&self) -> anyhow::Result<String> {
        let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&self.node)?;
        let end = Instant::now() + ANSWER_TIMEOUT;
        let t = loop {
            if let Some(t) = telemetry.latest()? {
                break t;
            }
            if Instant::now() >= end {
                bail!("no controller telemetry within {ANSWER_TIMEOUT:?}: is a set running on this prefix?");
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        Ok(describe_alarms(&t))
    }

    pub fn save(&self, file: &Path) -> anyhow::Result<usize> {
        let list = self.list()?;
        let values: Vec<_> = list
            .iter()
            .map(|p| (p.name.clone(), p.value.clone()))
            .collect();
        shared_types::files::write_atomically(file, ParamTable::to_file_text(&values))
            .with_context(|| format!("writing {}", file.display()))?;
        Ok(values.len())
    }

    /// Publishes a setpoint and waits until the controller's telemetry shows it.
    pub fn setpoint(
        &self,
        x_m: f64,
        y_m: f64,
        psi_rad: f64,
        mode: SetpointMode,
    ) -> anyhow::Result<u64> {
        if !(x_m.is_finite() && y_m.is_finite() && psi_rad.is_finite()) {
            bail!("setpoint values must be finite, got x {x_m}, y {y_m}, psi {psi_rad}");
        }
        let mut publisher = SETPOINT.publisher(&self.node)?;
        let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&self.node)?;
        let sp = Setpoint {
            x_m,
            y_m,
            psi_rad,
            mode: mode as u32,
            ..Default::default()
        };
        let psi = shared_types::frames::wrap_to_pi(psi_rad);
        let end = Instant::now() + ANSWER_TIMEOUT;
        let mut next_send = Instant::now();
        let mut refused_before = None;
        while Instant::now() < end {
            if refused_before.is_none() {
                // Know how many were refused before this one, to tell a refusal of ours.
                refused_before = telemetry.latest()?.map(|t| t.rejected_setpoints);
                if refused_before.is_none() {
                    std::thread::sleep(Duration::from_millis(5));
                    continue;
                }
            }
            if Instant::now() >= next_send {
                publisher.publish(sp)?;
                next_send = Instant::now() + Duration::from_millis(250);
            }
            if let Some(t) = telemetry.latest()? {
                if Some(t.rejected_setpoints) > refused_before {
                    bail!(
                        "the controller refused the setpoint: {}",
                        shared_types::setpoint_refusal::text(t.last_setpoint_refusal)
                    );
                }
                let same = (t.setpoint[0] - x_m).abs() < 1e-9
                    && (t.setpoint[1] - y_m).abs() < 1e-9
                    && (t.setpoint[2] - psi).abs() < 1e-9;
                if same && t.mode == mode as u32 {
                    return Ok(t.cycle);
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        bail!("the controller did not take the setpoint within {ANSWER_TIMEOUT:?}: is the set running (same --ipc-prefix)?")
    }
}

impl Operator {
    /// An operator action on the basin thrusters; returns the gateway's report.
    /// One thruster action, then the state *after* it: waits (at most
    /// [`THRUSTER_CONFIRM_TIMEOUT`]) until the PLC's own status shows the action took effect,
    /// and fails if it does not. A refused action (e.g. `enable` while the watchdog is tripped)
    /// fails with the gateway's reason.
    pub fn thrusters(&self, op: u32) -> anyhow::Result<String> {
        use shared_types::thruster_op;
        let client = shared_types::ipc::THRUSTER_CONTROL.client(&self.node)?;
        let call = |op: u32| {
            client
                .call(
                    shared_types::ThrusterControlRequest { op, _reserved: 0 },
                    ANSWER_TIMEOUT,
                )
                .context("hw-gateway thruster control (is the basin set running?)")
        };
        let first = call(op)?;
        if first.status != 0 {
            bail!("{}", read_fixed_str(&first.detail));
        }
        const SYS_ENABLED: u32 = 1 << 0;
        const WATCHDOG_TRIPPED: u32 = 1 << 8;
        let took_effect = |r: &shared_types::ThrusterControlResponse| match op {
            thruster_op::ENABLE => r.link_up != 0 && r.plc_status & SYS_ENABLED != 0,
            thruster_op::DISABLE => r.link_up != 0 && r.plc_status & SYS_ENABLED == 0,
            thruster_op::RESET => r.link_up != 0 && r.plc_status & WATCHDOG_TRIPPED == 0,
            _ => true,
        };
        // The status must come from PLC cycles after the request (two: the write, then the
        // read that shows it).
        let deadline = Instant::now() + THRUSTER_CONFIRM_TIMEOUT;
        let (confirmed, last) = loop {
            let r = call(thruster_op::STATUS)?;
            let fresh = r.feedback_cycles >= first.feedback_cycles + 2;
            if fresh && took_effect(&r) {
                break (true, r);
            }
            if Instant::now() >= deadline {
                break (false, r);
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let state = thruster_state(&last);
        if !confirmed {
            bail!(
                "not confirmed by the PLC within {:.0} s; now: {state}",
                THRUSTER_CONFIRM_TIMEOUT.as_secs_f64()
            );
        }
        Ok(state)
    }

    /// One line on the running set: whether the state is live, held, stale or invalid, the
    /// position and heading (never numbers for a lost position), what the controller regulates
    /// on, the setpoint and errors, alarms by name, thrust per thruster by `names`.
    pub fn status(&self, names: &[String]) -> anyhow::Result<String> {
        use shared_types::ipc::{THRUST_COMMAND, VESSEL_STATE};
        let mut states = VESSEL_STATE.subscriber(&self.node)?;
        let mut telemetry = CONTROLLER_TELEMETRY.subscriber(&self.node)?;
        let mut commands = THRUST_COMMAND.subscriber(&self.node)?;
        let end = Instant::now() + ANSWER_TIMEOUT;
        let (mut s, mut t, mut c) = (None, None, None);
        while Instant::now() < end && (s.is_none() || t.is_none() || c.is_none()) {
            s = states.latest()?.or(s);
            t = telemetry.latest()?.or(t);
            c = commands.latest()?.or(c);
            std::thread::sleep(Duration::from_millis(5));
        }
        let Some(s) = s else {
            bail!("no vessel state within {ANSWER_TIMEOUT:?}: is the set running (same --ipc-prefix)?")
        };
        use shared_types::validity;
        let age =
            shared_types::time::age_s(s.header.host_time_ns, shared_types::time::monotonic_ns());
        let usable = s.is_usable(validity::POSITION | validity::ATTITUDE);
        let state = if !usable {
            "INVALID"
        } else if s.validity & validity::STALE != 0 {
            "HELD (source holds its last pose)"
        } else if age > 0.5 {
            "STALE"
        } else {
            "live"
        };
        // A lost position is never printed as numbers (x 0, y 0 would look like a position).
        let mut line = if usable {
            format!(
                "vessel time {:8.1} s  state {state} (age {:.2} s)  x {:8.2} m  y {:8.2} m  heading {:7.2}°  roll {:5.2}°  pitch {:5.2}°",
                s.header.vessel_time_s,
                age,
                s.eta[0],
                s.eta[1],
                s.eta[5].to_degrees(),
                s.eta[3].to_degrees(),
                s.eta[4].to_degrees()
            )
        } else {
            format!(
                "vessel time {:8.1} s  state INVALID: no position (age {age:.2} s)",
                s.header.vessel_time_s
            )
        };
        if let Some(t) = t {
            let regulating = shared_types::InputState::from_raw(t.input_state)
                .map(|i| i.name())
                .unwrap_or("unknown");
            line += &format!(
                "  | controller on: {regulating}  setpoint {:.1} {:.1} {:.1}°",
                t.setpoint[0],
                t.setpoint[1],
                t.setpoint[2].to_degrees()
            );
            if usable {
                line += &format!(
                    "  offset {:.2} m  heading error {:.2}°",
                    (s.eta[0] - t.setpoint[0]).hypot(s.eta[1] - t.setpoint[1]),
                    shared_types::frames::angle_difference(s.eta[5], t.setpoint[2]).to_degrees()
                );
            }
            line += &format!("  alarms: {}", controller::dp::alarm::describe(t.alarms));
        }
        if let Some(c) = c {
            let n = c.thruster_count as usize;
            let thrust: Vec<String> = (0..n)
                .map(|i| {
                    let name = names
                        .get(i)
                        .cloned()
                        .unwrap_or_else(|| format!("T{}", i + 1));
                    let out =
                        shared_types::command_flags::deselected_thrusters(c.flags) & (1 << i) != 0;
                    format!(
                        "{name} {:.0} kN@{:.0}°{}",
                        c.thrust_n[i] / 1e3,
                        c.azimuth_rad[i].to_degrees(),
                        if out { " DESELECTED (failed)" } else { "" }
                    )
                })
                .collect();
            line += &format!("  | thrust {}", thrust.join(" "));
        }
        Ok(line)
    }
}

/// A parameter line for `holdfast param list/get/set`.
pub fn format_param(p: &ParamReport) -> String {
    match &p.value {
        toml::Value::String(c) => format!("{:<34} {:<16} {}", p.name, c, p.detail),
        v => format!(
            "{:<34} {:<16} {:<14} [{}, {}]  {}",
            p.name,
            v.to_string(),
            p.unit_or_choice,
            p.min,
            p.max,
            p.detail
        ),
    }
}

/// The latched alarms of `t`, one line each: name, bit and the vessel time it latched at.
pub fn describe_alarms(t: &shared_types::ControllerTelemetry) -> String {
    if t.alarms == 0 {
        return format!(
            "no alarms (controller cycle {}, vessel time {:.1} s)",
            t.cycle, t.header.vessel_time_s
        );
    }
    let mut lines = Vec::new();
    for i in 0..32 {
        let bit = 1u32 << i;
        if t.alarms & bit == 0 {
            continue;
        }
        let at = t
            .alarm_latched_at_s
            .get(i)
            .copied()
            .filter(|v| v.is_finite());
        lines.push(format!(
            "ALARM {:<45} latched at vessel time {}",
            controller::dp::alarm::describe(bit),
            at.map(|v| format!("{v:.1} s"))
                .unwrap_or_else(|| "unknown".into())
        ));
    }
    lines.push(format!(
        "(now: controller cycle {}, vessel time {:.1} s; `holdfast alarms reset` clears them)",
        t.cycle, t.header.vessel_time_s
    ));
    lines.join("\n")
}
