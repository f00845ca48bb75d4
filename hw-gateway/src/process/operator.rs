//! The gateway's operator loop: serves `THRUSTER_CONTROL` (enable, disable, fault reset,
//! status). It only flips the shared [`OperatorState`]; the thruster loop carries each request
//! to the PLC and enforces the safety semantics documented there.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use fixed_rate::{Flow, Task, Tick};
use shared_types::ipc::{self, RpcServer, THRUSTER_CONTROL};
use shared_types::{thruster_op, write_fixed_str, ThrusterControlRequest, ThrusterControlResponse};

use crate::plc::link::{DropReason, OperatorState};

/// The operator service's port; the runtime calls one cycle per period.
pub struct OperatorModule {
    control: RpcServer<ThrusterControlRequest, ThrusterControlResponse>,
    op: Arc<OperatorState>,
}

impl OperatorModule {
    pub fn setup(op: Arc<OperatorState>, node: &ipc::IpcNode) -> Result<Self, ipc::IpcError> {
        Ok(Self {
            control: THRUSTER_CONTROL.server(node)?,
            op,
        })
    }
}

/// The answer to one operator request, after acting on it.
fn answer(op: &OperatorState, req: &ThrusterControlRequest) -> ThrusterControlResponse {
    let mut r = ThrusterControlResponse {
        status: 0,
        ..Default::default()
    };
    match req.op {
        thruster_op::ENABLE => match op.enable_refusal() {
            Some(why) => {
                r.status = 1;
                write_fixed_str(&mut r.detail, why);
            }
            None => {
                op.dropped.store(0, Ordering::SeqCst);
                op.enable.store(true, Ordering::SeqCst)
            }
        },
        thruster_op::DISABLE => op.enable.store(false, Ordering::SeqCst),
        thruster_op::RESET => op.reset_requested.store(true, Ordering::SeqCst),
        thruster_op::STATUS => {
            if let Some(d) = DropReason::from_raw(op.dropped.load(Ordering::SeqCst)) {
                write_fixed_str(&mut r.detail, d.text());
            }
        }
        _ => {
            r.status = 1;
            write_fixed_str(&mut r.detail, "unknown operation");
        }
    }
    r.feedback_cycles = op.feedback_cycles.load(Ordering::SeqCst);
    r.enable_requested = op.enable.load(Ordering::SeqCst) as u32;
    r.link_up = op.link_up.load(Ordering::SeqCst) as u32;
    r.plc_status = op.plc_status.load(Ordering::SeqCst);
    r
}

impl Task for OperatorModule {
    type Error = ipc::IpcError;

    fn run_cycle(&mut self, _tick: &Tick) -> Result<Flow, ipc::IpcError> {
        let op = &self.op;
        self.control.serve(|req| answer(op, req))?;
        Ok(Flow::Continue)
    }
}
