//! Hostile input through the binary (`docs/limits.md`): every case gives
//! exit status 2 with one short line that names the parameter or file, or a complete,
//! finite result; none panics, aborts or runs without bound.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
        .args(args)
        .output()
        .unwrap()
}

fn fx(rel: &str) -> String {
    test_fixtures::path_str(rel)
}

fn tmp(name: &str, text: &str) -> String {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-limits");
    std::fs::create_dir_all(&d).unwrap();
    let p: PathBuf = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// Exit status 2, one line of at most 400 characters on stderr holding every `want`, within
/// `secs` seconds.
fn refused(args: &[&str], want: &[&str], secs: u64) {
    let t = Instant::now();
    let out = bin(args);
    let took = t.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    // The message names the file; its length depends on where the checkout is.
    let n = test_fixtures::message_len(&err, args);
    assert!(
        n < test_fixtures::MESSAGE_LIMIT,
        "{args:?}: {n} bytes: {err}"
    );
    for w in want {
        assert!(err.contains(w), "{args:?}: `{w}` not in {err}");
    }
    assert!(took < Duration::from_secs(secs), "{args:?}: {took:?}");
}

fn ok(args: &[&str]) -> Output {
    let out = bin(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn wild_positions_and_sizes_are_refused_quickly() {
    for (file, want) in [
        ("malformed/x-jump.csv", "memory budget"),
        ("malformed/x-1e300.csv", "dx = 1e300"),
        ("malformed/captif-far-distance.dat", "memory budget"),
        ("malformed/x3p-declares-2gib.x3p", "16384 x 16384"),
        ("malformed/x3p-increment-1e308.x3p", "1e308"),
        ("malformed/sdf-xscale-1e308.sdf", "1e308"),
        ("malformed/sdf-xscale-1e-320.sdf", "1e-320"),
        ("malformed/sdf-huge-matrix.sdf", "memory budget"),
    ] {
        let f = fx(file);
        refused(
            &["envelope", "--input", &f],
            &[want, file.rsplit('/').next().unwrap()],
            10,
        );
    }
}

#[test]
fn wild_heights_are_refused_and_millimetres_hinted() {
    refused(
        &["envelope", "--input", &fx("malformed/z-1e308.csv")],
        &["height", "1e308"],
        10,
    );
    refused(
        &["pressure", "--input", &fx("malformed/z-1e9.csv")],
        &["height", "1.6e9"],
        10,
    );
    refused(
        &["envelope", "--input", &fx("malformed/z-millimetres.csv")],
        &["--units mm"],
        10,
    );
}

#[test]
fn short_profiles_state_the_minimum() {
    for file in [
        "malformed/three-samples.csv",
        "malformed/twenty-samples.csv",
    ] {
        for cmd in ["envelope", "pressure"] {
            refused(
                &[cmd, "--input", &fx(file)],
                &["too short", "200 needed", "64 samples", "4 stones"],
                10,
            );
        }
    }
}

#[test]
fn negative_numbers_reach_the_parameter_check() {
    refused(
        &[
            "envelope",
            "--input",
            &fx("text/headerless-z.txt"),
            "--dx",
            "-1",
        ],
        &["dx = -1"],
        10,
    );
    refused(
        &[
            "envelope",
            "--input",
            &fx("text/headerless-z.txt"),
            "--dx",
            "1e-320",
        ],
        &["dx = 1e-320"],
        10,
    );
}

#[test]
fn flat_profile_has_a_finite_spectrum() {
    let out = ok(&["texture", "--input", &fx("malformed/flat.csv"), "--json"]);
    let text = String::from_utf8(out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    // Every number is a number (a segment's `reason` is null when it is valid).
    assert!(v["etd"].is_f64() && v["msd_std"].is_f64(), "{text}");
    assert_eq!(v["mpd"].as_f64(), Some(0.0));
    let bands = v["third_octave"].as_array().unwrap();
    assert!(!bands.is_empty());
    for b in bands {
        assert_eq!(
            b["level_db"].as_f64(),
            Some(profile_core::spectrum::MIN_LEVEL_DB)
        );
    }
}

#[test]
fn texture_lengths_are_checked() {
    refused(
        &["texture", "--segment-length", "1e-320"],
        &["segment_length", "1e-320"],
        10,
    );
    refused(
        &["texture", "--segment-length", "1e300"],
        &["segment_length", "1e300"],
        10,
    );
}

#[test]
fn tyre_files_out_of_range_name_the_field_and_range() {
    for (k, text, field, shown) in [
        ("tension = 1e300", "tension", "1e300"),
        ("tension = 9e18", "tension", "9e18"),
        ("tension = 1e10", "tension", "1e10"),
        (
            "sidewall_stiffness = 1e-320",
            "sidewall_stiffness",
            "1e-320",
        ),
        ("sidewall_stiffness = 0.5", "sidewall_stiffness", "0.5"),
        ("sidewall_stiffness = 100.0", "sidewall_stiffness", "100"),
        ("radius = 1e-10", "radius", "1e-10"),
        ("radius = 1e20", "radius", "1e20"),
        ("youngs_modulus = 1e308", "youngs_modulus", "1e308"),
        ("bending = 1e308", "bending", "1e308"),
        ("shear = 1e308", "shear", "1e308"),
        ("tread_depth = 5e-324", "tread_depth", "5e-324"),
        ("mass_per_area = 1e-320", "mass_per_area", "1e-320"),
    ]
    .iter()
    .enumerate()
    .map(|(k, c)| (k, c.0, c.1, c.2))
    {
        // Named by index: the file name must not hold the value the message is to show.
        let f = tmp(&format!("tyre-{k}.toml"), text);
        for cmd in ["rolling", "pressure"] {
            refused(&[cmd, "--tyre", &f], &[field, shown, "range"], 10);
        }
    }
}

#[test]
fn run_budgets_are_checked_before_the_run() {
    // 1e-300 km/h is 2.78e-301 m/s, the unit of the library's message.
    refused(
        &["rolling", "--speed", "1e-300"],
        &["speed", "e-301", "0.1 km/h"],
        10,
    );
    refused(
        &["rolling", "--grid-spacing", "1e-9"],
        &["grid.spacing", "1e-9"],
        10,
    );
    refused(
        &["rolling", "--duration", "1e9"],
        &["time steps x tracks", "--max-steps"],
        60,
    );
    refused(
        &["rolling", "--duration", "1000"],
        &["time steps x tracks", "--max-steps"],
        60,
    );
    refused(
        &[
            "rolling",
            "--dynamics",
            "1d",
            "--dynamics-dt",
            "1e-12",
            "--duration",
            "0.01",
        ],
        &["time steps", "--max-steps"],
        60,
    );
    let p = fx("captif/20211011_aylesbury_dec_station_0.dat");
    refused(
        &["rolling", "--input", &p, "--tracks", "100000"],
        &["tracks: 100000 asked", "limit is 1000"],
        60,
    );
}

/// `report` refuses a force pass or belt dynamics over the step budget (exit 2), as `rolling`
/// does, instead of writing a report without them.
#[test]
fn report_over_the_step_budget_is_refused() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-limits-report");
    let out = out.display().to_string();
    refused(
        &["report", "--duration", "1e9", "--out", &out],
        &["report: force pass", "time steps x tracks", "--max-steps"],
        60,
    );
    refused(
        &["report", "--dynamics-duration", "1e9", "--out", &out],
        &[
            "report: belt dynamics",
            "time steps x tracks",
            "--max-steps",
        ],
        60,
    );
}

/// A small seeded generator (xorshift64*), so the loop below needs no extra dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Seeded and bounded: mutated profile files (wild numbers in place of the numbers of a
/// CAPTIF scan head and of a CSV profile) through the library chain the commands run: read,
/// road length, envelope, contact curve, fits. Each step returns a typed error or finite
/// numbers, never a panic.
#[test]
fn mutated_profiles_through_the_chain_give_typed_errors_or_finite_results() {
    use contact_mech::{Eq13Fit, Eq15Fit, TyreParams, contact_curve};
    use envelope::{EnvelopeParams, SegmentSpec, decompose_segmented};
    use tyre_contact::input::InputArgs;

    const WILD: &[&str] = &[
        "1e300", "-1e300", "1e308", "1e-320", "5e-324", "NaN", "inf", "1e9", "0", "-1", "",
    ];
    let captif = std::fs::read(fx("captif/20211011_aylesbury_dec_station_0.dat")).unwrap();
    let end = captif[..150_000].iter().rposition(|&c| c == b'\n').unwrap() + 1;
    let head = captif[..end].to_vec();
    let csv: Vec<u8> = std::iter::once("x,z\n".to_string())
        .chain((0..1500).map(|i| {
            let x = i as f64 * 1e-4;
            format!("{x:.4},{:.6}\n", 2e-3 * ((i * 7919) % 13) as f64 / 13.0)
        }))
        .collect::<String>()
        .into_bytes();
    let seeds = [("captif-head.dat", head), ("profile.csv", csv)];
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-chain");
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng(0x5eed_0016);
    let tyre = TyreParams::default();
    let (mut curves, mut refused) = (0, 0);
    for (name, bytes) in &seeds {
        for k in 0..25 {
            let mut b = bytes.clone();
            for _ in 0..1 + rng.below(3) {
                let at = rng.below(b.len());
                let is_num = |c: u8| c.is_ascii_digit() || c == b'.' || c == b'-';
                let (mut s, mut e) = (at, at);
                while s > 0 && is_num(b[s - 1]) {
                    s -= 1;
                }
                while e < b.len() && is_num(b[e]) {
                    e += 1;
                }
                let tok = WILD[rng.below(WILD.len())].as_bytes();
                b.splice(s..e, tok.iter().copied());
            }
            let path = dir.join(format!("{k}-{name}"));
            std::fs::write(&path, &b).unwrap();
            let label = path.display().to_string();
            let run = || -> Result<usize, String> {
                let args = InputArgs {
                    input: Some(path.clone()),
                    ..InputArgs::default()
                };
                let loaded = args.load().map_err(|e| format!("{e:#}"))?;
                let p = loaded
                    .road_profile(args.strip, 0.01)
                    .map_err(|e| format!("{e:#}"))?;
                let d = decompose_segmented(&p, &EnvelopeParams::default(), SegmentSpec::Auto)
                    .map_err(|e| e.to_string())?;
                let c = contact_curve(&d.segments[0].levels, &tyre).map_err(|e| e.to_string())?;
                for l in &c.levels {
                    for v in [l.displacement, l.pressure, l.k_total] {
                        assert!(v.is_finite(), "{label}: level {} {v}", l.n);
                    }
                }
                if let Ok(f) = Eq13Fit::fit(&c, None) {
                    assert!(f.c1.is_finite() && f.c2.is_finite(), "{label}: {f:?}");
                }
                if let Ok(f) = Eq15Fit::fit(&c, None, None) {
                    assert!(f.c1.is_finite() && f.c2.is_finite(), "{label}: {f:?}");
                }
                Ok(c.levels.len())
            };
            match std::panic::catch_unwind(run).unwrap_or_else(|_| panic!("{label}: panicked")) {
                Ok(_) => curves += 1,
                Err(msg) => {
                    let n = test_fixtures::message_len(&msg, &[&label]);
                    assert!(
                        !msg.contains('\n') && n < test_fixtures::MESSAGE_LIMIT,
                        "{label}: {n} bytes: {msg}"
                    );
                    refused += 1;
                }
            }
        }
    }
    assert!(
        curves > 5 && refused > 5,
        "{curves} curves, {refused} refused"
    );
}

/// Replay of the fuzz corpus of the tyre file target (`fuzz/fuzz_targets/tyre_file.rs`):
/// every file of `fixtures/fuzz/tyre_file/` parsed as `pressure --tyre` parses a file
/// without a known extension (TOML, then JSON on a syntax error). Each is a typed error of
/// one short line or parameters whose derived stiffnesses and wave speed are finite.
#[test]
fn fuzz_corpus_tyre_files_give_typed_errors_or_finite_parameters() {
    use tyre_contact::contact_mech::{ContactError, TyreParams};
    // A folder: `test_fixtures::path` finds files.
    let dir = test_fixtures::root().join("fuzz/tyre_file");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 3, "{} corpus files", files.len());
    let (mut accepted, mut refused) = (0, 0);
    for path in &files {
        let label = path.display().to_string();
        // The command reads tyre files as UTF-8; other bytes are an I/O error before parsing.
        let Ok(text) = String::from_utf8(std::fs::read(path).unwrap()) else {
            refused += 1;
            continue;
        };
        let parsed = TyreParams::from_toml_str(&text).or_else(|e| match e {
            ContactError::Parse { .. } => TyreParams::from_json_str(&text),
            other => Err(other),
        });
        match parsed {
            Ok(t) => {
                for v in [t.tread_stiffness(), t.wave_speed(), t.e_star()] {
                    assert!(v.is_finite() && v >= 0.0, "{label}: {v}");
                }
                accepted += 1;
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
    eprintln!("fuzz corpus tyre_file: {accepted} accepted, {refused} refused");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

    /// Arbitrary text and TOML-like lines with wild numbers as a tyre file, TOML and JSON: a
    /// typed error of one short line or parameters with finite derived values, never a panic.
    #[test]
    fn arbitrary_tyre_files_give_typed_errors_or_finite_parameters(
        bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..512),
        toml in "([a-z_]{1,20} = [-+0-9eE.naif\"\\[\\]]{0,12}\n){0,6}",
    ) {
        use tyre_contact::contact_mech::TyreParams;
        let text = String::from_utf8_lossy(&bytes).into_owned();
        for t in [text.as_str(), toml.as_str()] {
            for parsed in [TyreParams::from_toml_str(t), TyreParams::from_json_str(t)] {
                match parsed {
                    Ok(p) => {
                        for v in [p.tread_stiffness(), p.wave_speed(), p.e_star()] {
                            proptest::prop_assert!(v.is_finite() && v >= 0.0, "{t:?}: {v}");
                        }
                    }
                    Err(e) => {
                        let msg = e.to_string();
                        proptest::prop_assert!(
                            !msg.is_empty() && !msg.contains('\n') && msg.len() < 400,
                            "{t:?}: {msg}"
                        );
                    }
                }
            }
        }
    }
}
