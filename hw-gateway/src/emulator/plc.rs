//! A thruster PLC on Modbus/TCP with the default map: a latched heartbeat watchdog (starts
//! tripped; reset only by a rising FAULT_RESET edge while the heartbeat is alive), enable bits,
//! clamping and slew limits; while tripped or not enabled, rpm ramps to 0 and azimuth holds.
//! Writes to the feedback block are refused with exception 2.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use crate::plc::map::{control, feedback, status, COMMAND_LEN, FEEDBACK_LEN};

#[derive(Debug, Clone)]
pub struct PlcEmulatorConfig {
    pub watchdog: Duration,
    pub max_rpm: f64,
    /// rpm per second, up and down.
    pub rpm_rate: f64,
    /// degrees per second.
    pub slew_deg_s: f64,
    pub command_start: u16,
    pub feedback_start: u16,
}

impl Default for PlcEmulatorConfig {
    fn default() -> Self {
        Self {
            watchdog: Duration::from_millis(300),
            max_rpm: 3000.0,
            rpm_rate: 6000.0,
            slew_deg_s: 85.0,
            command_start: 0,
            feedback_start: 100,
        }
    }
}

/// The PLC's memory: holding registers. Shared with whatever the drives move (a plant-backed
/// body reads the feedback block: the drives' actual rpm and azimuth).
pub struct PlcState {
    pub registers: [u16; 256],
    /// Faults a test can give the emulated PLC while it runs: drives that no longer follow
    /// their commands (bit i = thruster i, from 0: shaft speed and azimuth stay where they
    /// are), and STATUS bits set whatever the PLC's state (e.g. an emergency stop reported
    /// while enabled).
    pub frozen_drives: u8,
    pub forced_status: u16,
}

impl PlcState {
    pub fn shared() -> Arc<Mutex<PlcState>> {
        Arc::new(Mutex::new(PlcState {
            registers: [0; 256],
            frozen_drives: 0,
            forced_status: 0,
        }))
    }
}

fn handle(
    stream: &mut TcpStream,
    state: &Mutex<PlcState>,
    cfg: &PlcEmulatorConfig,
) -> std::io::Result<()> {
    loop {
        let mut head = [0u8; 7];
        stream.read_exact(&mut head)?;
        let len = u16::from_be_bytes([head[4], head[5]]) as usize;
        if !(2..=260).contains(&len) {
            return Ok(());
        }
        let mut pdu = vec![0u8; len - 1];
        stream.read_exact(&mut pdu)?;
        let reply: Vec<u8> = {
            let mut st = state.lock().expect("emulator state");
            let be = |i: usize| u16::from_be_bytes([pdu[i], pdu[i + 1]]);
            match pdu.first() {
                Some(3) if pdu.len() >= 5 => {
                    let (start, count) = (be(1) as usize, be(3) as usize);
                    if count == 0 || count > 125 || start + count > 256 {
                        vec![0x83, 2]
                    } else {
                        let mut r = vec![3, (2 * count) as u8];
                        for k in start..start + count {
                            r.extend(st.registers[k].to_be_bytes());
                        }
                        r
                    }
                }
                Some(16) if pdu.len() >= 6 => {
                    let (start, count) = (be(1) as usize, be(3) as usize);
                    let fb = cfg.feedback_start as usize;
                    let writes_feedback = start < fb + FEEDBACK_LEN as usize && start + count > fb;
                    if count == 0
                        || start + count > 256
                        || pdu.len() < 6 + 2 * count
                        || writes_feedback
                    {
                        vec![0x90, 2]
                    } else {
                        for k in 0..count {
                            st.registers[start + k] = be(6 + 2 * k);
                        }
                        let mut r = vec![16];
                        r.extend((start as u16).to_be_bytes());
                        r.extend((count as u16).to_be_bytes());
                        r
                    }
                }
                Some(f) => vec![f | 0x80, 1],
                None => return Ok(()),
            }
        };
        let mut frame = head[..4].to_vec();
        frame.extend(((reply.len() + 1) as u16).to_be_bytes());
        frame.push(head[6]);
        frame.extend(reply);
        stream.write_all(&frame)?;
    }
}

/// The PLC scan: watchdog, enable, ramps, feedback. Runs every 10 ms.
fn scan(state: &Mutex<PlcState>, cfg: &PlcEmulatorConfig, stop: &AtomicBool) {
    let dt = 0.01;
    let (c0, f0) = (cfg.command_start as usize, cfg.feedback_start as usize);
    let mut last_hb = None;
    let mut hb_changed = Instant::now();
    let mut tripped = true;
    let mut last_reset_bit = false;
    let mut alive: u16 = 0;
    let mut rpm = [0.0f64; 4];
    let mut az = [0.0f64; 4];
    while !stop.load(Ordering::Relaxed) {
        {
            let mut st = state.lock().expect("emulator state");
            let (frozen, forced) = (st.frozen_drives, st.forced_status);
            let r = &mut st.registers;
            let hb = r[c0];
            if last_hb != Some(hb) {
                last_hb = Some(hb);
                hb_changed = Instant::now();
            }
            let age = hb_changed.elapsed();
            let heartbeat_alive = age <= cfg.watchdog && last_hb.is_some();
            if !heartbeat_alive {
                tripped = true;
            }
            let word = r[c0 + 1];
            let reset_bit = word & control::FAULT_RESET != 0;
            if reset_bit && !last_reset_bit && heartbeat_alive {
                tripped = false;
            }
            last_reset_bit = reset_bit;
            let sys = word & control::SYS_ENABLE != 0 && !tripped;
            let mut st_bits = 0u16;
            let mut clamped = false;
            for i in 0..4 {
                let on = sys && word & control::thruster_enable(i) != 0;
                let want_raw = r[c0 + 2 + 2 * i] as i16 as f64;
                let want = if on {
                    want_raw.clamp(-cfg.max_rpm, cfg.max_rpm)
                } else {
                    0.0
                };
                clamped |= on && want != want_raw;
                let step = cfg.rpm_rate * dt;
                let follows = frozen & (1 << i) == 0;
                if follows {
                    rpm[i] += (want - rpm[i]).clamp(-step, step);
                }
                if on && follows {
                    let want_az = r[c0 + 3 + 2 * i] as i16 as f64 / 100.0;
                    let want_az = want_az.clamp(-180.0, 180.0);
                    let mut d = want_az - az[i];
                    d = (d + 540.0).rem_euclid(360.0) - 180.0;
                    let turn = cfg.slew_deg_s * dt;
                    az[i] += d.clamp(-turn, turn);
                    az[i] = (az[i] + 540.0).rem_euclid(360.0) - 180.0;
                }
                if rpm[i].abs() > 0.5 {
                    st_bits |= status::thruster_running(i);
                }
                r[f0 + feedback::FIRST_THRUSTER + 2 * i] = (rpm[i].round() as i16) as u16;
                r[f0 + feedback::FIRST_THRUSTER + 2 * i + 1] =
                    ((az[i] * 100.0).round() as i16) as u16;
            }
            if sys {
                st_bits |= status::SYS_ENABLED;
            }
            if tripped {
                st_bits |= status::WATCHDOG_TRIPPED;
            }
            if clamped {
                st_bits |= status::CMD_CLAMPED;
            }
            alive = alive.wrapping_add(1);
            r[f0 + feedback::HB_ECHO] = hb;
            r[f0 + feedback::PLC_ALIVE] = alive;
            r[f0 + feedback::STATUS] = st_bits | forced;
            r[f0 + feedback::HB_AGE_MS] = age.as_millis().min(u16::MAX as u128) as u16;
        }
        std::thread::sleep(Duration::from_secs_f64(dt));
    }
    let _ = COMMAND_LEN;
}

/// Serves Modbus clients on `listener` and runs the scan until `stop` is set.
pub fn run(
    listener: TcpListener,
    cfg: PlcEmulatorConfig,
    stop: Arc<AtomicBool>,
) -> std::io::Result<()> {
    run_with(listener, cfg, stop, PlcState::shared())
}

/// [`run`] on registers that the caller also reads.
pub fn run_with(
    listener: TcpListener,
    cfg: PlcEmulatorConfig,
    stop: Arc<AtomicBool>,
    state: Arc<Mutex<PlcState>>,
) -> std::io::Result<()> {
    {
        let (state, cfg, stop) = (state.clone(), cfg.clone(), stop.clone());
        std::thread::spawn(move || scan(&state, &cfg, &stop));
    }
    listener.set_nonblocking(true)?;
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((mut tcp, _)) => {
                tcp.set_nonblocking(false)?;
                tcp.set_nodelay(true).ok();
                let (state, cfg) = (state.clone(), cfg.clone());
                std::thread::spawn(move || {
                    let _ = handle(&mut tcp, &state, &cfg);
                });
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
