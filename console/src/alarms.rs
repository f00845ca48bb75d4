//! Latched alarms as the viewer's statuses: one error status per alarm (id `alarm-<bit>`) while
//! it is latched, removed when it clears; sent again when a viewer connects.

use foxglove::websocket::Status;
use foxglove::WebSocketServerHandle;
use shared_types::ControllerTelemetry;

#[derive(Debug, Default)]
pub struct AlarmStatuses {
    shown: u32,
}

fn id(bit: usize) -> String {
    format!("alarm-{bit}")
}

/// The status text of alarm `bit` of `t`.
pub fn alarm_text(t: &ControllerTelemetry, bit: usize) -> String {
    let at = t
        .alarm_latched_at_s
        .get(bit)
        .copied()
        .filter(|v| v.is_finite())
        .map(|v| format!("{v:.1} s"))
        .unwrap_or_else(|| "unknown".into());
    format!(
        "ALARM {} latched at vessel time {at} (alarms/reset clears it)",
        controller::dp::alarm::describe(1 << bit)
    )
}

impl AlarmStatuses {
    /// Shows the alarms newly latched in `t`, removes the cleared ones; with `resend`, shows
    /// every latched alarm again (a viewer connected).
    pub fn update(
        &mut self,
        t: &ControllerTelemetry,
        resend: bool,
        server: &WebSocketServerHandle,
    ) {
        let shown = if resend { 0 } else { self.shown };
        for bit in 0..32 {
            let mask = 1u32 << bit;
            if t.alarms & mask != 0 && shown & mask == 0 {
                server.publish_status(Status::error(alarm_text(t, bit)).with_id(id(bit)));
            }
        }
        let cleared: Vec<String> = (0..32)
            .filter(|bit| self.shown & (1 << bit) != 0 && t.alarms & (1 << bit) == 0)
            .map(id)
            .collect();
        if !cleared.is_empty() {
            server.remove_status(cleared);
        }
        self.shown = t.alarms;
    }
}
