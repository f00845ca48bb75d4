//! The plant against independent numbers: the BEM dataset's own values, natural periods and
//! frequency-domain RAOs solved from the same data, the spectral mean drift, passivity, and
//! port/starboard symmetry.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use nalgebra::{Complex, Matrix6, Vector6};
use plant_sim::config::PlantConfig;
use plant_sim::cummins::{natural_frequency, rigid_body_mass, CumminsModel};
use plant_sim::environment::waves::WaveField;
use plant_sim::environment::{EnvironmentConfig, WaveConditions};
use plant_sim::hydro::HydroDatabase;
use plant_sim::plant::Plant;
use shared_types::config::VesselConfig;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

struct Setup {
    vessel: VesselConfig,
    config: PlantConfig,
    db: HydroDatabase,
}

impl Setup {
    /// The time-domain model of this vessel and plant file at step `dt_s`.
    fn model(&self, dt_s: f64) -> CumminsModel {
        CumminsModel::new(
            &self.vessel,
            &self.db,
            &self.config.radiation,
            &self.config.damping,
            dt_s,
        )
        .unwrap()
    }
}

fn setup() -> Setup {
    let vessel = VesselConfig::load(&repo("config/vessels/shuttle_tanker.toml")).unwrap();
    let config = PlantConfig::load(&repo("config/plant/shuttle_tanker.toml")).unwrap();
    let db = HydroDatabase::load(&config.hydrodynamics, config.base()).unwrap();
    Setup { vessel, config, db }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-12)
}

#[test]
fn reader_matches_the_generators_own_values() {
    let s = setup();
    let text =
        std::fs::read_to_string(repo("data/hydro/shuttle_tanker/check_values.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let f = |k: &str| v[k].as_f64().unwrap();
    let w = f("omega");
    let i =
        s.db.omegas
            .iter()
            .position(|x| (x - w).abs() < 1e-6)
            .expect("checked frequency in the data");
    // Capytaine's frame is x forward, y port, z up; {b} flips y and z (and so sway, heave,
    // pitch, yaw): diagonal terms keep their sign, surge-pitch changes it.
    assert!(close(s.db.added_mass[i][(2, 2)], f("A33"), 1e-5));
    assert!(close(s.db.damping[i][(1, 1)], f("B22"), 1e-5));
    assert!(close(s.db.added_mass[i][(0, 4)], -f("A15"), 1e-5));
    assert!(close(s.db.added_mass_infinite[(1, 1)], f("A_inf_22"), 1e-5));
    assert!(close(
        s.db.added_mass_zero.unwrap()[(1, 1)],
        f("A_zero_22"),
        1e-5
    ));
    for (k, key) in [(2, "C33"), (3, "C44"), (4, "C55")] {
        assert!(close(s.db.restoring[(k, k)], f(key), 1e-5), "{key}");
    }
    // β = 90° (towards port) in Capytaine is −90° in {b}; the file holds the conjugate
    // (e^{+iωt}) of Capytaine's e^{−iωt} value, and heave and sway flip sign.
    let h =
        s.db.headings_rad
            .iter()
            .position(|b| (b + PI / 2.0).abs() < 1e-9)
            .unwrap();
    let x3 = v["X3_re_im_capytaine"].as_array().unwrap();
    let x2 = v["X2_re_im_capytaine"].as_array().unwrap();
    let e =
        s.db.excitation_omegas
            .iter()
            .position(|x| (x - w).abs() < 1e-6)
            .unwrap();
    let got3 = s.db.excitation[e][h][2];
    let got2 = s.db.excitation[e][h][1];
    assert!(
        close(got3.re, -x3[0].as_f64().unwrap(), 1e-5)
            && close(got3.im, x3[1].as_f64().unwrap(), 1e-5),
        "{got3}"
    );
    assert!(
        close(got2.re, -x2[0].as_f64().unwrap(), 1e-5)
            && close(got2.im, x2[1].as_f64().unwrap(), 1e-5),
        "{got2}"
    );
    let dh =
        s.db.drift_headings_rad
            .iter()
            .position(|b| (b + PI / 2.0).abs() < 1e-9)
            .unwrap();
    let d =
        s.db.drift_omegas
            .iter()
            .position(|x| (x - w).abs() < 1e-6)
            .unwrap();
    assert!(close(s.db.drift[d][dh][1], -f("drift_sway_beta90"), 1e-5));
    // The mass the generator chose is the vessel file's.
    assert!(close(s.vessel.mass.mass_kg, f("mass_kg"), 0.003));
}

/// Natural frequency of the mode dominated by DOF k: the eigenvalue ω² of
/// (M_RB + A(ω))⁻¹ C nearest the guess, iterated so that A is taken at the frequency found
/// (all six DOFs coupled, as the time-domain model is).
fn coupled_natural_frequency(s: &Setup, model: &CumminsModel, k: usize) -> f64 {
    let mrb = rigid_body_mass(&s.vessel);
    let c = *model.restoring();
    let mut w = natural_frequency(&s.db, &mrb, k);
    for _ in 0..50 {
        let m = mrb + s.db.added_mass_at(w);
        let ev = (m.try_inverse().unwrap() * c).complex_eigenvalues();
        let lambda = ev
            .iter()
            .map(|z| z.re)
            .filter(|re| *re > 0.0)
            .min_by(|a, b| (a - w * w).abs().total_cmp(&(b - w * w).abs()))
            .unwrap();
        w = lambda.sqrt();
    }
    w
}

/// Period from the zero crossings of a decaying oscillation (mean of the first few).
fn crossing_period(x: &[f64], dt: f64) -> f64 {
    let mut crossings = Vec::new();
    for i in 1..x.len() {
        if x[i - 1] > 0.0 && x[i] <= 0.0 || x[i - 1] < 0.0 && x[i] >= 0.0 {
            let t = (i - 1) as f64 * dt + dt * x[i - 1] / (x[i - 1] - x[i]);
            crossings.push(t);
        }
    }
    assert!(crossings.len() >= 4, "too few crossings");
    let n = crossings.len().min(7);
    2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64
}

#[test]
fn free_decay_periods_match_the_data() {
    let s = setup();
    for (k, initial, what) in [(2usize, 0.5, "heave"), (3, 5f64.to_radians(), "roll")] {
        let mut m = s.model(0.05);
        m.eta[k] = initial;
        let mut x = Vec::new();
        for _ in 0..(120.0 / 0.05) as usize {
            m.step([0.0; 6]);
            x.push(m.eta[k]);
        }
        let measured = crossing_period(&x, 0.05);
        let expected = 2.0 * PI / coupled_natural_frequency(&s, &m, k);
        println!("{what}: time domain {measured:.3} s, frequency domain {expected:.3} s");
        assert!(
            close(measured, expected, 0.02),
            "{what}: {measured:.3} s vs {expected:.3} s"
        );
    }
}

/// Soft horizontal springs (surge, sway, yaw; natural periods of a minute, far below the wave
/// frequencies tested) that keep the
/// heading from wandering in the regular-wave runs: a free body's yaw drifts tens of degrees,
/// and the RAO is then compared at the wrong heading. The same springs are in both domains.
fn mooring(s: &Setup) -> [f64; 3] {
    let mrb = rigid_body_mass(&s.vessel);
    let a0 = s.db.added_mass_zero.unwrap();
    let w = 2.0 * PI / 60.0;
    [
        w * w * (mrb[(0, 0)] + a0[(0, 0)]),
        w * w * (mrb[(1, 1)] + a0[(1, 1)]),
        w * w * (mrb[(5, 5)] + a0[(5, 5)]),
    ]
}

/// Frequency-domain response per unit amplitude at ω, relative heading β.
fn rao(s: &Setup, model: &CumminsModel, w: f64, beta: f64) -> [Complex<f64>; 6] {
    let mrb = rigid_body_mass(&s.vessel);
    let a = s.db.added_mass_at(w);
    let b = s.db.damping_at(w) + model.added_damping();
    let mut c = *model.restoring();
    let k = mooring(s);
    c[(0, 0)] += k[0];
    c[(1, 1)] += k[1];
    c[(5, 5)] += k[2];
    let h: nalgebra::Matrix6<Complex<f64>> = Matrix6::from_fn(|i, j| {
        Complex::new(c[(i, j)] - w * w * (mrb[(i, j)] + a[(i, j)]), w * b[(i, j)])
    });
    let (i0, j0, t) = plant_sim::hydro::heading_weights(&s.db.headings_rad, beta);
    let xs = s.db.excitation_at(w);
    let x = Vector6::from_fn(|m, _| xs[i0][m] * (1.0 - t) + xs[j0][m] * t);
    let r = h.try_inverse().unwrap() * x;
    std::array::from_fn(|m| r[m])
}

/// Amplitude of the ω component of x(t) over the samples given (least squares on sin and cos).
fn amplitude(x: &[f64], t0: f64, dt: f64, w: f64) -> f64 {
    let (mut sc, mut ss, mut cc, mut xc, mut xs) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let t = t0 + i as f64 * dt;
        let (s, c) = (w * t).sin_cos();
        sc += s * c;
        ss += s * s;
        cc += c * c;
        xc += v * c;
        xs += v * s;
    }
    let det = cc * ss - sc * sc;
    let a = (xc * ss - xs * sc) / det;
    let b = (xs * cc - xc * sc) / det;
    a.hypot(b)
}

#[test]
fn regular_wave_response_matches_the_frequency_domain_rao() {
    let s = setup();
    let beta = 135f64.to_radians();
    let dt = 0.05;
    for w in [0.7, 0.4, 1.0] {
        let mut m = s.model(dt);
        let waves = WaveField::regular(1.0, w, beta.to_degrees(), &s.db);
        let total = 700.0;
        let start = 400.0;
        // η over the fitting window, per DOF.
        let mut all: [Vec<f64>; 6] = Default::default();
        let spring = mooring(&s);
        for k in 0..(total / dt) as usize {
            let t = k as f64 * dt;
            let l = waves.loads(t + 0.5 * dt, m.eta[0], m.eta[1], m.eta[5]);
            // The wave builds up over 100 s so the start leaves no large transient.
            let ramp = (t / 100.0).min(1.0);
            let mut tau = l.first_order.map(|f| f * ramp);
            tau[0] -= spring[0] * m.eta[0];
            tau[1] -= spring[1] * m.eta[1];
            tau[5] -= spring[2] * m.eta[5];
            m.step(tau);
            if t + dt >= start {
                for d in 0..6 {
                    all[d].push(m.eta[d]);
                }
            }
        }
        let expected = rao(&s, &m, w, beta);
        let t0 = (start / dt).ceil() * dt;
        let mean_heading = all[5].iter().sum::<f64>() / all[5].len() as f64;
        assert!(
            mean_heading.abs() < 1f64.to_radians(),
            "heading wandered to {:.2}°",
            mean_heading.to_degrees()
        );
        for (dof, name) in [(2usize, "heave"), (3, "roll"), (4, "pitch")] {
            let got = amplitude(&all[dof], t0, dt, w);
            let want = expected[dof].norm();
            println!("ω {w}: {name} {got:.5} vs RAO {want:.5}");
            assert!(
                close(got, want, 0.03),
                "ω {w} {name}: time domain {got:.5}, RAO {want:.5}"
            );
        }
    }
}

#[test]
fn kernel_recovers_zero_frequency_added_mass_and_is_passive() {
    let s = setup();
    let mut m = s.model(0.05);
    let a0 = m
        .kernel()
        .zero_frequency_added_mass(&s.db.added_mass_infinite);
    let bem = s.db.added_mass_zero.unwrap();
    for k in 0..6 {
        println!(
            "A({k},{k}): IRF {:.4e}, BEM {:.4e}",
            a0[(k, k)],
            bem[(k, k)]
        );
        assert!(
            close(a0[(k, k)], bem[(k, k)], 0.05),
            "DOF {k}: {:.4e} vs {:.4e}",
            a0[(k, k)],
            bem[(k, k)]
        );
    }
    // One hour unexcited from an initial velocity in every DOF: the vessel never gains energy.
    m.nu = [0.5, 0.5, 0.3, 0.02, 0.01, 0.005];
    m.eta[2] = 0.3;
    let e0 = m.energy();
    let mut max_e: f64 = 0.0;
    for _ in 0..(3600.0 / 0.05) as usize {
        m.step([0.0; 6]);
        max_e = max_e.max(m.energy());
    }
    assert!(
        max_e <= e0 * 1.001,
        "energy grew from {e0:.4e} to {max_e:.4e}"
    );
    assert!(
        m.energy() < 0.01 * e0,
        "and it decays: {:.4e} of {e0:.4e}",
        m.energy()
    );
}

#[test]
fn one_hour_mean_drift_matches_the_spectral_integral() {
    let s = setup();
    for dir in [90.0, 180.0] {
        let c = WaveConditions {
            hs_m: 1.5,
            tp_s: 8.0,
            gamma: 3.3,
            direction_deg: dir,
            seed: 7,
            components: 200,
            drift: true,
            first_order: false,
        };
        let waves = WaveField::new(&c, &s.db);
        // Components carry the spectrum's energy over their band.
        let m0 = waves.component_m0();
        assert!(close(m0, 1.5 * 1.5 / 16.0, 0.03), "m0 {m0}");
        let dt = 0.5;
        let n = (3600.0 / dt) as usize;
        let mut mean = [0.0; 3];
        for k in 0..n {
            let l = waves.loads(k as f64 * dt, 0.0, 0.0, 0.0);
            for i in 0..3 {
                mean[i] += l.drift[i] / n as f64;
            }
        }
        let expected = waves.spectral_mean_drift(&s.db, 0.0);
        let main = if dir == 90.0 { 1 } else { 0 };
        println!(
            "towards {dir}°: mean drift {:?} vs 2∫SD {:?}",
            mean, expected
        );
        assert!(
            close(mean[main], expected[main], 0.10),
            "{dir}°: {:.1} vs {:.1}",
            mean[main],
            expected[main]
        );
    }
}

fn env(dir: f64) -> EnvironmentConfig {
    let text = format!(
        "[waves]\nhs_m = 1.5\ntp_s = 8.0\ndirection_deg = {dir}\nseed = 3\n[wind]\nspeed_m_s = 5.0\ndirection_deg = {dir}\n[current]\nspeed_m_s = 0.5\ndirection_deg = {dir}\n"
    );
    toml::from_str(&text).unwrap()
}

#[test]
fn mirrored_environment_gives_a_mirrored_response() {
    let s = setup();
    let mut a = Plant::new(&s.vessel, &s.config, &s.db, &env(30.0), 0.05).unwrap();
    let mut b = Plant::new(&s.vessel, &s.config, &s.db, &env(-30.0), 0.05).unwrap();
    let (mut err, mut size) = ([0.0f64; 6], [0.0f64; 6]);
    // Mirror about the x–z plane: x, z, θ keep their sign; y, φ, ψ flip.
    let sign = [1.0, -1.0, 1.0, -1.0, 1.0, -1.0];
    for _ in 0..(600.0 / 0.05) as usize {
        a.step();
        b.step();
        let (sa, sb) = (a.state(), b.state());
        for k in 0..6 {
            assert!(sa.eta[k].is_finite() && sb.eta[k].is_finite());
            err[k] = err[k].max((sa.eta[k] - sign[k] * sb.eta[k]).abs());
            size[k] = size[k].max(sa.eta[k].abs());
        }
    }
    assert!(size[1] > 1.0, "the environment moved the vessel: {size:?}");
    // The data files carry 7 significant digits and the hull mesh is mirror-symmetric, but
    // the interior lid Capytaine generates is not exactly: after 10 minutes each DOF must
    // mirror within 0.3 % of its own excursion (a sign error in any load is 100 %).
    for k in 0..6 {
        assert!(
            err[k] <= 3e-3 * size[k] + 1e-9,
            "DOF {k}: mirror mismatch {:.3e} for excursion {:.3e}",
            err[k],
            size[k]
        );
    }
}

#[test]
fn bad_data_and_bad_commands() {
    let s = setup();
    // A missing data file is named.
    let mut src = s.config.hydrodynamics.clone();
    src.wamit = PathBuf::from("no/such/tanker");
    let e = HydroDatabase::load(&src, s.config.base()).unwrap_err();
    assert!(
        e.to_string().contains("no/such/tanker.1") && e.to_string().contains("cannot read"),
        "{e}"
    );
    // A garbled line is named with its line number.
    let dir = std::env::temp_dir().join(format!("hf_garbled_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src_dir = repo("data/hydro/shuttle_tanker");
    for ext in ["1", "3", "hst", "8"] {
        std::fs::copy(
            src_dir.join(format!("tanker.{ext}")),
            dir.join(format!("t.{ext}")),
        )
        .unwrap();
    }
    let mut text = std::fs::read_to_string(dir.join("t.hst")).unwrap();
    text = text.replacen("3", "x", 1);
    std::fs::write(dir.join("t.hst"), &text).unwrap();
    let mut src = s.config.hydrodynamics.clone();
    src.wamit = dir.join("t");
    let e = HydroDatabase::load(&src, Path::new("/")).unwrap_err();
    assert!(e.to_string().contains("t.hst:") && e.line > 0, "{e}");

    // Random commands, NaN among them: rejected and counted, and the state stays finite.
    let mut p = Plant::new(&s.vessel, &s.config, &s.db, &env(0.0), 0.05).unwrap();
    let mut cmd = shared_types::ThrustCommand {
        thruster_count: 4,
        ..Default::default()
    };
    let mut rejected = 0;
    for k in 0..4000u64 {
        for i in 0..4 {
            cmd.thrust_n[i] = match (k + i as u64) % 7 {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => 1e12,
                _ => ((k * 7919 + i as u64 * 104729) % 600_000) as f64 - 300_000.0,
            };
            cmd.azimuth_rad[i] = (k as f64) * 0.37;
        }
        if !p.command(&cmd) {
            rejected += 1;
        }
        p.step();
        let st = p.state();
        assert!(
            st.eta.iter().chain(&st.nu).all(|v| v.is_finite()),
            "step {k}: {st:?}"
        );
    }
    assert_eq!(p.rejected_commands(), rejected);
    assert!(rejected > 1000);
}
