//! The checks the fuzz targets share: bytes through one reader (or the tyre file parser),
//! and the promise "a typed error of one short line, or a finite result within the limits".
//! A broken promise panics, which libFuzzer reports as a crash and saves the input.
//!
//! The corpus replay tests (`crates/profile-core/tests/it/fuzz_corpus.rs`,
//! `crates/tyre-contact/tests/cli_limits.rs`) call the same entry points with the same
//! options ([`reader_options`]) on every file of `fixtures/fuzz/<target>/`.

use std::path::PathBuf;

use contact_mech::TyreParams;
use profile_core::limits::{MAX_HEIGHT_RANGE, MAX_SPACING, MIN_SPACING};
use profile_core::read::{Format, ReadOptions, SurfaceData, read_path};

/// The options of every reader target: the format forced, spacings given (grid text needs
/// them; CSV files of a single column use `dx`).
pub fn reader_options(format: Format) -> ReadOptions {
    ReadOptions {
        format: Some(format),
        dx: Some(1e-4),
        dy: Some(1e-3),
        ..ReadOptions::default()
    }
}

/// One scratch file per process and format: the readers take paths.
fn scratch(format: Format) -> PathBuf {
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    dir.join(format!("tyre-contact-fuzz-{}-{format:?}", std::process::id()))
}

/// An error message: one line, not empty, short.
fn check_message(msg: &str) {
    assert!(!msg.is_empty(), "empty error message");
    assert!(!msg.contains('\n'), "error of several lines: {msg}");
    assert!(msg.len() < 400, "error of {} characters: {msg}", msg.len());
}

/// What a reader returned, within the limits of `profile_core::limits`.
fn check_data(d: &SurfaceData) {
    let (dx, z): (f64, Vec<f64>) = match d {
        SurfaceData::Profile(m) => (m.profile.dx, m.profile.z.clone()),
        SurfaceData::Surface(s) => {
            assert!(s.dy.is_finite() && s.dy > 0.0, "dy {}", s.dy);
            (s.dx, s.z.iter().copied().collect())
        }
    };
    assert!((MIN_SPACING..=MAX_SPACING).contains(&dx), "dx {dx}");
    assert!(z.iter().all(|v| v.is_finite()), "non-finite height");
    let (lo, hi) = z
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(z.is_empty() || hi - lo <= MAX_HEIGHT_RANGE, "height range {}", hi - lo);
}

/// `data` as a file of `format`: a typed error of one short line or plausible data.
pub fn read_as(format: Format, data: &[u8]) {
    let path = scratch(format);
    std::fs::write(&path, data).expect("scratch file");
    match read_path(&path, &reader_options(format)) {
        Ok(d) => check_data(&d),
        Err(e) => check_message(&e.to_string()),
    }
}

/// `data` as a tyre file, parsed as `tyre-contact pressure --tyre` does for a file without
/// a known extension (TOML, then JSON on a syntax error): a typed error of one short line,
/// or parameters whose derived stiffnesses and wave speed are finite.
pub fn tyre_file(data: &[u8]) {
    // The command reads the file as UTF-8 text; other bytes are an I/O error before parsing.
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let parsed = TyreParams::from_toml_str(text).or_else(|e| match e {
        contact_mech::ContactError::Parse { .. } => TyreParams::from_json_str(text),
        other => Err(other),
    });
    match parsed {
        Ok(t) => {
            for v in [t.tread_stiffness(), t.wave_speed(), t.e_star()] {
                assert!(v.is_finite() && v >= 0.0, "derived value {v} of {t:?}");
            }
        }
        Err(e) => check_message(&e.to_string()),
    }
}
