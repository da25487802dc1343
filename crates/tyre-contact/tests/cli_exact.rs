//! `tyre-contact exact` and `pressure --compare-exact` run as a binary: the embedded default
//! surface and the X3P fixture, checked against identities the output must satisfy, and
//! one-line errors with exit status 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use tyre_contact::contact_mech::exact::centred_window;
use tyre_contact::profile_core::synth::{DEFAULT_SEED, default_surface_with_seed};

fn bin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = bin(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

fn one_line_error(args: &[&str], want: &str) {
    let out = bin(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(want), "{args:?}: {err}");
}

fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k} in {v}"))
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-exact");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// Checks the fields of every point and the periodic identity
/// `approach + mean_gap = h_max - mean(h)` of the window solved.
fn check_points(v: &Value, h_max_minus_mean: f64, count: usize) {
    let points = v["pressures"].as_array().expect("pressures");
    assert_eq!(points.len(), count);
    let mut prev = (0.0, 0.0);
    for p in points {
        let (a, g) = (num(p, "approach"), num(p, "mean_gap"));
        assert!(
            (a + g - h_max_minus_mean).abs() < 1e-9 * h_max_minus_mean,
            "{a} + {g} vs {h_max_minus_mean}"
        );
        let c = num(p, "contact_fraction");
        assert!(a > prev.0 && c > prev.1 && c <= 1.0, "{p}");
        prev = (a, c);
        assert!(num(p, "residual") <= 1e-8);
        assert!(p["islands"].as_u64().unwrap() >= 1);
        assert!(p["iterations"].as_u64().unwrap() >= 1);
    }
}

#[test]
fn exact_on_the_embedded_default() {
    let v = json(&["exact", "--json", "--window", "0.05x0.04"]);
    let s = centred_window(&default_surface_with_seed(DEFAULT_SEED), 0.05, 0.04).unwrap();
    assert_eq!(v["grid"], serde_json::json!([s.nx(), s.ny()]));
    assert_eq!((s.nx(), s.ny()), (200, 160));
    assert_eq!(num(&v, "dx"), 0.25e-3);
    assert_eq!(num(&v, "dy"), 0.25e-3);
    assert_eq!(num(&v, "e_star"), 4e7);
    let h_max = s.z.iter().copied().fold(f64::MIN, f64::max);
    let h_mean = s.z.iter().sum::<f64>() / s.z.len() as f64;
    check_points(&v, h_max - h_mean, 7);
    let pressures: Vec<f64> = v["pressures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| num(p, "pressure"))
        .collect();
    assert_eq!(pressures, [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6]);
}

#[test]
fn exact_on_the_x3p_fixture() {
    let path = test_fixtures::path_str("formats/x3p-2.x3p");
    let v = json(&[
        "exact",
        "--input",
        &path,
        "--json",
        "--window",
        "2e-5x5e-5",
        "--pressures",
        "1e5,1e6",
    ]);
    // A centred window of about a quarter of each side of the 650 x 650 scan keeps the test
    // short (the fidelity tests of contact-mech compare the whole scan).
    let grid = v["grid"].as_array().unwrap();
    let (nx, ny) = (grid[0].as_u64().unwrap(), grid[1].as_u64().unwrap());
    assert!(
        (156..=158).contains(&nx) && (158..=160).contains(&ny),
        "{grid:?}"
    );
    assert!((num(&v, "dx") - 1.27656509837346e-7).abs() < 1e-20);
    assert!((num(&v, "dy") - 3.14582113527746e-7).abs() < 1e-20);
    let points = v["pressures"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        assert!(num(p, "residual") <= 1e-8);
        assert!(num(p, "approach") > 0.0);
    }
    assert!(num(&points[1], "approach") > num(&points[0], "approach"));
}

#[test]
fn exact_errors() {
    // A profile is not a surface.
    let profile = test_fixtures::path_str(test_fixtures::CAPTIF);
    one_line_error(&["exact", "--input", &profile], "needs an areal surface");
    one_line_error(
        &["pressure", "--input", &profile, "--compare-exact"],
        "needs an areal surface",
    );
    // A grid with NaN cells that may not be filled.
    let grid = tmp("nan-grid.txt");
    std::fs::write(&grid, "0 1 2 3\n1 NaN 3 4\n2 3 4 5\n3 4 5 6\n").unwrap();
    let grid = grid.to_str().unwrap();
    let out = bin(&[
        "exact",
        "--input",
        grid,
        "--format",
        "grid",
        "--dx",
        "1e-3",
        "--dy",
        "1e-3",
        "--max-dropouts",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(grid), "{err}");
    // Pressures.
    for bad in ["0,1e5", "-1e4", "abc"] {
        let flag = format!("--pressures={bad}");
        one_line_error(&["exact", "--window", "0.02x0.02", &flag], "pressure");
    }
    one_line_error(
        &["exact", "--window", "0.02x0.02", "--pressures", "1e12"],
        "above the full-contact limit",
    );
    one_line_error(&["exact", "--window", "2x0.1"], "larger than the surface");
    one_line_error(&["exact", "--window", "0.1"], "expected LXxLY");
}

#[test]
fn pressure_compare_exact_json() {
    let v = json(&[
        "pressure",
        "--json",
        "--compare-exact",
        "--window",
        "0.3x0.15",
        "--pressures",
        "3e4,2e5,1e6",
    ]);
    let c = &v["compare_exact"];
    let points = c["pressures"].as_array().expect("pressures");
    assert_eq!(points.len(), 3);
    let variants = c["variants"].as_array().expect("variants");
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v["variant"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["single", "triple", "full"]);
    for var in variants {
        let pts = var["points"].as_array().unwrap();
        let mut ms = 0.0;
        for (p, e) in pts.iter().zip(points) {
            let (w, a) = (num(p, "model_displacement"), num(e, "approach"));
            assert_eq!(num(p, "approach"), a);
            let rel = (w - a) / a;
            assert!((num(p, "relative_difference") - rel).abs() < 1e-12);
            ms += rel * rel;
        }
        let rms = (ms / pts.len() as f64).sqrt();
        assert!((num(var, "rms_relative_difference") - rms).abs() < 1e-12);
    }
    // The default (bearing) law of strips tiling the window, beside the paper's.
    let bearing = c["bearing"].as_array().expect("bearing");
    let names: Vec<&str> = bearing
        .iter()
        .map(|v| v["variant"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["single", "triple", "full"]);
    for (b, p) in bearing.iter().zip(variants) {
        let (rb, rp) = (
            num(b, "rms_relative_difference"),
            num(p, "rms_relative_difference"),
        );
        eprintln!("{}: bearing {rb:.4}, paper {rp:.4}", b["variant"]);
        assert_eq!(b["points"].as_array().unwrap().len(), 3);
        assert!(rb < rp, "{}: bearing {rb} against paper {rp}", b["variant"]);
    }
    let full = num(&bearing[2], "rms_relative_difference");
    assert!(full < 0.10, "bearing law on full strips: {full}");
    // One profile of the window alone: the centre full strip and the centre row.
    let one = c["one_profile"].as_array().expect("one_profile");
    let names: Vec<&str> = one.iter().map(|v| v["variant"].as_str().unwrap()).collect();
    assert_eq!(names, ["full", "single"]);
    for v in one {
        let pts = v["points"].as_array().unwrap();
        assert_eq!(pts.len(), 3);
        let ms: f64 = pts
            .iter()
            .map(|p| num(p, "relative_difference").powi(2))
            .sum();
        let rms = (ms / 3.0).sqrt();
        assert!((num(v, "rms_relative_difference") - rms).abs() < 1e-12);
        eprintln!("one {} profile: {rms:.4}", v["variant"]);
    }
    // one profile does not know the window's highest point: looser than the tiling, and a
    // line, which sees fewer stone tops, looser still
    let (strip, line) = (
        num(&one[0], "rms_relative_difference"),
        num(&one[1], "rms_relative_difference"),
    );
    assert!(full < strip && strip < 0.2, "one full strip: {strip}");
    assert!(
        strip < line,
        "one line {line} against one full strip {strip}"
    );
}

/// On a 50 mm window the paper's triple and full strips run out of levels before 2e6 Pa:
/// `--compare-exact` compares each law over the pressures it reaches instead of failing.
#[test]
fn compare_exact_over_the_pressures_a_law_reaches() {
    let v = json(&[
        "pressure",
        "--json",
        "--compare-exact",
        "--window",
        "0.05x0.05",
        "--pressures",
        "1e5,2e6",
    ]);
    let c = &v["compare_exact"];
    let exact = c["pressures"].as_array().unwrap();
    assert_eq!(exact.len(), 2);
    let mut short = 0;
    for var in c["variants"].as_array().unwrap() {
        let pts = var["points"].as_array().unwrap();
        assert!(!pts.is_empty() && pts.len() <= 2);
        // the points it has are the exact curve's first pressures, and its RMS is theirs
        let mut ms = 0.0;
        for (p, e) in pts.iter().zip(exact) {
            assert_eq!(num(p, "pressure"), num(e, "pressure"));
            ms += num(p, "relative_difference").powi(2);
        }
        let rms = (ms / pts.len() as f64).sqrt();
        assert!((num(var, "rms_relative_difference") - rms).abs() < 1e-12);
        short += usize::from(pts.len() < 2);
    }
    assert!(
        short > 0,
        "a paper law stops short of 2e6 Pa on this window"
    );
    for b in c["bearing"].as_array().unwrap() {
        assert_eq!(b["points"].as_array().unwrap().len(), 2);
    }
}
