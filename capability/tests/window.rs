//! `holdfast window` against the capability envelope: a forecast that climbs Table 2-1 from
//! beam seas and comes down again must have its windows open exactly at the rows the Level 2
//! capability number of that direction says the vessel holds.

use std::path::{Path, PathBuf};

use capability::{
    run_quasi_static, run_window, Confirm, HeadingChoice, Level, QuasiStaticInputs, SeaState,
    WindowOptions,
};
use plant_sim::plant::PlantFiles;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn options(wcsf: bool) -> WindowOptions {
    WindowOptions {
        heading: HeadingChoice {
            nominal_deg: 0.0,
            range_deg: 0.0,
        },
        wcsf,
        min_duration_h: 6.0,
        max_offset_m: 5.0,
        max_heading_deg: 3.0,
        load_factor: 1.25,
        marginal_utilisation: 0.8,
        confirm: Confirm::None,
        confirm_duration_s: 3600.0,
        transient_s: 300.0,
        gamma: 1.0,
        controller_params: repo("config/controller/shuttle_tanker.toml"),
        threads: 2,
        shard: campaign::shard::Shard::ALL,
    }
}

#[test]
fn windows_open_and_close_where_the_capability_envelope_says() {
    let (vessel, plant) = (
        repo("config/vessels/shuttle_tanker.toml"),
        repo("config/plant/shuttle_tanker.toml"),
    );
    let f = PlantFiles::load(&vessel, &plant, None).unwrap();
    let envelope = run_quasi_static(&QuasiStaticInputs {
        vessel: &f.vessel,
        plant: &f.config,
        db: &f.db,
        level: Level::Two,
        step_deg: 10.0,
        threads: 2,
    })
    .unwrap();
    let beam = envelope
        .directions_deg
        .iter()
        .position(|d| *d == 60.0)
        .unwrap();
    let intact = envelope.cases[0].directions[beam].number;
    let wcsf = envelope.wcsf.as_ref().unwrap()[beam];
    assert!(
        (2..8).contains(&intact),
        "the test wants a number inside the climb: {intact}"
    );
    // Rows 1..=8 and back down, 3 h apart, everything from 60° off the bow of a vessel heading
    // north: waves and wind from 060°, current towards 240°.
    let rows: Vec<u8> = (1..=8).chain((1..8).rev()).collect();
    let dir = std::env::temp_dir().join(format!("hf_window_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from(
        "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s,current_towards_deg\n",
    );
    for (k, n) in rows.iter().enumerate() {
        let s = SeaState::of_number(*n);
        csv += &format!(
            "{},{},{},60,{},60,{},240\n",
            3 * k,
            s.hs_m,
            s.tp_s,
            s.wind_m_s,
            s.current_m_s
        );
    }
    let forecast = dir.join("climb.csv");
    std::fs::write(&forecast, csv).unwrap();
    for (use_wcsf, number) in [(false, intact), (true, wcsf)] {
        let out = dir.join(format!("out_{use_wcsf}"));
        std::fs::create_dir_all(&out).unwrap();
        let r = run_window(&forecast, &vessel, &plant, &options(use_wcsf), &out).unwrap();
        for (k, s) in r.steps.iter().enumerate() {
            assert_eq!(
                s.ok,
                rows[k] <= number,
                "wcsf {use_wcsf}: step {k} (row {}) vs number {number}",
                rows[k]
            );
        }
        // By hand: open while the row is at most the number — on the way up from 0 h until the
        // step after the last good one, and on the way down from the first good one to the end.
        let up_end = 3.0 * f64::from(number);
        let down_start = 3.0 * (15 - usize::from(number)) as f64;
        let expect: Vec<(f64, f64)> = if number == 0 {
            vec![]
        } else {
            vec![(0.0, up_end), (down_start, 45.0)]
        };
        let got: Vec<(f64, f64)> = r.windows.iter().map(|w| (w.start_h, w.end_h)).collect();
        assert_eq!(got, expect, "wcsf {use_wcsf}, number {number}");
        for w in &r.windows {
            assert_eq!(w.long_enough, w.duration_h >= 6.0);
        }
        assert!(out.join("window.md").exists() && out.join("timeline.svg").exists());
    }
}

#[test]
fn a_bad_forecast_names_the_line_and_the_column() {
    let dir = std::env::temp_dir().join(format!("hf_window_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.csv");
    std::fs::write(&f, "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s,current_towards_deg\n0,1,8,0,5,0,0.5,0\n3,x,8,0,5,0,0.5,0\n").unwrap();
    let e = capability::load_forecast(&f).unwrap_err().to_string();
    assert!(e.contains("bad.csv:3") && e.contains("hs_m"), "{e}");
    std::fs::write(
        &f,
        "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s\n0,1,8,0,5,0,0.5\n",
    )
    .unwrap();
    let e = capability::load_forecast(&f).unwrap_err().to_string();
    assert!(e.contains("current_towards_deg"), "{e}");
    std::fs::write(&f, "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s,current_towards_deg\n3,1,8,0,5,0,0.5,0\n0,1,8,0,5,0,0.5,0\n").unwrap();
    let e = capability::load_forecast(&f).unwrap_err().to_string();
    assert!(e.contains("time_h") && e.contains("increase"), "{e}");
    std::fs::write(&f, "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s,current_towards_deg\n0,1,8,0,NaN,0,0.5,0\n3,1,8,0,5,0,0.5,0\n").unwrap();
    let e = capability::load_forecast(&f).unwrap_err().to_string();
    assert!(e.contains("wind_m_s") && e.contains("finite"), "{e}");
}
