//! The second bundled vessel, the platform supply vessel, keeps station: its bundled campaign
//! (config/campaigns/position_keeping_psv.toml: Env.1 from 8 directions, 900 s each, metrics
//! after the scenario's 300 s transient) run by `holdfast campaign` with the PSV's vessel and
//! plant files, about 10 s of wall time on 2 cores.

mod common;

use common::{holdfast_ok, repo, temp_dir};

/// Measured on the bundled files (2026-12-22): worst max offset 1.37 m (environment towards
/// 90° and 270°, beam on), worst heading 1.71° (135° and 225°). The bounds are about twice
/// that: room for model changes that move the numbers a little, while a lost or badly tuned
/// loop (offsets of tens of metres) or a heading control that no longer holds fails.
const MAX_OFFSET_M: f64 = 3.0;
const MAX_HEADING_DEG: f64 = 3.5;

#[test]
fn the_supply_vessel_keeps_station_in_env1_from_every_direction() {
    let out = temp_dir("psv_campaign").join("out");
    let text = holdfast_ok(&[
        "campaign",
        repo("config/campaigns/position_keeping_psv.toml")
            .to_str()
            .unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--vessel",
        repo("config/vessels/supply_vessel.toml").to_str().unwrap(),
        "--plant-config",
        repo("config/plant/supply_vessel.toml").to_str().unwrap(),
    ]);
    assert!(text.contains("8/8 runs"), "{text}");
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let dirs = metrics[0]["directions"].as_array().unwrap();
    assert_eq!(dirs.len(), 8);
    for d in dirs {
        let f = |k: &str| d[k].as_f64().unwrap();
        let (dir, offset, heading) = (
            f("direction_deg"),
            f("max_position_offset_m"),
            f("max_heading_offset_deg"),
        );
        println!("towards {dir:5.1}°: max offset {offset:.2} m, max heading {heading:.2}°");
        assert!(
            offset < MAX_OFFSET_M,
            "towards {dir}°: offset {offset:.2} m"
        );
        assert!(
            heading < MAX_HEADING_DEG,
            "towards {dir}°: heading {heading:.2}°"
        );
        assert_eq!(d["sequence_gaps"].as_u64(), Some(0), "towards {dir}°");
    }
    let _ = std::fs::remove_dir_all(out.parent().unwrap());
}
