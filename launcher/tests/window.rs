//! `holdfast window` as a user runs it: a forecast, time-domain confirmation of its steps
//! through the campaign engine, and a rerun that reuses the verdicts.

mod common;

use std::process::Command;

use common::{holdfast, repo, temp_dir};

#[test]
fn window_confirms_steps_in_the_time_domain_and_resumes() {
    let dir = temp_dir("window");
    let forecast = dir.join("calm.csv");
    std::fs::write(
        &forecast,
        "time_h,hs_m,tp_s,wave_from_deg,wind_m_s,wind_from_deg,current_m_s,current_towards_deg\n0,1.0,7,10,6,0,0.3,180\n3,1.5,8,20,8,10,0.4,200\n6,6.0,11,90,24,90,0.75,270\n",
    )
    .unwrap();
    let out = dir.join("out");
    let run = || {
        let o = Command::new(holdfast())
            .current_dir(repo(""))
            .args([
                "window",
                forecast.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--confirm",
                "all",
                "--confirm-duration-s",
                "420",
                "--min-duration-h",
                "6",
                "--threads",
                "2",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let text = run();
    // Two calm steps (6 h) hold in the time domain; the beam storm does not hold statically.
    assert!(text.contains("window 0.0 h to 6.0 h (6.0 h)"), "{text}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("window.json")).unwrap()).unwrap();
    let steps = json["steps"].as_array().unwrap();
    for s in &steps[..2] {
        let v = &s["confirmed"];
        assert_eq!(v["pass"], true, "{s}");
        assert!(v["samples"].as_u64().unwrap() > 1000 && v["max_offset_m"].as_f64().unwrap() < 5.0);
    }
    assert_eq!(steps[2]["holds"], false);
    assert!(
        steps[2]["confirmed"].is_null(),
        "a step that cannot hold statically is not run"
    );
    let recording = out.join("recordings/step_0000.mcap");
    let modified = std::fs::metadata(&recording).unwrap().modified().unwrap();
    // Each confirmation run says so as it ends, with an estimate of what is left.
    assert!(
        text.contains("confirming 2 of 3 steps")
            && text.contains("[2/2] step ")
            && text.contains(" s left)"),
        "{text}"
    );
    let verdicts = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| !l.starts_with('[') && !l.starts_with("confirming"))
            .map(String::from)
            .collect()
    };
    let again = run();
    assert_eq!(
        verdicts(&again),
        verdicts(&text),
        "a rerun gives the same answer"
    );
    assert!(!again.contains("confirming"), "{again}");
    assert_eq!(
        std::fs::metadata(&recording).unwrap().modified().unwrap(),
        modified,
        "and runs nothing again"
    );
}
