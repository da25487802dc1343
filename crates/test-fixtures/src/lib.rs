//! The repository's test data: the files under `fixtures/` at the workspace root (see
//! `fixtures/README.md` for what each is, where it comes from and which published values the
//! tests check against it).
//!
//! Every test, bench and xtask command that reads data finds it through [`path`]. A fixture
//! that is missing is a failure that names the file, never a silent pass.

use std::path::{Path, PathBuf};

/// The CAPTIF stationary laser profilometer file (Aylesbury, 11 October 2021, station 0).
pub const CAPTIF: &str = "captif/20211011_aylesbury_dec_station_0.dat";
/// The ISO 5436-2 X3P sample (a 650 x 650 areal grid of doubles).
pub const X3P: &str = "formats/x3p-2.x3p";
/// The ISO 25178-7 SDF sample (a 7 x 4 text grid).
pub const SDF: &str = "formats/sdf-1.sdf";

/// The `fixtures/` folder at the workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The path of the fixture `rel` (relative to `fixtures/`, e.g. [`CAPTIF`]).
///
/// # Panics
/// When the file does not exist, with a message naming it: a test whose data is missing
/// fails.
pub fn path(rel: &str) -> PathBuf {
    let p = root().join(rel);
    assert!(
        p.is_file(),
        "fixture `fixtures/{rel}` is missing (looked for {}); the repository ships it, so a \
         checkout without it is incomplete",
        p.display()
    );
    p
}

/// The path of the fixture `rel` as a `String` (for command-line arguments).
pub fn path_str(rel: &str) -> String {
    path(rel).to_string_lossy().into_owned()
}

/// The longest error message a test accepts, not counting the paths it names.
pub const MESSAGE_LIMIT: usize = 400;

/// The length of an error message without the paths it quotes: every occurrence of `paths`
/// and of the fixtures folder counts as the one word `<path>`. A message names its file, and
/// the checkout's place in the file system decides how long that name is; a test bounding
/// the length of the message must not depend on where the repository was cloned.
pub fn message_len(msg: &str, paths: &[&str]) -> usize {
    let root = root();
    let mut own: Vec<String> = paths.iter().map(|p| p.to_string()).collect();
    own.push(root.display().to_string());
    if let Ok(c) = root.canonicalize() {
        own.push(c.display().to_string());
    }
    // The longest first, so that a path holding another is taken whole.
    own.sort_by_key(|p| std::cmp::Reverse(p.len()));
    let mut m = msg.to_string();
    for p in own.iter().filter(|p| !p.is_empty()) {
        m = m.replace(p.as_str(), "<path>");
    }
    m.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_fixtures_exist() {
        for rel in [CAPTIF, X3P, SDF] {
            assert!(path(rel).metadata().unwrap().len() > 0, "{rel}");
        }
    }

    #[test]
    fn message_length_does_not_count_the_paths() {
        let f = path_str(SDF);
        let msg = format!("{f}:3: bad value `x` (line of {f})");
        // The fixtures folder counts as one word, the path inside it in full.
        let want = format!("<path>/{SDF}:3: bad value `x` (line of <path>/{SDF})");
        assert_eq!(message_len(&msg, &[]), want.len());
        assert_eq!(
            message_len(&msg, &[&f]),
            "<path>:3: bad value `x` (line of <path>)".len()
        );
        assert_eq!(
            message_len("/tmp/a/b: short", &["/tmp/a/b"]),
            "<path>: short".len()
        );
        assert_eq!(message_len("no path here", &["/x"]), 12);
    }

    #[test]
    #[should_panic(expected = "fixture `fixtures/no/such.file` is missing")]
    fn a_missing_fixture_fails_and_names_the_file() {
        path("no/such.file");
    }
}
