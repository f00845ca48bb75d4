//! Vessel and process-set files: the bundled ones load, and bad ones fail naming file, key and
//! reason.

use std::path::{Path, PathBuf};

use shared_types::config::{ConfigError, ProcessSetConfig, Program, ThrusterKind, VesselConfig};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

const GOOD_VESSEL: &str = r#"
name = "t"
[main_dimensions]
lpp_m = 100.0
beam_m = 20.0
draught_m = 6.0
displacement_kg = 1e7
[mass]
mass_kg = 1e7
cog_m = [0.0, 0.0, 0.0]
radii_of_gyration_m = [7.0, 25.0, 25.0]
[[thruster]]
name = "bow"
kind = "tunnel"
position_m = [40.0, 0.0]
max_thrust_n = 1e5
thrust_rate_n_per_s = 1e4
[[thruster]]
name = "aft"
kind = "azimuth"
position_m = [-40.0, 0.0]
max_thrust_n = 2e5
thrust_rate_n_per_s = 2e4
slew_rate_deg_per_s = 10.0
"#;

const GOOD_SET: &str = r#"
name = "s"
vessel = "v.toml"
plant_config = "p.toml"
[[process]]
name = "plant-sim"
program = "plant-sim"
rate_hz = 20.0
[[process]]
name = "controller"
program = "controller"
rate_hz = 10.0
priority = 80
"#;

fn assert_names(e: &ConfigError, file: &str, key: &str, reason_part: &str) {
    assert_eq!(e.file, PathBuf::from(file));
    assert_eq!(e.key, key, "{e}");
    assert!(
        e.reason.contains(reason_part),
        "reason `{}` lacks `{reason_part}`",
        e.reason
    );
    let shown = e.to_string();
    assert!(shown.starts_with(&format!("{file}: {key}: ")), "{shown}");
}

fn vessel_err(text: &str) -> ConfigError {
    VesselConfig::parse(Path::new("bad_vessel.toml"), text).expect_err("should be rejected")
}

fn set_err(text: &str) -> ConfigError {
    ProcessSetConfig::parse(Path::new("bad_set.toml"), text).expect_err("should be rejected")
}

#[test]
fn bundled_vessel_is_the_papers_tanker() {
    let v = VesselConfig::load(&repo("config/vessels/shuttle_tanker.toml")).unwrap();
    assert_eq!(v.thrusters.len(), 4);
    let t: Vec<_> = v
        .thrusters
        .iter()
        .map(|t| (t.kind, t.x_m, t.max_thrust_n))
        .collect();
    assert_eq!(
        t,
        vec![
            (ThrusterKind::Tunnel, 60.59, 246e3),
            (ThrusterKind::Azimuth, 57.00, 275e3),
            (ThrusterKind::Azimuth, -40.34, 275e3),
            (ThrusterKind::Propeller, -61.17, 480e3),
        ]
    );
    assert!((v.thrusters[0].fixed_azimuth_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!((v.thrusters[1].slew_rate_rad_per_s - 12f64.to_radians()).abs() < 1e-12);
    assert_eq!(v.thrusters[1].max_astern_thrust_n, 0.0);
    assert_eq!(v.mass.mass_kg, 21.402e6);
}

#[test]
fn bundled_sets_load() {
    for (file, programs) in [
        (
            "config/sets/sim.toml",
            [Program::PlantSim, Program::Controller, Program::Recorder],
        ),
        (
            "config/sets/basin.toml",
            [Program::HwGateway, Program::Controller, Program::Recorder],
        ),
    ] {
        let s = ProcessSetConfig::load(&repo(file)).unwrap();
        let got: Vec<_> = s.processes.iter().map(|p| p.program).collect();
        assert_eq!(got, programs);
        VesselConfig::load(&s.vessel).unwrap();
    }
}

#[test]
fn missing_key() {
    let text = GOOD_VESSEL.replacen("max_thrust_n = 2e5\n", "", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[1].max_thrust_n",
        "missing field",
    );
    let text = GOOD_VESSEL.replacen("lpp_m = 100.0\n", "", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "main_dimensions.lpp_m",
        "missing field",
    );
    let text = GOOD_SET.replacen("rate_hz = 10.0\n", "", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[1].rate_hz",
        "missing field",
    );
}

#[test]
fn wrong_type() {
    let text = GOOD_VESSEL.replacen("max_thrust_n = 1e5", "max_thrust_n = \"lots\"", 1);
    let e = vessel_err(&text);
    assert_names(
        &e,
        "bad_vessel.toml",
        "thruster[0].max_thrust_n",
        "invalid type",
    );
    assert!(e.reason.contains("line 16"), "{e}");
    let text = GOOD_SET.replacen("priority = 80", "priority = \"high\"", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[1].priority",
        "invalid type",
    );
}

#[test]
fn negative_thrust_limit() {
    let text = GOOD_VESSEL.replacen("max_thrust_n = 2e5", "max_thrust_n = -2e5", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[1].max_thrust_n",
        "> 0",
    );
}

#[test]
fn unknown_thruster_kind() {
    let text = GOOD_VESSEL.replacen("kind = \"tunnel\"", "kind = \"paddle\"", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[0].kind",
        "unknown variant `paddle`",
    );
}

#[test]
fn duplicate_thruster_name() {
    let text = GOOD_VESSEL.replacen("name = \"aft\"", "name = \"bow\"", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[1].name",
        "duplicate thruster name `bow`",
    );
}

#[test]
fn misspelt_key_and_misplaced_azimuth_keys() {
    let text = GOOD_VESSEL.replacen(
        "max_thrust_n = 1e5",
        "max_thrust_n = 1e5\nmax_thrust_kn = 100",
        1,
    );
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[0].max_thrust_kn",
        "unknown field",
    );
    let text = GOOD_VESSEL.replacen(
        "max_thrust_n = 1e5",
        "max_thrust_n = 1e5\nslew_rate_deg_per_s = 5.0",
        1,
    );
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[0].slew_rate_deg_per_s",
        "only for azimuth",
    );
    let text = GOOD_VESSEL.replacen("slew_rate_deg_per_s = 10.0\n", "", 1);
    assert_names(
        &vessel_err(&text),
        "bad_vessel.toml",
        "thruster[1].slew_rate_deg_per_s",
        "required",
    );
}

#[test]
fn bad_process_entries() {
    let text = GOOD_SET.replacen("name = \"controller\"", "name = \"plant-sim\"", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[1].name",
        "duplicate process name",
    );
    let text = GOOD_SET.replacen("priority = 80", "priority = 120", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[1].priority",
        "1..=99",
    );
    let text = GOOD_SET.replacen("rate_hz = 20.0", "rate_hz = -5.0", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[0].rate_hz",
        "within",
    );
    let text = GOOD_SET.replacen("program = \"controller\"", "program = \"autopilot\"", 1);
    assert_names(
        &set_err(&text),
        "bad_set.toml",
        "process[1].program",
        "unknown variant",
    );
}

#[test]
fn syntax_error_names_the_line_and_missing_file_names_the_file() {
    let e = ProcessSetConfig::parse(Path::new("bad_set.toml"), "name = \"s\"\nvessel = \n")
        .unwrap_err();
    assert!(e.reason.contains("line 2"), "{e}");
    let e = VesselConfig::load(Path::new("/nonexistent/v.toml")).unwrap_err();
    assert_eq!(e.file, PathBuf::from("/nonexistent/v.toml"));
    assert!(e.reason.contains("cannot read"), "{e}");
}

#[test]
fn physically_impossible_vessels_are_refused_naming_the_key() {
    let good = std::fs::read_to_string(repo("config/vessels/shuttle_tanker.toml")).unwrap();
    // Displacement in tonnes instead of kg.
    let e = vessel_err(&good.replace("displacement_kg = 21.402e6", "displacement_kg = 21402"));
    assert_names(
        &e,
        "bad_vessel.toml",
        "main_dimensions.displacement_kg",
        "block coefficient",
    );
    // Judged by physics, not tanker proportions: a large semi-submersible (pontoons 120 m,
    // 110 m across, 25 m draught, 58 000 t: 0.17 of its box) and a barge (0.96) are vessels.
    let semi = good
        .replace("lpp_m = 134.6", "lpp_m = 120.0")
        .replace("beam_m = 22.8", "beam_m = 110.0")
        .replace("draught_m = 8.655", "draught_m = 25.0")
        .replace("displacement_kg = 21.402e6", "displacement_kg = 58.0e6")
        .replace("mass_kg = 21.402e6", "mass_kg = 58.0e6")
        .replace(
            "radii_of_gyration_m = [7.98, 33.65, 33.65]",
            "radii_of_gyration_m = [40.0, 40.0, 45.0]",
        )
        .replace("position_m = [60.59, 0.0]", "position_m = [50.0, 40.0]");
    VesselConfig::parse(Path::new("semi.toml"), &semi).unwrap();
    let barge = good
        .replace("displacement_kg = 21.402e6", "displacement_kg = 26.1e6")
        .replace("mass_kg = 21.402e6", "mass_kg = 26.1e6");
    VesselConfig::parse(Path::new("barge.toml"), &barge).unwrap();
    // Mass that does not float at this displacement.
    let e = vessel_err(&good.replace("mass_kg = 21.402e6", "mass_kg = 40e6"));
    assert_names(
        &e,
        "bad_vessel.toml",
        "mass.mass_kg",
        "weighs what it displaces",
    );
    // Model-scale length given for a full-scale vessel file.
    let e = vessel_err(&good.replace("lpp_m = 134.6", "lpp_m = 2.692"));
    assert_eq!(e.key, "main_dimensions.lpp_m", "{e}");
    // A thruster 300 m forward of a 135 m ship, and one of 50 MN.
    let e = vessel_err(&good.replace("position_m = [60.59, 0.0]", "position_m = [300.0, 0.0]"));
    assert_eq!(e.key, "thruster[0].position_m[0]", "{e}");
    let e = vessel_err(&good.replace("max_thrust_n = 480e3", "max_thrust_n = 5e7"));
    assert_eq!(e.key, "thruster[3].max_thrust_n", "{e}");
    // A gyration radius in the wrong unit.
    let e = vessel_err(&good.replace(
        "radii_of_gyration_m = [7.98, 33.65, 33.65]",
        "radii_of_gyration_m = [7.98, 3365.0, 33.65]",
    ));
    assert_eq!(e.key, "mass.radii_of_gyration_m[1]", "{e}");
}

#[test]
fn extra_or_missing_vector_elements_are_refused_naming_the_key() {
    let good = std::fs::read_to_string(repo("config/vessels/shuttle_tanker.toml")).unwrap();
    let e = vessel_err(&good.replace(
        "cog_m = [0.0, 0.0, 1.4915]",
        "cog_m = [0.0, 0.0, 1.4915, 9.0]",
    ));
    assert_names(&e, "bad_vessel.toml", "mass.cog_m", "exactly 3 elements");
    // A z coordinate for a thruster whose position is x, y.
    let e = vessel_err(&good.replace(
        "position_m = [60.59, 0.0]",
        "position_m = [60.59, 0.0, 3.0]",
    ));
    assert_names(
        &e,
        "bad_vessel.toml",
        "thruster[0].position_m",
        "exactly 2 elements",
    );
    let e = vessel_err(&good.replace(
        "radii_of_gyration_m = [7.98, 33.65, 33.65]",
        "radii_of_gyration_m = [7.98, 33.65]",
    ));
    assert_names(
        &e,
        "bad_vessel.toml",
        "mass.radii_of_gyration_m",
        "exactly 3",
    );
}

#[test]
fn a_recorder_with_real_time_settings_is_refused() {
    let rec = "[[process]]\nname = \"recorder\"\nprogram = \"recorder\"\nrate_hz = 10.0\nlock_memory = false\n";
    let ok = format!("{GOOD_SET}{rec}");
    ProcessSetConfig::parse(Path::new("s.toml"), &ok).unwrap();
    let e = set_err(&format!("{GOOD_SET}{rec}priority = 50\n"));
    assert_names(
        &e,
        "bad_set.toml",
        "process[2].priority",
        "not a real-time loop",
    );
    let e = set_err(&format!("{GOOD_SET}{rec}core = 1\n"));
    assert_names(&e, "bad_set.toml", "process[2].core", "do not pin");
    let e = set_err(&format!(
        "{GOOD_SET}{}",
        rec.replace("lock_memory = false\n", "")
    ));
    assert_names(
        &e,
        "bad_set.toml",
        "process[2].lock_memory",
        "lock_memory = false",
    );
}
