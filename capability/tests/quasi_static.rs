//! Level 1 on the bundled shuttle tanker, end to end, checked against what must hold whatever
//! the numbers: the hull and thrusters are symmetric about the centreline, so the Level 1
//! loads mirror exactly and so must the capability; losing thrusters never helps; the notation
//! is the rule applied to the table.

use std::path::{Path, PathBuf};

use capability::{consequences, run_quasi_static, within_bow_sector, Level, QuasiStaticInputs};
use plant_sim::environment::EnvironmentConfig;
use plant_sim::plant::PlantFiles;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn files() -> PlantFiles {
    PlantFiles::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        None,
    )
    .unwrap()
}

#[test]
fn level1_on_the_bundled_tanker_mirrors_and_orders_its_cases() {
    let f = files();
    let r = run_quasi_static(&QuasiStaticInputs {
        vessel: &f.vessel,
        plant: &f.config,
        db: &f.db,
        level: Level::One,
        step_deg: 10.0,
        threads: 2,
    })
    .unwrap();
    assert_eq!(r.directions_deg.len(), 36);
    assert_eq!(
        r.cases.len(),
        1 + f.vessel.thrusters.len(),
        "intact + one group per thruster"
    );
    for c in &r.cases {
        let n = c.numbers();
        for k in 1..36 {
            assert_eq!(
                n[k],
                n[36 - k],
                "{}: {}° vs {}°: {n:?}",
                c.case.name,
                10 * k,
                360 - 10 * k
            );
            let (a, b) = (&c.directions[k], &c.directions[36 - k]);
            assert!(
                (a.limiting_wind_m_s - b.limiting_wind_m_s).abs() < 0.2,
                "{}: wind {}°",
                c.case.name,
                10 * k
            );
        }
        for d in &c.directions {
            assert!(d.total_utilisation <= 1.0 + 1e-9, "{}: {d:?}", c.case.name);
            assert!(d.number < 11 || d.failing_load_kn.is_none());
        }
    }
    let intact = r.cases[0].numbers();
    let wcsf = r.wcsf.clone().unwrap();
    for g in &r.cases[1..] {
        for (k, n) in g.numbers().iter().enumerate() {
            assert!(
                *n <= intact[k],
                "{} at {}°: {n} vs intact {}",
                g.case.name,
                10 * k,
                intact[k]
            );
            assert!(wcsf[k] <= *n);
        }
    }
    // Beam seas are the hardest for a ship: the lowest number is at 90° or 270° ± 40°.
    let lowest = *intact.iter().min().unwrap();
    assert!((50..=130).any(|d| intact[d / 10] == lowest));
    assert!(
        intact[0] > lowest + 3 && intact[18] > lowest + 3,
        "{intact:?}"
    );
    // The notation is the rule applied to the table.
    let bow = r
        .directions_deg
        .iter()
        .zip(&intact)
        .filter(|(d, _)| within_bow_sector(**d))
        .map(|(_, n)| *n)
        .min()
        .unwrap();
    assert_eq!((r.notation.a, r.notation.b), (bow, lowest));
    assert_eq!(r.notation.d, wcsf.iter().copied().min());
    println!("{}", r.notation);
}

#[test]
fn losing_the_only_aft_azimuth_is_the_single_point_of_failure_in_beam_seas() {
    // The paper's tanker has one thruster aft that can push sideways (T3): without it no
    // side force aft balances the bow thrusters' yaw moment, so beam seas cannot be held.
    let f = files();
    let env = EnvironmentConfig::load(&repo("config/environments/env1_45deg.toml")).unwrap();
    let c = consequences(
        &QuasiStaticInputs {
            vessel: &f.vessel,
            plant: &f.config,
            db: &f.db,
            level: Level::Two,
            step_deg: 30.0,
            threads: 2,
        },
        &env,
        "Env.1",
        1.0,
        60.0,
    )
    .unwrap();
    assert!(
        c.cases[0].1.iter().all(|r| r.holds),
        "the intact vessel holds Env.1 (the sweep shows it)"
    );
    let spof = c.single_points_of_failure();
    let beam = spof.iter().find(|(d, _)| *d == 90.0).unwrap();
    assert_eq!(
        beam.1,
        vec!["loss of T3 aft azimuth".to_string()],
        "{spof:?}"
    );
    let t3 = &c
        .cases
        .iter()
        .find(|(k, _)| k.name == "loss of T3 aft azimuth")
        .unwrap()
        .1;
    let at90 = t3.iter().find(|r| r.direction_deg == 90.0).unwrap();
    assert!(!at90.holds && at90.drift_off_m > 0.0, "{at90:?}");
    // Head seas need no side force: every case holds them.
    assert!(c.cases.iter().all(|(_, rows)| rows[0].holds));
}

#[test]
fn missing_capability_inputs_are_named() {
    let f = files();
    let run = |vessel: &shared_types::config::VesselConfig, step_deg: f64| {
        run_quasi_static(&QuasiStaticInputs {
            vessel,
            plant: &f.config,
            db: &f.db,
            level: Level::One,
            step_deg,
            threads: 1,
        })
        .map(|_| ())
        .unwrap_err()
        .to_string()
    };
    let mut no_hull = f.vessel.clone();
    no_hull.hull = None;
    let e = run(&no_hull, 10.0);
    assert!(e.contains("[hull]") && e.contains("bow_angle_deg"), "{e}");
    let mut no_dnv = f.vessel.clone();
    no_dnv.thrusters[2].dnv = None;
    let e = run(&no_dnv, 10.0);
    assert!(
        e.contains("T3 aft azimuth") && e.contains("[thruster.dnv]"),
        "{e}"
    );
    let e = run(&f.vessel, 15.0);
    assert!(e.contains("10°"), "{e}");
}
