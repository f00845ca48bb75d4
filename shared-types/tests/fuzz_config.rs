//! Property tests ("fuzz", run briefly in the suite) of the config loaders: the bundled vessel
//! and process-set files with a value replaced by anything, or a line dropped, load or fail
//! with an error naming the file — never a panic.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use shared_types::config::{ProcessSetConfig, VesselConfig};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(rel)
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1e9f64..1e9).prop_map(|f| format!("{f}")),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("0".to_string()),
        Just("\"text\"".to_string()),
        Just("[1.0, 2.0, 3.0, 4.0]".to_string()),
        Just("[]".to_string()),
        "[a-z =\\[\\]\"]{0,6}",
    ]
}

/// `text` with the value of its `line`-th `key = value` line replaced, or the line dropped.
fn mutate(text: &str, line: usize, drop: bool, v: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let assigns: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(" = "))
        .collect();
    let target = assigns[line % assigns.len()];
    lines
        .iter()
        .enumerate()
        .filter_map(|(i, l)| match (i == target, drop) {
            (true, true) => None,
            (true, false) => Some(format!("{} = {v}", l.split(" = ").next().unwrap())),
            _ => Some(l.to_string()),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    #[test]
    fn mutated_config_files_load_or_name_the_file(line in 0usize..200, drop in any::<bool>(), v in value()) {
        let dir = std::env::temp_dir().join(format!("hf_cfgfuzz_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let vessel = std::fs::read_to_string(repo("config/vessels/shuttle_tanker.toml")).unwrap();
        let f = dir.join("vessel.toml");
        std::fs::write(&f, mutate(&vessel, line, drop, &v)).unwrap();
        if let Err(e) = VesselConfig::load(&f) {
            prop_assert!(e.to_string().contains("vessel.toml"), "{}", e);
        }
        let set = std::fs::read_to_string(repo("config/sets/sim.toml")).unwrap();
        let f = repo("config/sets").join(format!("fuzz_{}.toml", std::process::id()));
        std::fs::write(&f, mutate(&set, line, drop, &v)).unwrap();
        let r = ProcessSetConfig::load(&f);
        let _ = std::fs::remove_file(&f);
        if let Err(e) = r {
            prop_assert!(e.to_string().contains("fuzz_"), "{}", e);
        }
    }
}
