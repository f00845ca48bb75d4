//! Writes the bindings generated from the Rust definitions (`shared_types::layout`): the
//! Python module `python/holdfast/messages.py` and the C header `include/holdfast_messages.h`.
//!
//!     cargo run -p shared-types --example gen_bindings
//!
//! Commit what it writes; a test fails while the committed files differ.

use std::path::Path;

use shared_types::layout;

fn main() -> std::io::Result<()> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for (rel, text) in [
        (layout::PYTHON_MODULE_PATH, layout::python_module()),
        (layout::C_HEADER_PATH, layout::c_header()),
    ] {
        let path = root.join(rel);
        std::fs::create_dir_all(path.parent().unwrap())?;
        let unchanged = std::fs::read_to_string(&path).is_ok_and(|old| old == text);
        if !unchanged {
            std::fs::write(&path, &text)?;
        }
        println!(
            "{rel}: {}",
            if unchanged { "up to date" } else { "written" }
        );
    }
    Ok(())
}
