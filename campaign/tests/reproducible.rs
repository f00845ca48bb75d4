//! A campaign run is a pure function of its inputs: the same direction run twice — the second
//! time while busy threads load every core — gives byte-identical recordings. (A wall-clock
//! limit inside the allocator's solver once made runs depend on load.)

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use campaign::runner::Models;
use campaign::scenario::{Scenario, Variant};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

#[test]
fn the_same_run_under_load_gives_the_same_bytes() {
    let models = Models::load(
        &repo("config/vessels/shuttle_tanker.toml"),
        &repo("config/plant/shuttle_tanker.toml"),
        None,
    )
    .unwrap();
    let variant = Variant {
        name: "default".into(),
        folder: String::new(),
        controller_params: repo("config/controller/shuttle_tanker.toml"),
        controller: Default::default(),
    };
    let params = models.params_for(&variant).unwrap();
    let mut scenario =
        Scenario::load(&repo("config/scenarios/position_keeping_env1.toml")).unwrap();
    scenario.duration_s = 300.0;
    let sc = scenario.towards(90.0);
    let dir = std::env::temp_dir().join(format!("hf_repro_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (quiet, loaded) = (dir.join("quiet.mcap"), dir.join("loaded.mcap"));
    campaign::runner::run_with(&models, &params, &sc, &quiet).unwrap();
    let stop = AtomicBool::new(false);
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(2);
    std::thread::scope(|s| {
        for _ in 0..cores {
            s.spawn(|| {
                let mut x = 1u64;
                while !stop.load(Ordering::Relaxed) {
                    for _ in 0..10_000 {
                        x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                    }
                    std::hint::black_box(x);
                }
            });
        }
        let r = campaign::runner::run_with(&models, &params, &sc, &loaded);
        stop.store(true, Ordering::Relaxed);
        r.unwrap();
    });
    let (a, b) = (
        std::fs::read(&quiet).unwrap(),
        std::fs::read(&loaded).unwrap(),
    );
    assert!(a.len() > 100_000, "{} bytes", a.len());
    assert!(
        a == b,
        "recordings differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
    assert_eq!(
        campaign::campaign::checksum(&quiet).unwrap(),
        campaign::campaign::checksum(&loaded).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
