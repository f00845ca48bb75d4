//! The Python programs the integration tests talk to as independent peers (the official QTM
//! client, a pymodbus PLC, the mcap reader). `scripts/test` installs them in a project virtualenv and names its
//! interpreter in `HOLDFAST_TEST_PYTHON`.

use std::process::Command;

/// The interpreter of the test peers: `HOLDFAST_TEST_PYTHON`, else `python3`.
pub fn python() -> String {
    std::env::var("HOLDFAST_TEST_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Fails with the peer's name and the fix when `module` cannot be imported.
pub fn require(module: &str, package: &str) {
    let ok = Command::new(python())
        .args(["-c", &format!("import {module}")])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        ok,
        "test peer missing: Python package `{package}` (module `{module}`) is not importable by {}; \
         run the tests with `bash scripts/test`, which installs scripts/requirements-test.txt into .venv-test/",
        python()
    );
}
