//! Levels 1 and 2 on the bundled shuttle tanker, end to end.

use std::path::{Path, PathBuf};

use capability::{run_quasi_static, Level, QuasiStaticInputs};
use plant_sim::plant::PlantFiles;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

#[test]
fn level1_on_the_bundled_tanker() {
    let f = PlantFiles::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        None,
    )
    .unwrap();
    let t = std::time::Instant::now();
    for level in [Level::One, Level::Two] {
        let r = run_quasi_static(&QuasiStaticInputs {
            vessel: &f.vessel,
            plant: &f.config,
            db: &f.db,
            level,
            step_deg: 10.0,
            threads: 2,
        })
        .unwrap();
        println!("{} in {:.1} s", r.notation, t.elapsed().as_secs_f64());
        for c in &r.cases {
            println!("{}: {:?}", c.case.name, c.numbers());
            println!("   wind {:?}", c.directions.iter().map(|d| (d.limiting_wind_m_s * 10.0).round() / 10.0).collect::<Vec<_>>());
        }
    }
}
