//! Replay of the fuzz corpus: every file of `fixtures/fuzz/<target>/` through the reader of
//! that target, with the options of the fuzz targets (`fuzz/src/lib.rs`: the format forced,
//! `dx` = 1e-4 m, `dy` = 1e-3 m). Each returns a typed error of one short line or plausible
//! data within the limits, so the inputs the fuzzer found interesting are checked on every
//! change without a nightly toolchain.

use profile_core::read::{Format, ReadOptions, read_path};

use crate::limits::check_data;

/// The reader targets of `fuzz/fuzz_targets/` and their formats.
const TARGETS: &[(&str, Format)] = &[
    ("captif", Format::Captif),
    ("csv_text", Format::Csv),
    ("grid", Format::Grid),
    ("x3p", Format::X3p),
    ("sdf", Format::Sdf),
    ("gwyddion", Format::Gwyddion),
    ("sur", Format::Sur),
    ("crg", Format::Crg),
];

#[test]
fn fuzz_corpus_gives_typed_errors_or_plausible_data() {
    for &(target, format) in TARGETS {
        // A folder: `test_fixtures::path` finds files.
        let dir = test_fixtures::root().join(format!("fuzz/{target}"));
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        // A target without inputs would make this test pass without checking anything.
        assert!(files.len() >= 3, "{target}: {} corpus files", files.len());
        let opts = ReadOptions {
            format: Some(format),
            dx: Some(1e-4),
            dy: Some(1e-3),
            ..ReadOptions::default()
        };
        let (mut read, mut refused) = (0, 0);
        for path in &files {
            let label = path.display().to_string();
            let got = std::panic::catch_unwind(|| read_path(path, &opts))
                .unwrap_or_else(|_| panic!("{label}: panicked"));
            match got {
                Ok(d) => {
                    check_data(&label, &d);
                    read += 1;
                }
                Err(e) => {
                    let msg = e.to_string();
                    assert!(!msg.is_empty() && !msg.contains('\n'), "{label}: {msg}");
                    let n = test_fixtures::message_len(&msg, &[&label]);
                    assert!(
                        n < test_fixtures::MESSAGE_LIMIT,
                        "{label}: {n} bytes: {msg}"
                    );
                    refused += 1;
                }
            }
        }
        eprintln!("fuzz corpus {target}: {read} read, {refused} refused");
    }
}
