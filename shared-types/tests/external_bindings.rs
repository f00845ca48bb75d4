//! The bindings for other languages against the Rust definitions: the committed generated files
//! are what the Rust gives, ctypes and C lay every message out as Rust does, and a Python stage
//! (`python/examples/pd_controller.py`) answers a Rust controller's requests over iceoryx2.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use serde_json::Value;
use shared_types::frames::{ned_to_body_planar, wrap_to_pi};
use shared_types::ipc::{self, MOTION_STAGE_REPLY, MOTION_STAGE_REQUEST};
use shared_types::layout::{self, MessageLayout};
use shared_types::test_peers::python;
use shared_types::{external_stage, StageRequest};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn unique_prefix(tag: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "hft_{tag}_{}_{}_",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    )
}

#[test]
fn external_bindings_are_generated_from_the_rust_definitions() {
    for (rel, generated) in [
        (layout::PYTHON_MODULE_PATH, layout::python_module()),
        (layout::C_HEADER_PATH, layout::c_header()),
    ] {
        let committed = std::fs::read_to_string(repo(rel)).unwrap_or_default();
        if committed != generated {
            let line = committed
                .lines()
                .zip(generated.lines())
                .position(|(a, b)| a != b)
                .map_or_else(
                    || "its length".to_string(),
                    |i| {
                        format!(
                            "line {}: committed `{}`, generated `{}`",
                            i + 1,
                            committed.lines().nth(i).unwrap_or(""),
                            generated.lines().nth(i).unwrap_or("")
                        )
                    },
                );
            panic!(
                "{rel} is not what the Rust definitions generate (first difference at {line}). \
                 Regenerate it from the repository root with `{}` and commit the result",
                layout::REGENERATE
            );
        }
    }
}

/// {name: {size, align, type_name?, fields: [[name, offset, size], ...]}} as measured by a
/// foreign compiler, against the Rust layouts.
fn assert_layouts_equal(foreign: &str, measured: &Value, messages: &[MessageLayout]) {
    for m in messages {
        let got = &measured[m.name];
        assert!(got.is_object(), "{foreign}: {} missing", m.name);
        assert_eq!(got["size"], m.size, "{foreign}: size of {}", m.name);
        assert_eq!(got["align"], m.align, "{foreign}: alignment of {}", m.name);
        if let Some(name) = got.get("type_name") {
            assert_eq!(name, m.type_name, "{foreign}: type_name() of {}", m.name);
        }
        let fields = got["fields"].as_array().unwrap();
        let names: Vec<&str> = fields.iter().map(|f| f[0].as_str().unwrap()).collect();
        let expected: Vec<&str> = m.fields.iter().map(|f| f.name).collect();
        assert_eq!(names, expected, "{foreign}: fields of {}", m.name);
        for (f, g) in m.fields.iter().zip(fields) {
            assert_eq!(g[1], f.offset, "{foreign}: offset of {}.{}", m.name, f.name);
            assert_eq!(g[2], f.size, "{foreign}: size of {}.{}", m.name, f.name);
        }
    }
    println!(
        "{foreign}: {} messages, {} fields laid out as in Rust",
        messages.len(),
        messages.iter().map(|m| m.fields.len()).sum::<usize>()
    );
}

#[test]
fn external_ctypes_layouts_equal_rust() {
    let messages = layout::messages();
    let names: Vec<&str> = messages.iter().map(|m| m.name).collect();
    // messages.py must load with nothing but the standard library: iceoryx2 is made
    // unimportable.
    let script = r#"
import ctypes, json, sys
sys.modules["iceoryx2"] = None
sys.path.insert(0, sys.argv[1])
import holdfast.messages as m
out = {}
for name in json.loads(sys.argv[2]):
    cls = getattr(m, name)
    out[name] = {
        "size": ctypes.sizeof(cls),
        "align": ctypes.alignment(cls),
        "type_name": cls.type_name(),
        "fields": [[f, getattr(cls, f).offset, getattr(cls, f).size] for f, _ in cls._fields_],
    }
print(json.dumps(out))
"#;
    let out = Command::new(python())
        .arg("-c")
        .arg(script)
        .arg(repo("python"))
        .arg(serde_json::to_string(&names).unwrap())
        .output()
        .unwrap_or_else(|e| panic!("running {}: {e}", python()));
    assert!(
        out.status.success(),
        "{} failed to load python/holdfast/messages.py: {}",
        python(),
        String::from_utf8_lossy(&out.stderr)
    );
    let measured: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_layouts_equal("ctypes", &measured, &messages);
}

#[test]
fn external_c_header_layouts_equal_rust() {
    if !Command::new("cc")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
    {
        println!("skipped: no C compiler (`cc --version` fails)");
        return;
    }
    let messages = layout::messages();
    let mut c = String::from(
        "#include <stdio.h>\n#include \"holdfast_messages.h\"\n\nint main(void) {\n    printf(\"{\");\n",
    );
    for (i, m) in messages.iter().enumerate() {
        let t = format!("Holdfast{}", m.name);
        c += &format!(
            "    printf(\"{}\\\"{}\\\": {{\\\"size\\\": %zu, \\\"align\\\": %zu, \\\"fields\\\": [\", sizeof({t}), (size_t)_Alignof({t}));\n",
            if i == 0 { "" } else { ", " },
            m.name
        );
        for (j, f) in m.fields.iter().enumerate() {
            c += &format!(
                "    printf(\"{}[\\\"{}\\\", %zu, %zu]\", offsetof({t}, {}), sizeof((({t} *)0)->{}));\n",
                if j == 0 { "" } else { ", " },
                f.name,
                f.name,
                f.name
            );
        }
        c += "    printf(\"]}\");\n";
    }
    c += "    printf(\"}\\n\");\n    return 0;\n}\n";
    let dir = std::env::temp_dir().join(unique_prefix("cheader"));
    std::fs::create_dir_all(&dir).unwrap();
    let (src, exe) = (dir.join("layouts.c"), dir.join("layouts"));
    std::fs::write(&src, c).unwrap();
    let build = Command::new("cc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(repo("include"))
        .arg(&src)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap();
    assert!(
        build.status.success(),
        "include/holdfast_messages.h does not compile (its _Static_asserts check every size and \
         offset against Rust's):\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    let measured: Value = serde_json::from_slice(&run.stdout).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_layouts_equal("C (cc)", &measured, &messages);
}

/// The child is killed when the test ends, however it ends.
struct Peer(Child);

impl Drop for Peer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The PD law of `pd_controller.py` with its default gains, written again here: τ in {b} for
/// an estimate η̂ (heading ψ = η̂[2]), ν̂, b̂ and the reference position and velocity.
fn expected_pd_tau(r: &StageRequest) -> [f64; 3] {
    let (omega, zeta) = (0.06, 0.9);
    let psi = r.eta_hat[2];
    let (ex, ey) = ned_to_body_planar(
        psi,
        r.eta_hat[0] - r.reference_position[0],
        r.eta_hat[1] - r.reference_position[1],
    );
    let e = [ex, ey, wrap_to_pi(r.eta_hat[2] - r.reference_position[2])];
    let (vx, vy) = ned_to_body_planar(psi, r.reference_velocity[0], r.reference_velocity[1]);
    let nu_d = [vx, vy, r.reference_velocity[2]];
    let (bx, by) = ned_to_body_planar(psi, r.bias_hat[0], r.bias_hat[1]);
    let bias = [bx, by, r.bias_hat[2]];
    let mut tau = [0.0; 3];
    for k in 0..3 {
        let (kp, kd) = (
            r.inertia[k] * omega * omega,
            2.0 * zeta * omega * r.inertia[k],
        );
        tau[k] = -kp * e[k] - kd * (r.nu_hat[k] - nu_d[k]) - bias[k];
    }
    tau
}

fn request(cycle: u64) -> StageRequest {
    let k = cycle as f64;
    let reference = [120.0, -40.0, 0.3];
    let eta_hat = [
        reference[0] + 1.5 + 0.01 * k,
        reference[1] - 0.8,
        reference[2] + 0.2 + 0.001 * k,
    ];
    StageRequest {
        cycle,
        stage: external_stage::MOTION_CONTROLLER,
        thruster_count: 4,
        vessel_time_s: 0.1 * k,
        step_s: 0.1,
        budget_s: 0.02,
        pose: eta_hat,
        estimate_valid: 1,
        eta_hat,
        nu_hat: [0.055, -0.005, 0.0011],
        bias_hat: [2.0e3, -1.0e3, 3.0e4],
        reference_position: reference,
        reference_velocity: [0.05, 0.02, 0.001],
        setpoint: reference,
        inertia: [1.3e8, 1.9e8, 2.3e11],
        ..Default::default()
    }
}

#[test]
fn external_python_stage_answers_rust_requests() {
    let has_iceoryx2 = Command::new(python())
        .args(["-c", "import iceoryx2"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_iceoryx2 {
        println!(
            "skipped: {} cannot import iceoryx2 (`bash scripts/test` installs it into .venv-test/ \
             and names that interpreter in HOLDFAST_TEST_PYTHON)",
            python()
        );
        return;
    }
    let prefix = unique_prefix("pystage");
    let config = ipc::config_for_prefix(&prefix).unwrap();
    {
        let node = ipc::create_node("external-bindings-test", &config).unwrap();
        let mut requests = MOTION_STAGE_REQUEST.publisher(&node).unwrap();
        let mut replies = MOTION_STAGE_REPLY.subscriber(&node).unwrap();
        let mut peer = Peer(
            Command::new(python())
                .arg(repo("python/examples/pd_controller.py"))
                .args(["--prefix", &prefix])
                .env("PYTHONPATH", repo("python"))
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::inherit())
                .spawn()
                .unwrap_or_else(|e| panic!("starting {}: {e}", python())),
        );

        // Its heartbeat says it listens for requests.
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut heartbeat = None;
        while heartbeat.is_none() {
            assert!(
                Instant::now() < deadline,
                "no heartbeat from pd_controller.py within 30 s"
            );
            if let Some(status) = peer.0.try_wait().unwrap() {
                panic!("pd_controller.py exited before its heartbeat: {status}");
            }
            replies.wait(Duration::from_millis(100)).unwrap();
            replies
                .drain(|r| {
                    if r.cycle == 0 {
                        heartbeat = Some(*r);
                    }
                })
                .unwrap();
        }
        let beat = heartbeat.unwrap();
        assert_eq!(beat.stage, external_stage::MOTION_CONTROLLER);
        assert_eq!(
            beat.header.seq, 1,
            "the first heartbeat is the peer's first message"
        );

        let mut round_trips = Vec::new();
        for cycle in 1..=200u64 {
            let req = request(cycle);
            let start = Instant::now();
            let sent = requests.publish(req).unwrap();
            let deadline = start + Duration::from_secs(5);
            let mut reply = None;
            while reply.is_none() {
                replies
                    .drain(|r| {
                        if r.cycle == cycle {
                            reply = Some(*r);
                        } else {
                            assert_eq!(
                                r.cycle, 0,
                                "a reply to cycle {} while {cycle} waits",
                                r.cycle
                            );
                        }
                    })
                    .unwrap();
                if reply.is_some() {
                    break;
                }
                let now = Instant::now();
                assert!(now < deadline, "no reply to cycle {cycle} within 5 s");
                replies.wait(deadline - now).unwrap();
            }
            round_trips.push(start.elapsed());
            let reply = reply.unwrap();
            assert_eq!(reply.stage, external_stage::MOTION_CONTROLLER);
            assert_eq!(reply.thruster_count, req.thruster_count);
            assert_eq!(
                reply.header.source_time_ns, sent.source_time_ns,
                "the reply carries its request's source time"
            );
            let expected = expected_pd_tau(&req);
            for k in 0..3 {
                assert!(
                    (reply.tau[k] - expected[k]).abs() <= 1e-9 * expected[k].abs().max(1.0),
                    "cycle {cycle}: tau[{k}] = {} but the PD law gives {}",
                    reply.tau[k],
                    expected[k]
                );
            }
            if cycle == 1 {
                // Near the reference the position term dominates: each DOF is pushed back
                // against its error in {b}, by about Kp = M ω² times it.
                let (ex, ey) = ned_to_body_planar(
                    req.eta_hat[2],
                    req.eta_hat[0] - req.reference_position[0],
                    req.eta_hat[1] - req.reference_position[1],
                );
                let e = [ex, ey, req.eta_hat[2] - req.reference_position[2]];
                for k in 0..3 {
                    let kp_e = req.inertia[k] * 0.06 * 0.06 * e[k];
                    assert!(
                        reply.tau[k] * e[k] < 0.0,
                        "tau[{k}] = {} does not oppose the error {}",
                        reply.tau[k],
                        e[k]
                    );
                    assert!(
                        (0.8..1.2).contains(&(reply.tau[k].abs() / kp_e.abs())),
                        "tau[{k}] = {} is not about Kp·e = {kp_e}",
                        reply.tau[k]
                    );
                }
            }
        }
        let slow = round_trips
            .iter()
            .filter(|d| **d > Duration::from_millis(1))
            .count();
        round_trips.sort();
        let pct = |p: f64| {
            round_trips[((p * round_trips.len() as f64) as usize).min(round_trips.len() - 1)]
        };
        println!(
            "Python stage round trip over {} requests: p50 {:.0} µs, p99 {:.0} µs, max {:.0} µs, \
             {slow} over 1 ms",
            round_trips.len(),
            pct(0.50).as_secs_f64() * 1e6,
            pct(0.99).as_secs_f64() * 1e6,
            round_trips.last().unwrap().as_secs_f64() * 1e6
        );

        // SIGTERM stops it cleanly.
        // SAFETY: kill(2) on the pid of a child this test started and has not yet reaped.
        unsafe { libc::kill(peer.0.id() as i32, libc::SIGTERM) };
        let stop_deadline = Instant::now() + Duration::from_secs(5);
        let status = loop {
            if let Some(s) = peer.0.try_wait().unwrap() {
                break s;
            }
            assert!(
                Instant::now() < stop_deadline,
                "pd_controller.py did not stop within 5 s of SIGTERM"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(
            status.success(),
            "pd_controller.py exited with {status} on SIGTERM"
        );
    }
    ipc::remove_run_leftovers(&config).unwrap();
}
