//! Property tests ("fuzz", run briefly in the suite) of the WAMIT readers: any text — numbers,
//! garbage, cut lines, huge or non-finite values — gives a database or an error naming the
//! file, never a panic.

use std::path::PathBuf;

use proptest::prelude::*;
use vessel_model::hydro::wamit::{
    read_excitation, read_mean_drift, read_radiation, read_restoring, Scales,
};

const S: Scales = Scales {
    rho: 1025.0,
    g: 9.81,
    length_m: 1.0,
};

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        (-1i32..8).prop_map(|i| i.to_string()),
        (-1e3f64..1e3).prop_map(|f| format!("{f:.4}")),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("1e400".to_string()),
        "[a-z#.,-]{1,4}",
    ]
}

fn text() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::collection::vec(token(), 0..10), 0..30).prop_map(|lines| {
        lines
            .into_iter()
            .map(|l| l.join(" "))
            .collect::<Vec<_>>()
            .join("\n")
    })
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hf_fuzz_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    #[test]
    fn readers_never_panic_and_errors_name_the_file(t in text()) {
        for (name, r) in [
            ("f.1", read_radiation(&write("f.1", &t), S).map(|_| ())),
            ("f.3", read_excitation(&write("f.3", &t), S).map(|_| ())),
            ("f.8", read_mean_drift(&write("f.8", &t), S, false).map(|_| ())),
            ("f.9", read_mean_drift(&write("f.9", &t), S, true).map(|_| ())),
            ("f.hst", read_restoring(&write("f.hst", &t), S).map(|_| ())),
        ] {
            if let Err(e) = r {
                prop_assert!(e.to_string().contains(name), "{}", e);
            }
        }
    }
}
