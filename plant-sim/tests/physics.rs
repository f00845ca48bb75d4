//! The plant against its data and against itself: the reader against the generator's own
//! values, passivity in the time domain, the slowly varying drift's mean, and port/starboard
//! symmetry. The checks against independent physical numbers are `plant_check.rs`.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use plant_sim::config::PlantConfig;
use plant_sim::cummins::CumminsModel;
use plant_sim::environment::waves::WaveField;
use plant_sim::environment::{EnvironmentConfig, WaveConditions};
use plant_sim::plant::Plant;
use shared_types::config::VesselConfig;
use vessel_model::HydroDatabase;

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
    let db = HydroDatabase::load(&config.hydrodynamics, config.base(), &vessel.mass).unwrap();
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

#[test]
fn the_unexcited_vessel_never_gains_energy() {
    let s = setup();
    let mut m = s.model(0.05);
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
    let e = HydroDatabase::load(&src, s.config.base(), &s.vessel.mass).unwrap_err();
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
    let e = HydroDatabase::load(&src, Path::new("/"), &s.vessel.mass).unwrap_err();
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

#[test]
fn physically_impossible_data_is_refused_before_a_step() {
    let s = setup();
    // Negative added mass large enough to make M_RB + A(∞) indefinite in sway.
    let mut db = s.db.clone();
    db.added_mass_infinite[(1, 1)] = -5.0 * s.vessel.mass.mass_kg;
    let e = CumminsModel::new(&s.vessel, &db, &s.config.radiation, &s.config.damping, 0.05)
        .err()
        .expect("refused");
    assert!(
        matches!(
            e,
            plant_sim::cummins::ModelError::MassNotPositiveDefinite(_)
        ) && e.to_string().contains("not positive definite"),
        "{e}"
    );
    // A hull that does not float.
    let mut db = s.db.clone();
    db.restoring[(2, 2)] = -1.0;
    let e = CumminsModel::new(&s.vessel, &db, &s.config.radiation, &s.config.damping, 0.05)
        .err()
        .expect("refused");
    assert!(
        matches!(e, plant_sim::cummins::ModelError::NoHeaveStiffness(_))
            && e.to_string().contains("C33"),
        "{e}"
    );
}
