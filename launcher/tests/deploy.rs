//! The container and cluster recipes are true: the workspace's `rust-version` is at least
//! every locked dependency's (from `cargo metadata --locked`), the Dockerfile's toolchain at
//! least that and its build `--locked`; the Kubernetes manifests, rendered with their two
//! parameters, validate strictly against the Kubernetes API's own schemas.

mod common;

use std::process::Command;

use common::repo;

fn version(text: &str) -> Vec<u64> {
    text.split('.').map(|p| p.parse().unwrap()).collect()
}

#[test]
fn rust_version_and_the_dockerfile_build_the_lock_file() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(repo(""))
        .args(["metadata", "--locked", "--format-version", "1"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let m: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let members: Vec<&str> = m["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let (mut needed, mut needed_by) = (vec![0], String::new());
    let mut declared = Vec::new();
    for p in m["packages"].as_array().unwrap() {
        let Some(v) = p["rust_version"].as_str() else {
            continue;
        };
        if members.contains(&p["id"].as_str().unwrap()) {
            declared.push(version(v));
        } else if version(v) > needed {
            needed = version(v);
            needed_by = format!("{} {}", p["name"], p["version"]);
        }
    }
    assert!(!declared.is_empty());
    for d in &declared {
        assert!(
            *d >= needed,
            "rust-version {d:?} is below what {needed_by} needs ({needed:?})"
        );
    }
    let dockerfile = std::fs::read_to_string(repo("deploy/Dockerfile")).unwrap();
    let from = dockerfile
        .lines()
        .find_map(|l| l.strip_prefix("FROM rust:"))
        .expect("a rust build stage");
    let toolchain = version(from.split('-').next().unwrap());
    assert!(
        toolchain >= declared[0],
        "the Dockerfile's rust:{from} is below rust-version {:?}",
        declared[0]
    );
    for l in dockerfile.lines().filter(|l| l.contains("cargo build")) {
        assert!(l.contains("--locked"), "not locked: {l}");
    }
}

#[test]
fn the_kubernetes_manifests_validate_against_the_api_schemas() {
    shared_types::test_peers::require("kubernetes_validate", "kubernetes-validate");
    let dir = std::env::temp_dir().join(format!("hft_deploy_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let manifests: Vec<_> = std::fs::read_dir(repo("deploy/kubernetes"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "yaml"))
        .collect();
    assert!(!manifests.is_empty());
    for m in manifests {
        let text = std::fs::read_to_string(&m).unwrap();
        // The parameters the manifest's header names, as envsubst fills them in.
        for p in ["${HOLDFAST_IMAGE}", "${STORAGE_CLASS}"] {
            assert!(text.contains(p), "{}: no {p}", m.display());
        }
        let rendered = text
            .replace(
                "${HOLDFAST_IMAGE}",
                "registry.example.org/dp/holdfast:0.1.0",
            )
            .replace("${STORAGE_CLASS}", "nfs-client");
        assert!(
            !rendered.contains("${"),
            "{}: a parameter left",
            m.display()
        );
        let file = dir.join(m.file_name().unwrap());
        std::fs::write(&file, rendered).unwrap();
        let out = Command::new(shared_types::test_peers::python())
            .args([
                "-m",
                "kubernetes_validate",
                "--strict",
                "--kubernetes-version",
                "1.33.0",
            ])
            .arg(&file)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}{}",
            m.display(),
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
