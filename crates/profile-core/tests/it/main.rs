//! Integration tests of profile-core, one module per area.

mod formats;
mod surface;
mod texture;

/// Path of a file under the shared data folder, or `None` (with a message) when it is absent.
pub fn shared_data(rel: &str) -> Option<std::path::PathBuf> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(rel);
    if p.exists() {
        Some(p)
    } else {
        eprintln!("skipping: {} is absent", p.display());
        None
    }
}
