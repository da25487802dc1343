//! `tyre-contact info` and `tyre-contact export` end to end: the text files that users
//! arrive with read with the units their headers give, the embedded default and the X3P
//! fixture written as OpenCRG and X3P and read back equal to the stored precision, and
//! one-line errors with exit status 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use profile_core::read::{DropoutPolicy, ReadOptions, SurfaceData, read_path};
use profile_core::synth::{DEFAULT_SEED, default_surface_with_seed};
use serde_json::Value;

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) -> String {
    let out = bin(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn one_line_error(args: &[&str], want: &str) {
    let out = bin(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(want), "{args:?}: {err}");
}

fn fx(rel: &str) -> String {
    test_fixtures::path_str(rel)
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-io");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn info(args: &[&str]) -> Value {
    let mut a = vec!["info", "--json"];
    a.extend_from_slice(args);
    serde_json::from_str(&ok(&a)).unwrap()
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

/// Three exports seen in practice: heights and spacings in metres as their headers say.
#[test]
fn info_reads_the_files_users_arrive_with() {
    let v = info(&["--input", &fx("text/microns-y1.csv")]);
    assert_eq!(v["kind"], "profile");
    assert!((num(&v, "dx") - 0.5e-6).abs() < 1e-18);
    assert!((num(&v, "z_max") - 4e-6).abs() < 1e-18);
    assert!((num(&v, "z_min") + 3.25e-6).abs() < 1e-18);
    assert_eq!(v["units"][0]["unit"], "µm");
    let v = info(&["--input", &fx("text/utf16le-bom.csv")]);
    assert_eq!(v["encoding"], "utf16-le");
    assert!((num(&v, "dx") - 2e-6).abs() < 1e-18);
    assert!((num(&v, "z_max") - 20e-6).abs() < 1e-18);
    let v = info(&["--input", &fx("text/headerless-z.txt"), "--dx", "0.0005"]);
    assert_eq!((v["nx"].as_u64(), num(&v, "dx")), (Some(4), 0.0005));
    assert_eq!(v["header"], Value::Null);
    // The text form names the format, the encoding and each unit's source.
    let t = ok(&["info", "--input", &fx("text/stylus-latin1.csv")]);
    for want in [
        "Latin-1",
        "metadata:   9 lines",
        "z in Å (header",
        "Normal Profile",
    ] {
        assert!(t.contains(want), "{want}: {t}");
    }
    let v = info(&["--input", &fx("sur/surface-32bit.sur")]);
    assert_eq!(
        (v["format"].as_str(), v["nx"].as_u64(), v["ny"].as_u64()),
        (Some("sur"), Some(4), Some(3))
    );
    let v = info(&[
        "--input",
        &fx("crg/handmade-lrfi.crg"),
        "--max-gap",
        "1",
        "--max-dropouts",
        "0.5",
    ]);
    assert_eq!(
        (v["format"].as_str(), v["missing"].as_u64()),
        (Some("crg"), Some(1))
    );
}

fn lenient() -> ReadOptions {
    ReadOptions {
        dropouts: DropoutPolicy {
            max_gap: 1.0,
            max_fraction: 1.0,
        },
        ..ReadOptions::default()
    }
}

fn surface(p: &Path) -> profile_core::Surface {
    match read_path(p, &lenient()).unwrap() {
        SurfaceData::Surface(s) => s,
        other => panic!("expected a surface, got {other:?}"),
    }
}

/// The embedded default and the X3P fixture, written and read back: X3P and KDBI exactly,
/// KRBI to f32, LRFI to 5e-5 of the largest height.
#[test]
fn export_writes_files_that_read_back() {
    let def = default_surface_with_seed(DEFAULT_SEED);
    let x3p = surface(&test_fixtures::path(test_fixtures::X3P));
    let cases: [(&str, &[&str], &profile_core::Surface, f64); 4] = [
        ("def.crg", &["--to", "crg"], &def, f64::NAN),
        ("def.x3p", &["--to", "x3p"], &def, 0.0),
        (
            "x3p.crg",
            &["--to", "crg", "--crg-format", "kdbi", "--input"],
            &x3p,
            0.0,
        ),
        (
            "x3p-lrfi.crg",
            &["--to", "CRG", "--crg-format", "lrfi", "--input"],
            &x3p,
            5e-5,
        ),
    ];
    for (name, args, want, tol) in cases {
        let out = tmp(name);
        let mut a = vec!["export"];
        a.extend_from_slice(args);
        if args.last() == Some(&"--input") {
            a.push(test_fixtures::path_str(test_fixtures::X3P).leak());
        }
        a.extend(["--out", out.to_str().unwrap()]);
        let line = ok(&a);
        assert!(line.starts_with("wrote "), "{line}");
        let got = surface(&out);
        assert_eq!(
            (got.dx, got.dy, got.z.dim()),
            (want.dx, want.dy, want.z.dim()),
            "{name}"
        );
        let zmax = want.z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (g, w) in got.z.iter().zip(want.z.iter()) {
            if tol.is_nan() {
                assert_eq!(*g, *w as f32 as f64, "{name}");
            } else {
                assert!((g - w).abs() <= tol * zmax, "{name}: {g} vs {w}");
            }
        }
    }
    // A profile is a one-lane CRG and a one-row X3P.
    for (to, name) in [("crg", "p.crg"), ("x3p", "p.x3p")] {
        let out = tmp(name);
        ok(&[
            "export",
            "--to",
            to,
            "--crg-format",
            "kdbi",
            "--input",
            &fx("text/microns-y1.csv"),
            "--out",
            out.to_str().unwrap(),
        ]);
        let SurfaceData::Profile(m) = read_path(&out, &lenient()).unwrap() else {
            panic!("{name}: expected a profile");
        };
        assert!((m.profile.dx - 0.5e-6).abs() < 1e-20, "{name}");
        assert!((m.profile.z[2] + 3.25e-6).abs() < 1e-20, "{name}");
    }
}

#[test]
fn export_bad_arguments_are_one_line_errors() {
    let out = tmp("bad.crg");
    let o = out.to_str().unwrap();
    one_line_error(&["export", "--to", "stl", "--out", o], "unknown target");
    one_line_error(
        &["export", "--to", "crg", "--crg-format", "xyz", "--out", o],
        "KRBI, KDBI, LRFI or LDFI",
    );
    one_line_error(
        &[
            "export",
            "--to",
            "crg",
            "--out",
            "/nonexistent-dir/road.crg",
        ],
        "/nonexistent-dir/road.crg: cannot write",
    );
    // A grid with a row of NaN cannot be read, so nothing is written.
    let g = tmp("nan-row.txt");
    std::fs::write(&g, "1 2 3 4\nNaN NaN NaN NaN\n5 6 7 8\n").unwrap();
    one_line_error(
        &[
            "export",
            "--to",
            "x3p",
            "--input",
            g.to_str().unwrap(),
            "--dx",
            "0.001",
            "--dy",
            "0.001",
            "--out",
            o,
        ],
        "row 1",
    );
}

/// A file that cannot be opened is named once, with the system's reason said once (the typed
/// error's message already holds its cause, which the one-line chain must not repeat).
#[test]
fn a_missing_file_is_one_line_that_says_its_cause_once() {
    let missing = tmp("no-such-profile.csv");
    let _ = std::fs::remove_file(&missing);
    let path = missing.to_str().unwrap();
    for command in ["envelope", "texture", "info"] {
        let out = bin(&[command, "--input", path]);
        assert_eq!(out.status.code(), Some(2), "{command}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(&format!("{path}: cannot read")), "{err}");
        // no part of the chain said twice
        let parts: Vec<&str> = err.trim_end().split(": ").collect();
        for (i, p) in parts.iter().enumerate() {
            assert!(
                !parts[i + 1..].contains(p),
                "{command}: {p:?} twice in {err}"
            );
        }
    }
}
