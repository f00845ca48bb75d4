//! The basin side over real sockets: emulated QTM → hw-gateway → VesselState at full scale;
//! ThrustCommand → PLC registers; a PLC from another implementation (pymodbus); the PLC's
//! watchdog when the gateway is killed; a storm of garbage datagrams.

mod common;

use std::net::{SocketAddr, TcpListener, UdpSocket};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::*;
use hw_gateway::emulator::{plc, qtm};
use hw_gateway::plc::map::{self, status, Calibration};
use hw_gateway::plc::modbus::ModbusClient;
use shared_types::froude::{FroudeScale, Quantity};
use shared_types::ipc::{self, THRUSTER_CONTROL, THRUSTER_FEEDBACK, THRUST_COMMAND, VESSEL_STATE};
use shared_types::{thruster_op, validity, ThrustCommand, ThrusterControlRequest};

const LAMBDA: f64 = 50.0;

struct Emulators {
    qtm: SocketAddr,
    plc: SocketAddr,
    stop: Arc<AtomicBool>,
}

impl Drop for Emulators {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
    }
}

fn emulators(dropouts: bool) -> Emulators {
    let stop = Arc::new(AtomicBool::new(false));
    let q = TcpListener::bind("127.0.0.1:0").unwrap();
    let p = TcpListener::bind("127.0.0.1:0").unwrap();
    let (qa, pa) = (q.local_addr().unwrap(), p.local_addr().unwrap());
    let cfg = qtm::QtmEmulatorConfig {
        body: "tanker".into(),
        camera_rate_hz: 100,
        dropout_every_s: if dropouts { 2.0 } else { 0.0 },
        dropout_ms: if dropouts { 300.0 } else { 0.0 },
        motion: Default::default(),
        stream_priority: None,
    };
    let s = stop.clone();
    std::thread::spawn(move || qtm::run(q, cfg, s));
    let s = stop.clone();
    std::thread::spawn(move || {
        plc::run(
            p,
            plc::PlcEmulatorConfig {
                watchdog: Duration::from_millis(300),
                ..Default::default()
            },
            s,
        )
    });
    Emulators {
        qtm: qa,
        plc: pa,
        stop,
    }
}

fn gateway(prefix: &str, qtm: SocketAddr, plc: SocketAddr) -> Watched {
    let gateway = repo("config/gateway/basin.toml").display().to_string();
    let (qtm, plc) = (qtm.to_string(), plc.to_string());
    Watched::spawn(proc_command(
        "hw-gateway",
        prefix,
        &[
            "--gateway-config",
            &gateway,
            "--qtm-addr",
            &qtm,
            "--plc-addr",
            &plc,
        ],
    ))
}

fn control(
    node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>,
    op: u32,
) -> shared_types::ThrusterControlResponse {
    let client = THRUSTER_CONTROL.client(node).unwrap();
    // A gateway that is still starting has no server yet: ask again until it answers.
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        match client.call(
            ThrusterControlRequest { op, _reserved: 0 },
            Duration::from_secs(1),
        ) {
            Ok(r) => return r,
            Err(e) if Instant::now() >= end => panic!("thruster control: {e}"),
            Err(_) => {}
        }
    }
}

/// What an operator does before thrusters run: wait for the PLC link, reset a tripped
/// watchdog and wait until the PLC shows it cleared, then enable (which must be accepted).
fn reset_and_enable(node: &iceoryx2::prelude::Node<iceoryx2::prelude::ipc::Service>) {
    let ready = |r: &shared_types::ThrusterControlResponse| r.link_up != 0;
    assert!(
        wait_until(Duration::from_secs(5), || ready(&control(
            node,
            thruster_op::STATUS
        ))),
        "the PLC link never came up"
    );
    let r = control(node, thruster_op::STATUS);
    if r.plc_status & status::WATCHDOG_TRIPPED as u32 != 0 {
        control(node, thruster_op::RESET);
        assert!(
            wait_until(Duration::from_secs(3), || control(
                node,
                thruster_op::STATUS
            )
            .plc_status
                & status::WATCHDOG_TRIPPED as u32
                == 0),
            "the reset did not clear the watchdog"
        );
    }
    let r = control(node, thruster_op::ENABLE);
    assert_eq!(r.status, 0, "{}", shared_types::read_fixed_str(&r.detail));
}

fn read_plc(plc: SocketAddr) -> (Vec<u16>, Vec<u16>) {
    let mut c =
        ModbusClient::connect("127.0.0.1", plc.port(), 1, Duration::from_millis(500)).unwrap();
    (
        c.read_holding(0, 10).unwrap(),
        c.read_holding(100, 12).unwrap(),
    )
}

fn wait_until(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// A command as a live controller sends it: each one a new controller cycle (the gateway
/// treats commands whose cycle stops moving as a frozen controller).
fn command(thrust_kn: [f64; 4], azimuth_deg: [f64; 4]) -> ThrustCommand {
    static CYCLE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    let mut c = ThrustCommand {
        thruster_count: 4,
        controller_cycle: CYCLE.fetch_add(1, Ordering::SeqCst),
        ..Default::default()
    };
    for i in 0..4 {
        c.thrust_n[i] = thrust_kn[i] * 1e3;
        c.azimuth_rad[i] = azimuth_deg[i].to_radians();
    }
    c
}

#[test]
fn qtm_to_full_scale_state_and_commands_to_plc_registers() {
    let emu = emulators(false);
    let prefix = unique_prefix("basin");
    let mut gw = gateway(&prefix, emu.qtm, emu.plc);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", gw.output()));
    let node = ipc::create_node("basin-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();

    // States match the emulator's trajectory at full scale: positions × λ, heading, velocities × √λ.
    let mut checked = 0;
    let (mut max_pos, mut max_vel) = (0.0f64, 0.0f64);
    let end = Instant::now() + Duration::from_secs(3);
    while Instant::now() < end {
        states
            .drain(|s| {
                if !s.is_usable(validity::ALL) {
                    return;
                }
                // Stamped with its datagram's arrival, before it was published.
                assert!(
                    s.header.source_time_ns > 0 && s.header.source_time_ns < s.header.host_time_ns,
                    "{:?}",
                    s.header
                );
                let t = s.header.vessel_time_s / LAMBDA.sqrt();
                let (p, yaw_deg) = qtm::trajectory(t);
                let north = p[0] / 1000.0 * LAMBDA;
                let east = -p[1] / 1000.0 * LAMBDA;
                max_pos = max_pos
                    .max((s.eta[0] - north).abs())
                    .max((s.eta[1] - east).abs());
                assert!(
                    (s.eta[5] + yaw_deg.to_radians()).abs() < 1e-4,
                    "heading {} vs {}",
                    s.eta[5],
                    -yaw_deg.to_radians()
                );
                assert!(s.eta[3].abs() < 1e-5 && s.eta[4].abs() < 1e-5);
                // Velocity from the trajectory's derivative, into {b}, full scale.
                let dt = 1e-4;
                let (p2, _) = qtm::trajectory(t + dt);
                let (vn, ve) = (
                    (p2[0] - p[0]) / dt / 1000.0 * LAMBDA.sqrt(),
                    -(p2[1] - p[1]) / dt / 1000.0 * LAMBDA.sqrt(),
                );
                let (u, v) = shared_types::frames::ned_to_body_planar(s.eta[5], vn, ve);
                if t > 1.0 {
                    max_vel = max_vel.max((s.nu[0] - u).abs()).max((s.nu[1] - v).abs());
                }
                checked += 1;
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(checked > 150, "only {checked} states\n{}", gw.output());
    // f32 positions in mm: 0.1 mm model = 5 mm full scale; the velocity filter (1 s full scale)
    // lags a 0.9 m/s oscillation by a few cm/s.
    assert!(max_pos < 0.01, "position error {max_pos} m");
    assert!(max_vel < 0.1, "velocity error {max_vel} m/s");

    // Commands → PLC registers, for the calibration in config/gateway/basin.toml (while
    // enabled: disabled thrusters get zero rpm).
    reset_and_enable(&node);
    let thrust = [100.0, 150.0, -0.0, 200.0];
    let az = [90.0, 30.0, -45.0, 0.0];
    let cals = [(0.35, 0.06), (0.40, 0.07), (0.40, 0.07), (0.45, 0.09)];
    let scale = FroudeScale::new(LAMBDA, 1.025).unwrap();
    let expected_rpm: Vec<f64> = (0..4)
        .map(|i| {
            let cal = Calibration {
                kt: cals[i].0,
                diameter_m: cals[i].1,
                max_rpm: 4000.0,
                table: vec![],
            };
            cal.rpm_for_thrust(
                scale.to_model_scale(Quantity::Force, thrust[i] * 1e3),
                1000.0,
            )
            .round()
        })
        .collect();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    let mut sent = Vec::new();
    let mut hb = Vec::new();
    let landed = wait_until(Duration::from_secs(5), || {
        let mut c = command(thrust, az);
        c.header.vessel_time_s = 1.0;
        sent.push(commands.publish(c).unwrap());
        let (cmd, _) = read_plc(emu.plc);
        hb.push(cmd[0]);
        (0..4).all(|i| map::decode_rpm(cmd[2 + 2 * i]) == expected_rpm[i])
            && (cmd[3] as i16, cmd[5] as i16, cmd[7] as i16, cmd[9] as i16)
                == (9000, 3000, -4500, 0)
    });
    let (cmd, _) = read_plc(emu.plc);
    assert!(
        landed,
        "registers {cmd:?}, expected rpm {expected_rpm:?}\n{}",
        gw.output()
    );
    // Each write names the command it wrote and when the PLC acknowledged it; the chain's
    // source is the command's.
    let mut written = 0;
    feedback
        .drain(|f| {
            if f.command_host_ns == 0 {
                return;
            }
            let c = sent
                .iter()
                .find(|h| h.host_time_ns == f.command_host_ns)
                .unwrap_or_else(|| panic!("feedback names no command sent: {f:?}"));
            assert_eq!(f.header.source_time_ns, c.source_time_ns);
            assert!(f.written_ns > f.command_host_ns, "{f:?}");
            written += 1;
        })
        .unwrap();
    assert!(written > 0, "no write named its command\n{}", gw.output());
    // The tunnel's fixed 90° is sent whatever the command says; heartbeat advances every cycle.
    assert!(
        hb.windows(2).filter(|w| w[1] != w[0]).count() >= hb.len() / 2,
        "heartbeat {hb:?}"
    );
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(
        gw.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        gw.output()
    );
}

#[test]
fn killed_gateway_trips_the_plc_watchdog_and_restart_stays_disabled() {
    let emu = emulators(false);
    let prefix = unique_prefix("watchdog");
    let mut gw = gateway(&prefix, emu.qtm, emu.plc);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap();
    let node =
        ipc::create_node("watchdog-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    // The PLC starts tripped: nothing runs until the operator resets and enables.
    assert!(read_plc(emu.plc).1[2] & status::WATCHDOG_TRIPPED != 0);
    reset_and_enable(&node);
    let running = wait_until(Duration::from_secs(5), || {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        let (_, fb) = read_plc(emu.plc);
        fb[2] & status::SYS_ENABLED != 0 && map::decode_rpm(fb[3]).abs() > 100.0
    });
    assert!(
        running,
        "thrusters never ran: {:?}\n{}",
        read_plc(emu.plc),
        gw.output()
    );

    unsafe { libc::kill(gw.child.id() as i32, libc::SIGKILL) };
    let killed = Instant::now();
    gw.wait_exit(Duration::from_secs(2));
    assert!(wait_until(Duration::from_secs(2), || read_plc(emu.plc).1
        [2]
        & status::WATCHDOG_TRIPPED
        != 0));
    let tripped_after = killed.elapsed();
    assert!(
        tripped_after < Duration::from_millis(300 + 200),
        "tripped after {tripped_after:?} (watchdog 300 ms)"
    );
    assert!(
        wait_until(Duration::from_secs(2), || (0..4)
            .all(|i| map::decode_rpm(read_plc(emu.plc).1[3 + 2 * i]) == 0.0)),
        "rpm ramps to zero"
    );

    // A restarted gateway does not re-enable anything by itself: once it writes again (the
    // killed one's last control word is still in the registers until then) enable stays off.
    let mut gw2 = gateway(&prefix, emu.qtm, emu.plc);
    gw2.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap();
    let hb0 = read_plc(emu.plc).0[0];
    assert!(
        wait_until(Duration::from_secs(3), || read_plc(emu.plc).0[0] != hb0),
        "restarted gateway writes"
    );
    let end = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < end {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        let (cmd, fb) = read_plc(emu.plc);
        assert_eq!(
            cmd[1] & map::control::SYS_ENABLE,
            0,
            "the gateway asked for enable on its own"
        );
        assert!(
            fb[2] & status::WATCHDOG_TRIPPED != 0 && fb[2] & status::SYS_ENABLED == 0,
            "{fb:?}"
        );
        assert!((0..4).all(|i| map::decode_rpm(fb[3 + 2 * i]) == 0.0));
        std::thread::sleep(Duration::from_millis(50));
    }
    // Only an explicit reset and enable bring the thrusters back.
    reset_and_enable(&node);
    assert!(wait_until(Duration::from_secs(3), || {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        read_plc(emu.plc).1[2] & status::SYS_ENABLED != 0
    }));
    unsafe { libc::kill(gw2.child.id() as i32, libc::SIGTERM) };
    assert!(gw2.wait_exit(Duration::from_secs(5)).unwrap().success());
}

#[test]
fn pymodbus_plc_receives_commands_and_feedback_is_read_back() {
    shared_types::test_peers::require("pymodbus", "pymodbus");
    let mut server = Command::new(shared_types::test_peers::python())
        .arg(repo("hw-gateway/tests/peers/pymodbus_plc.py"))
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("the test peers' python runs");
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(server.stdout.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let port: u16 = line
        .trim()
        .strip_prefix("ready ")
        .unwrap_or_else(|| panic!("pymodbus: `{line}`"))
        .parse()
        .unwrap();
    let plc: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let emu = emulators(false);
    let prefix = unique_prefix("pymodbus");
    let mut gw = gateway(&prefix, emu.qtm, plc);
    let node =
        ipc::create_node("pymodbus-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    reset_and_enable(&node);
    let mut fb = None;
    let landed = wait_until(Duration::from_secs(8), || {
        commands
            .publish(command([0.0, 0.0, 0.0, 0.0], [90.0, -30.0, 60.0, 0.0]))
            .unwrap();
        fb = feedback
            .latest()
            .unwrap()
            .filter(|f| f.flags & shared_types::feedback_flags::LINK_LOST == 0)
            .or(fb);
        let mut c =
            ModbusClient::connect("127.0.0.1", port, 1, Duration::from_millis(500)).unwrap();
        let regs = c.read_holding(0, 10).unwrap();
        regs[1] & map::control::SYS_ENABLE != 0
            && (regs[5] as i16, regs[7] as i16) == (-3000, 6000)
            && fb.is_some()
    });
    let _ = server.kill();
    let _ = server.wait();
    assert!(
        landed,
        "pymodbus registers never held the command\n{}",
        gw.output()
    );
    // The preset feedback block: T1 1500 rpm at 90°, T2 800 rpm at −45°, T3 −600 rpm at 0°.
    let f = fb.unwrap();
    let r = 1.0 / LAMBDA.sqrt();
    assert!(
        (f.rpm[0] - 1500.0 * r).abs() < 1e-9
            && (f.rpm[1] - 800.0 * r).abs() < 1e-9
            && (f.rpm[2] + 600.0 * r).abs() < 1e-9,
        "{f:?}"
    );
    assert!(
        (f.azimuth_rad[0] - 90f64.to_radians()).abs() < 1e-9
            && (f.azimuth_rad[1] + 45f64.to_radians()).abs() < 1e-9
    );
    assert!(f.flags & shared_types::feedback_flags::ENABLED != 0);
    // Full-scale thrust from the model rpm through the calibration, × γλ³.
    let cal = Calibration {
        kt: 0.35,
        diameter_m: 0.06,
        max_rpm: 4000.0,
        table: vec![],
    };
    let expect = cal.thrust_for_rpm(1500.0, 1000.0) * 1.025 * LAMBDA.powi(3);
    assert!((f.thrust_n[0] - expect).abs() < 1e-6 * expect);
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    gw.wait_exit(Duration::from_secs(5));
}

#[test]
fn garbage_datagrams_are_counted_and_good_frames_still_publish() {
    let emu = emulators(false);
    let prefix = unique_prefix("fuzz");
    let mut gw = gateway(&prefix, emu.qtm, emu.plc);
    let line = gw
        .wait_for_line("frames on UDP port", Duration::from_secs(10))
        .unwrap();
    let udp_port: u16 = line.rsplit(' ').next().unwrap().parse().unwrap();
    let node = ipc::create_node("fuzz-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut x: u64 = 0xC0FFEE;
    let mut valid_during = 0;
    let start = Instant::now();
    let mut sent = 0u64;
    while start.elapsed() < Duration::from_secs(2) {
        for _ in 0..200 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let len = (x % 120) as usize;
            let mut b: Vec<u8> = (0..len).map(|i| (x >> (i % 57)) as u8).collect();
            if len >= 8 && x.is_multiple_of(3) {
                // Plausible headers: a data packet of the right size with garbage inside.
                b[0..4].copy_from_slice(&(len as u32).to_le_bytes());
                b[4..8].copy_from_slice(&3u32.to_le_bytes());
            }
            let _ = sock.send_to(&b, ("127.0.0.1", udp_port));
            sent += 1;
        }
        states
            .drain(|s| valid_during += s.is_usable(validity::ALL) as u64)
            .unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(sent > 50_000, "sent {sent}");
    assert!(
        valid_during > 50,
        "good frames kept publishing: {valid_during}\n{}",
        gw.output()
    );
    assert!(
        gw.child.try_wait().unwrap().is_none(),
        "gateway died\n{}",
        gw.output()
    );
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(
        gw.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        gw.output()
    );
    let summary = gw.output();
    // The garbage comes from the QTM host (127.0.0.1) but not from the port of its stream:
    // refused before parsing, and counted.
    let foreign: u64 = summary
        .split(" malformed, ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(
        foreign > 10_000,
        "datagrams not from the QTM stream counted: {foreign}\n{summary}"
    );
}

#[test]
fn basin_dry_run_rehearses_with_both_emulators() {
    let dir = temp_dir("dryrun");
    let set = dir.join("basin.toml");
    std::fs::write(
        &set,
        format!(
            "name = \"basin-dry\"\nvessel = \"{}\"\ncontroller_params = \"{}\"\ngateway_config = \"{}\"\nplant_config = \"{}\"\n\
             [[process]]\nname = \"hw-gateway\"\nprogram = \"hw-gateway\"\nrate_hz = 20.0\nlock_memory = false\n\
             [[process]]\nname = \"controller\"\nprogram = \"controller\"\nrate_hz = 70.710678\nlock_memory = false\n",
            repo("config/vessels/shuttle_tanker.toml").display(),
            repo("config/controller/shuttle_tanker.toml").display(),
            repo("config/gateway/basin.toml").display(),
            repo("config/plant/shuttle_tanker.toml").display()
        ),
    )
    .unwrap();
    let prefix = unique_prefix("dryrun");
    let mut cmd = Command::new(holdfast());
    cmd.args(["basin", "--dry-run", "--set"])
        .arg(&set)
        .arg("--ipc-prefix")
        .arg(&prefix);
    let mut l = Watched::spawn(cmd);
    l.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", l.output()));
    let node = ipc::create_node("dryrun-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    let mut commands = shared_types::ipc::THRUST_COMMAND.subscriber(&node).unwrap();
    let (mut valid, mut cmds) = (0, 0);
    // Until enough have arrived: the controller may still be starting (a loaded machine).
    let end = Instant::now() + Duration::from_secs(30);
    while Instant::now() < end && !(valid > 100 && cmds > 50) {
        states
            .drain(|s| {
                valid += (s.is_usable(validity::ALL)
                    && s.source() == shared_types::StateSource::Basin)
                    as u32
            })
            .unwrap();
        commands.drain(|_| cmds += 1).unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(
        valid > 100 && cmds > 50,
        "{valid} basin states, {cmds} commands\n{}",
        l.output()
    );
    let out = Command::new(holdfast())
        .args(["thrusters", "status", "--ipc-prefix", &prefix])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("PLC link up") && text.contains("WATCHDOG TRIPPED"),
        "{text}"
    );
    unsafe { libc::kill(l.child.id() as i32, libc::SIGTERM) };
    assert!(
        l.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        l.output()
    );
    // The gateway says how to start thrusters; the summary says the dry run proves nothing.
    let out = l.output();
    assert!(
        out.contains("`holdfast thrusters reset`, then `holdfast thrusters enable`"),
        "{out}"
    );
    assert!(
        out.contains("dry run: the emulated body is the plant"),
        "{out}"
    );
}

fn thrusters_cli(prefix: &str, action: &str) -> (bool, String) {
    holdfast_outcome(&["thrusters", action, "--ipc-prefix", prefix])
}

#[test]
fn after_a_watchdog_trip_reset_alone_never_restarts_the_thrusters() {
    let emu = emulators(false);
    let prefix = unique_prefix("trip");
    let mut gw = gateway(&prefix, emu.qtm, emu.plc);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap();
    let node = ipc::create_node("trip-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    assert!(wait_until(Duration::from_secs(5), || control(
        &node,
        thruster_op::STATUS
    )
    .link_up
        != 0));
    // The PLC starts tripped: enable is refused, with the reason.
    let r = control(&node, thruster_op::ENABLE);
    let why = shared_types::read_fixed_str(&r.detail).to_string();
    assert!(
        r.status != 0 && why.contains("watchdog is tripped"),
        "{why}"
    );
    // The CLI waits for the PLC and prints the state after the action.
    let (ok, text) = thrusters_cli(&prefix, "reset");
    assert!(ok && !text.contains("WATCHDOG TRIPPED"), "{text}");
    let (ok, text) = thrusters_cli(&prefix, "enable");
    assert!(ok && text.contains("ENABLED"), "{text}");
    assert!(wait_until(Duration::from_secs(3), || {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        map::decode_rpm(read_plc(emu.plc).1[3]).abs() > 100.0
    }));
    // Freeze the gateway past the watchdog (300 ms): the PLC trips.
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_millis(600));
    assert!(read_plc(emu.plc).1[2] & status::WATCHDOG_TRIPPED != 0);
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGCONT) };
    // The gateway sees the trip and drops the enable request; a reset clears the trip but
    // the thrusters stay off until a fresh enable.
    assert!(wait_until(Duration::from_secs(2), || control(
        &node,
        thruster_op::STATUS
    )
    .enable_requested
        == 0));
    let (ok, text) = thrusters_cli(&prefix, "reset");
    assert!(ok, "{text}");
    let end = Instant::now() + Duration::from_millis(1000);
    while Instant::now() < end {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        let (cmd, fb) = read_plc(emu.plc);
        assert_eq!(
            cmd[1] & map::control::SYS_ENABLE,
            0,
            "reset re-enabled: {cmd:?}"
        );
        assert!(fb[2] & status::SYS_ENABLED == 0, "{fb:?}");
        assert!(
            (0..4).all(|i| map::decode_rpm(cmd[2 + 2 * i]) == 0.0),
            "zero rpm while disabled: {cmd:?}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let (_, text) = thrusters_cli(&prefix, "status");
    assert!(
        text.contains("enable was dropped: the PLC watchdog tripped"),
        "{text}"
    );
    let (ok, text) = thrusters_cli(&prefix, "enable");
    assert!(ok && text.contains("ENABLED"), "{text}");
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(gw.wait_exit(Duration::from_secs(5)).unwrap().success());
}

#[test]
fn an_orderly_stop_writes_zero_rpm_and_clears_every_enable_bit() {
    let emu = emulators(false);
    let prefix = unique_prefix("orderly");
    let mut gw = gateway(&prefix, emu.qtm, emu.plc);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap();
    let node = ipc::create_node("orderly-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    reset_and_enable(&node);
    assert!(wait_until(Duration::from_secs(3), || {
        commands
            .publish(command([150.0, 150.0, 150.0, 150.0], [90.0, 0.0, 0.0, 0.0]))
            .unwrap();
        let (cmd, _) = read_plc(emu.plc);
        cmd[1] & map::control::SYS_ENABLE != 0 && map::decode_rpm(cmd[2]).abs() > 100.0
    }));
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(gw.wait_exit(Duration::from_secs(5)).unwrap().success());
    assert!(
        gw.output().contains("orderly stop: zero rpm written"),
        "{}",
        gw.output()
    );
    let (cmd, _) = read_plc(emu.plc);
    assert_eq!(cmd[1], 0, "control word after the stop: {cmd:?}");
    assert!(
        (0..4).all(|i| map::decode_rpm(cmd[2 + 2 * i]) == 0.0),
        "{cmd:?}"
    );
}

#[test]
fn enable_is_refused_while_the_plc_link_is_lost() {
    let emu = emulators(false);
    // Nothing listens here: the link never comes up.
    let dead: SocketAddr = {
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        l.local_addr().unwrap()
    };
    let prefix = unique_prefix("lost");
    let mut gw = gateway(&prefix, emu.qtm, dead);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap();
    let (ok, text) = thrusters_cli(&prefix, "enable");
    assert!(
        !ok && text.contains("refused: the PLC link is lost"),
        "{text}"
    );
    let (_, text) = thrusters_cli(&prefix, "status");
    assert!(text.contains("PLC link LOST"), "{text}");
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(gw.wait_exit(Duration::from_secs(5)).unwrap().success());
    assert!(
        gw.output().contains("could not write zero rpm"),
        "{}",
        gw.output()
    );
}

/// A TCP port whose listener never accepts and whose accept queue is full: a connect to it
/// hangs until its timeout (as to a PLC that is powered but not answering).
fn hanging_port() -> (SocketAddr, Vec<std::net::TcpStream>, i32) {
    // SAFETY: plain socket calls on a descriptor this function owns; the address is valid.
    unsafe {
        let fd = libc::socket(libc::AF_INET, libc::SOCK_STREAM, 0);
        assert!(fd >= 0);
        let mut addr: libc::sockaddr_in = std::mem::zeroed();
        addr.sin_family = libc::AF_INET as libc::sa_family_t;
        addr.sin_addr.s_addr = u32::from_ne_bytes([127, 0, 0, 1]);
        let len = std::mem::size_of::<libc::sockaddr_in>() as libc::socklen_t;
        assert_eq!(
            libc::bind(fd, &addr as *const _ as *const libc::sockaddr, len),
            0
        );
        assert_eq!(libc::listen(fd, 0), 0);
        let mut bound: libc::sockaddr_in = std::mem::zeroed();
        let mut blen = len;
        libc::getsockname(fd, &mut bound as *mut _ as *mut libc::sockaddr, &mut blen);
        let port = u16::from_be(bound.sin_port);
        let target: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        // Fill the accept queue; later handshakes are then dropped.
        let mut held = Vec::new();
        for _ in 0..3 {
            if let Ok(s) = std::net::TcpStream::connect_timeout(&target, Duration::from_millis(200))
            {
                held.push(s);
            }
        }
        (target, held, fd)
    }
}

#[test]
fn a_hanging_plc_connect_never_stalls_the_plc_cycle() {
    let emu = emulators(false);
    let (plc, _held, fd) = hanging_port();
    let prefix = unique_prefix("hang");
    // The bundled gateway file with a 1 s PLC timeout: a connect inline would stall a cycle
    // for a second.
    let dir = temp_dir("hang");
    let config = dir.join("gateway.toml");
    let bundled = std::fs::read_to_string(repo("config/gateway/basin.toml")).unwrap();
    assert!(bundled.contains("timeout_ms = 100\n"));
    std::fs::write(
        &config,
        bundled.replace("timeout_ms = 100\n", "timeout_ms = 1000\n"),
    )
    .unwrap();
    let (qtm, plc) = (emu.qtm.to_string(), plc.to_string());
    let mut gw = Watched::spawn(proc_command(
        "hw-gateway",
        &prefix,
        &[
            "--gateway-config",
            config.to_str().unwrap(),
            "--qtm-addr",
            &qtm,
            "--plc-addr",
            &plc,
        ],
    ));
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", gw.output()));
    let node = ipc::create_node("hang-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    std::thread::sleep(Duration::from_millis(200));
    feedback.drain(|_| {}).unwrap();
    // The PLC loop keeps cycling (a link-lost feedback each cycle) while every connect hangs
    // for its 1 s timeout: no gap near a second between cycles.
    let mut times = Vec::new();
    let end = Instant::now() + Duration::from_secs(3);
    while Instant::now() < end {
        feedback
            .drain(|f| {
                assert_ne!(
                    f.flags & shared_types::feedback_flags::LINK_LOST,
                    0,
                    "{f:?}"
                );
                times.push(f.header.host_time_ns);
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(10));
    }
    let worst_gap_ms = times
        .windows(2)
        .map(|w| (w[1] - w[0]) as f64 / 1e6)
        .fold(0.0, f64::max);
    assert!(
        times.len() > 50 && worst_gap_ms < 500.0,
        "{} PLC cycles in 3 s, worst gap {worst_gap_ms:.0} ms\n{}",
        times.len(),
        gw.output()
    );
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(
        gw.wait_exit(Duration::from_secs(10)).unwrap().success(),
        "{}",
        gw.output()
    );
    // SAFETY: closing the listener this test opened.
    unsafe { libc::close(fd) };
}

/// A reset must reach the PLC whatever the command rate: the gateway writes on each command, so
/// at 200 Hz a one-write FAULT_RESET pulse lasts 5 ms and mostly falls between two of the PLC's
/// 10 ms scans. Four fresh PLCs (each starts tripped), four resets, each must clear the trip.
#[test]
fn a_reset_reaches_the_plc_at_a_fast_command_rate() {
    for round in 0..4 {
        let emu = emulators(false);
        let prefix = unique_prefix("fastreset");
        let mut gw = gateway(&prefix, emu.qtm, emu.plc);
        gw.wait_for_line("QTM session with", Duration::from_secs(10))
            .unwrap_or_else(|| panic!("{}", gw.output()));
        let node =
            ipc::create_node("fastreset-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let feeder = {
            let (stop, prefix) = (stop.clone(), prefix.clone());
            std::thread::spawn(move || {
                let node =
                    ipc::create_node("fastreset-feed", &ipc::config_for_prefix(&prefix).unwrap())
                        .unwrap();
                let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
                while !stop.load(Ordering::SeqCst) {
                    commands.publish(command([0.0; 4], [0.0; 4])).unwrap();
                    std::thread::sleep(Duration::from_millis(5));
                }
            })
        };
        assert!(
            wait_until(Duration::from_secs(5), || control(
                &node,
                thruster_op::STATUS
            )
            .link_up
                != 0),
            "round {round}: the PLC link never came up"
        );
        control(&node, thruster_op::RESET);
        let cleared = wait_until(Duration::from_secs(2), || {
            control(&node, thruster_op::STATUS).plc_status & status::WATCHDOG_TRIPPED as u32 == 0
        });
        stop.store(true, Ordering::SeqCst);
        feeder.join().unwrap();
        unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
        gw.wait_exit(Duration::from_secs(5));
        assert!(cleared, "round {round}: the PLC never saw the reset");
    }
}

/// A QTM emulator on `listener` with its own stop flag; `dropout_ms` of every 3 s the body is
/// not seen (its frames carry NaN, as QTM sends an untracked body).
fn qtm_alone(listener: TcpListener, dropout_ms: f64) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let cfg = qtm::QtmEmulatorConfig {
        body: "tanker".into(),
        camera_rate_hz: 100,
        dropout_every_s: if dropout_ms > 0.0 { 3.0 } else { 0.0 },
        dropout_ms,
        motion: Default::default(),
        stream_priority: None,
    };
    let s = stop.clone();
    std::thread::spawn(move || qtm::run(listener, cfg, s));
    stop
}

/// The loss tiers of the position reference and the reconnect, through the gateway process:
/// a body QTM stops seeing is published stale after `loss.stale_after_ms` (50 ms), invalid after
/// `loss.invalid_after_ms` (500 ms), valid again when it is seen; a QTM that goes away gives
/// invalid states until the gateway has reconnected to the QTM that comes back on its port.
#[test]
fn a_lost_body_goes_stale_then_invalid_and_a_restarted_qtm_is_reconnected() {
    let emu = emulators(false);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let qtm_addr = listener.local_addr().unwrap();
    let first_qtm = qtm_alone(listener, 1200.0);
    let prefix = unique_prefix("loss");
    let mut gw = gateway(&prefix, qtm_addr, emu.plc);
    gw.wait_for_line("frames on UDP port", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", gw.output()));
    let node = ipc::create_node("loss-test", &ipc::config_for_prefix(&prefix).unwrap()).unwrap();
    let mut states = VESSEL_STATE.subscriber(&node).unwrap();
    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Seen {
        Valid,
        Stale,
        Invalid,
    }
    // The tiers in the order they were published over `for_s`, repeats collapsed.
    let watch = |states: &mut ipc::TopicSubscriber<shared_types::VesselState>, for_s: f64| {
        let mut seen: Vec<Seen> = Vec::new();
        let end = Instant::now() + Duration::from_secs_f64(for_s);
        while Instant::now() < end {
            states
                .drain(|s: &shared_types::VesselState| {
                    let tier = if s.validity == 0 {
                        Seen::Invalid
                    } else if s.validity & validity::STALE != 0 {
                        Seen::Stale
                    } else {
                        Seen::Valid
                    };
                    if seen.last() != Some(&tier) {
                        seen.push(tier);
                    }
                })
                .unwrap();
            std::thread::sleep(Duration::from_millis(5));
        }
        seen
    };
    // One dropout (1.2 s of every 3 s) and the frames after it.
    let tiers = watch(&mut states, 3.5);
    let dropout = tiers
        .windows(4)
        .any(|w| w == [Seen::Valid, Seen::Stale, Seen::Invalid, Seen::Valid]);
    assert!(
        dropout,
        "a 1.2 s dropout: valid, stale, invalid, valid again; saw {tiers:?}\n{}",
        gw.output()
    );
    // QTM goes away, and comes back on the same port.
    first_qtm.store(true, Ordering::SeqCst);
    std::thread::sleep(Duration::from_millis(300));
    let seen = watch(&mut states, 1.0);
    assert_eq!(seen.last(), Some(&Seen::Invalid), "without QTM: {seen:?}");
    let listener = TcpListener::bind(qtm_addr).unwrap();
    let second_qtm = qtm_alone(listener, 0.0);
    let seen = watch(&mut states, 6.0);
    assert_eq!(
        seen.last(),
        Some(&Seen::Valid),
        "after QTM came back: {seen:?}\n{}",
        gw.output()
    );
    second_qtm.store(true, Ordering::SeqCst);
    unsafe { libc::kill(gw.child.id() as i32, libc::SIGTERM) };
    assert!(
        gw.wait_exit(Duration::from_secs(5)).unwrap().success(),
        "{}",
        gw.output()
    );
    let out = gw.output();
    assert!(
        out.contains("QTM session with") && out.contains("reconnects"),
        "{out}"
    );
    let reconnects: u64 = out
        .split("invalid; ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0);
    assert!(reconnects >= 1, "the summary counts the reconnect: {out}");
}

/// A drive that stops following its command is reported failed in the thruster feedback (the
/// controller then deselects it and raises its alarm, as for a simulated failure:
/// controller/tests/thruster_failure.rs) within the follow monitor's grace time plus the
/// command ramp; the others are not. A PLC reset clears it. Contradictory status bits (an
/// emergency stop reported while enabled) are reported and the enable is dropped.
#[test]
fn a_drive_that_stops_following_is_failed_and_contradictory_status_is_reported() {
    let stop = Arc::new(AtomicBool::new(false));
    let q = TcpListener::bind("127.0.0.1:0").unwrap();
    let p = TcpListener::bind("127.0.0.1:0").unwrap();
    let (qa, pa) = (q.local_addr().unwrap(), p.local_addr().unwrap());
    let s = stop.clone();
    let cfg = qtm::QtmEmulatorConfig {
        body: "tanker".into(),
        camera_rate_hz: 100,
        dropout_every_s: 0.0,
        dropout_ms: 0.0,
        motion: Default::default(),
        stream_priority: None,
    };
    std::thread::spawn(move || qtm::run(q, cfg, s));
    let state = plc::PlcState::shared();
    let (s, st) = (stop.clone(), state.clone());
    std::thread::spawn(move || plc::run_with(p, plc::PlcEmulatorConfig::default(), s, st));
    let _emu = Emulators {
        qtm: qa,
        plc: pa,
        stop,
    };
    let prefix = unique_prefix("basin_follow");
    let mut gw = gateway(&prefix, qa, pa);
    gw.wait_for_line("QTM session with", Duration::from_secs(10))
        .unwrap_or_else(|| panic!("{}", gw.output()));
    let node = ipc::create_node(
        &ipc::tool_node_name("basin-follow-test"),
        &ipc::config_for_prefix(&prefix).unwrap(),
    )
    .unwrap();
    let mut commands = THRUST_COMMAND.publisher(&node).unwrap();
    let mut feedback = THRUSTER_FEEDBACK.subscriber(&node).unwrap();
    reset_and_enable(&node);
    use shared_types::feedback_flags as ff;
    // Runs `thrust` for `seconds` (or until `until` holds for a feedback); returns the flags of
    // the last feedback and when `until` first held.
    let mut run = |thrust: [f64; 4], seconds: f64, until: &dyn Fn(u32) -> bool| {
        let t0 = Instant::now();
        let (mut last, mut hit) = (0u32, None);
        while t0.elapsed().as_secs_f64() < seconds && hit.is_none() {
            commands
                .publish(command(thrust, [90.0, 30.0, -45.0, 0.0]))
                .unwrap();
            feedback
                .drain(|f| {
                    last = f.flags;
                    if hit.is_none() && until(f.flags) {
                        hit = Some(t0.elapsed());
                    }
                })
                .unwrap();
            std::thread::sleep(Duration::from_millis(20));
        }
        (last, hit)
    };
    let never = |_: u32| false;
    // Following: 3 s of steady thrust, no thruster failed.
    let (flags, _) = run([100.0, 150.0, 0.0, 200.0], 3.0, &never);
    assert_eq!(
        flags & ff::ENABLED,
        ff::ENABLED,
        "{flags:#x}\n{}",
        gw.output()
    );
    assert_eq!(flags & ff::THRUSTER_FAULT, 0, "{flags:#x}");
    // Thruster 2's drive freezes at 150 kN's rpm while it is asked for nothing.
    state.lock().unwrap().frozen_drives = 0b10;
    let failed_2 = |f: u32| f & ff::THRUSTER_FAULT != 0 && ff::faulted_thrusters(f) != 0;
    let (flags, after) = run([100.0, 0.0, 0.0, 200.0], 10.0, &failed_2);
    let after = after.unwrap_or_else(|| panic!("not reported failed: {flags:#x}\n{}", gw.output()));
    assert_eq!(
        ff::faulted_thrusters(flags),
        0b10,
        "only thruster 2: {flags:#x}"
    );
    // The command falls at the thruster's rate (27.5 kN/s full scale, √50 faster here) until
    // it is 15 % of max rpm away, then 1 s of grace.
    assert!(after < Duration::from_secs(4), "reported after {after:?}");
    eprintln!("thruster 2 reported failed {after:?} after its drive froze");
    // The drive repaired and the PLC reset: judged afresh, not failed.
    state.lock().unwrap().frozen_drives = 0;
    control(&node, thruster_op::RESET);
    let cleared = |f: u32| f & ff::THRUSTER_FAULT == 0;
    let (_, cleared_after) = run([100.0, 0.0, 0.0, 200.0], 3.0, &cleared);
    assert!(cleared_after.is_some(), "the reset did not clear it");
    // Emergency stop reported while enabled: contradictory, reported, enable dropped.
    state.lock().unwrap().forced_status = status::ESTOP;
    let inconsistent = |f: u32| f & ff::PLC_STATUS_INCONSISTENT != 0;
    let (flags, seen) = run([100.0, 0.0, 0.0, 200.0], 3.0, &inconsistent);
    assert!(seen.is_some(), "not reported: {flags:#x}\n{}", gw.output());
    let r = control(&node, thruster_op::STATUS);
    assert_eq!(r.enable_requested, 0, "the enable is dropped");
}
