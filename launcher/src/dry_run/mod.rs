//! Emulators of the basin's peers, for `holdfast basin --dry-run` (closed-loop: the body they
//! see and move is the plant) and `holdfast emulate` (one peer, the scripted body).

mod plant_body;

use std::net::{SocketAddr, TcpListener};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use anyhow::Context;
use hw_gateway::config::GatewayConfig;
use hw_gateway::emulator::{plc, qtm};
use shared_types::config::ProcessSetConfig;

use plant_body::PlantBody;

pub enum Emulator {
    Qtm {
        port: u16,
        config: qtm::QtmEmulatorConfig,
    },
    Plc {
        port: u16,
        config: plc::PlcEmulatorConfig,
    },
}

/// Starts both emulators on ephemeral 127.0.0.1 ports, and the body between them (the plant of
/// `set_file`, moved by the PLC emulator's drives, streamed by the QTM emulator), on threads that
/// live as long as the launcher. Returns their addresses.
pub fn start_emulators(set_file: &Path) -> anyhow::Result<(SocketAddr, SocketAddr)> {
    let set = ProcessSetConfig::load(set_file)?;
    let gateway_file = set.gateway_config.as_deref().with_context(|| {
        format!(
            "{}: a basin set needs `gateway_config`",
            set.source.display()
        )
    })?;
    let gateway = GatewayConfig::load(gateway_file)?;
    let body = PlantBody::new(&set, &gateway)
        .with_context(|| format!("the dry run's body (from {})", set.source.display()))?;
    let stop = Arc::new(AtomicBool::new(false));
    let q = TcpListener::bind("127.0.0.1:0")?;
    let p = TcpListener::bind("127.0.0.1:0")?;
    let (qa, pa) = (q.local_addr()?, p.local_addr()?);
    let pose = Arc::new(Mutex::new(None));
    let cfg = qtm::QtmEmulatorConfig {
        body: gateway.qtm.body.clone(),
        camera_rate_hz: gateway.qtm.rate_hz.max(1),
        dropout_every_s: 0.0,
        dropout_ms: 0.0,
        motion: qtm::BodyMotion::Driven(pose.clone()),
        // Below the set's loops (controller 80, gateway 70), above everything else.
        stream_priority: Some(60),
    };
    // The emulated PLC has the gateway's register map, and drives that take the calibration's
    // largest rpm.
    let plc_cfg = plc::PlcEmulatorConfig {
        command_start: gateway.plc.map.command_start,
        feedback_start: gateway.plc.map.feedback_start,
        max_rpm: gateway
            .plc
            .thruster
            .iter()
            .map(|c| c.max_rpm)
            .fold(0.0, f64::max),
        ..Default::default()
    };
    let registers = plc::PlcState::shared();
    let s = stop.clone();
    std::thread::spawn(move || qtm::run(q, cfg, s));
    let (s, r) = (stop.clone(), registers.clone());
    std::thread::spawn(move || plc::run_with(p, plc_cfg, s, r));
    std::thread::spawn(move || plant_body::drive(body, registers, pose, stop));
    Ok((qa, pa))
}

/// Runs one emulator in the foreground until Ctrl-C.
pub fn emulate(e: Emulator) -> anyhow::Result<()> {
    fixed_rate::signals::install_stop_handlers();
    let stop = Arc::new(AtomicBool::new(false));
    let (listener, what) = match &e {
        Emulator::Qtm { port, .. } => (TcpListener::bind(("127.0.0.1", *port))?, "QTM RT"),
        Emulator::Plc { port, .. } => (TcpListener::bind(("127.0.0.1", *port))?, "PLC Modbus/TCP"),
    };
    println!(
        "[holdfast] {what} emulator listening on {}",
        listener.local_addr()?
    );
    let s = stop.clone();
    let handle = match e {
        Emulator::Qtm { config, .. } => std::thread::spawn(move || qtm::run(listener, config, s)),
        Emulator::Plc { config, .. } => std::thread::spawn(move || plc::run(listener, config, s)),
    };
    while !fixed_rate::signals::stop_requested() && !handle.is_finished() {
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    stop.store(true, std::sync::atomic::Ordering::SeqCst);
    handle
        .join()
        .map_err(|_| anyhow::anyhow!("emulator thread panicked"))??;
    Ok(())
}
