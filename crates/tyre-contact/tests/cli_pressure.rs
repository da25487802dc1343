//! `tyre-contact pressure` run as a binary.

use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn num(v: &serde_json::Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing or not a number in {v}"))
}

#[test]
fn pressure_json_on_the_embedded_default() {
    let out = run(&["pressure", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let levels = v["levels"].as_array().expect("levels");
    assert!(levels.len() >= 8, "{} levels", levels.len());
    let mut p_prev = 0.0;
    let mut k_prev = 0.0;
    for (i, l) in levels.iter().enumerate() {
        assert_eq!(l["n"].as_u64(), Some(i as u64));
        let p = num(l, "pressure");
        let w = num(l, "displacement");
        let (ki, kts, kb, k) = (
            num(l, "k_indentation"),
            num(l, "k_tension_shear"),
            num(l, "k_bending"),
            num(l, "k_total"),
        );
        // eq. 9: the series combination of the three mechanisms
        if ki > 0.0 {
            let series = 1.0 / (1.0 / ki + 1.0 / kts + 1.0 / kb);
            assert!((k / series - 1.0).abs() < 1e-9, "level {i}");
        } else {
            assert_eq!(k, 0.0);
        }
        // eq. 12: shares sum to the displacement
        let s = num(l, "w_indentation") + num(l, "w_tension_shear") + num(l, "w_bending");
        assert!(
            (s - w).abs() <= 1e-12 + 1e-9 * w.abs(),
            "level {i}: {s} vs {w}"
        );
        // eq. 14 from the previous level
        if i == 0 {
            assert_eq!(p, 0.0);
        } else {
            let step = num(l, "step");
            let expected = p_prev + 0.5 * (k + k_prev) * step;
            assert!((p - expected).abs() <= 1e-9 * p.abs().max(1.0), "level {i}");
        }
        p_prev = p;
        k_prev = k;
    }
    // pressure rises with displacement over the loaded levels except where the last level
    // steps back (envelope becoming the profile)
    let ps: Vec<f64> = levels.iter().map(|l| num(l, "pressure")).collect();
    for i in 1..ps.len() - 1 {
        assert!(ps[i] >= ps[i - 1], "pressure falls at level {i}: {ps:?}");
    }
    let op = &v["operating_point"];
    assert_eq!(num(op, "pressure"), 2e5);
    let w_op = num(op, "displacement");
    // between the displacements of the two levels whose pressures bracket 2e5 Pa
    let i = ps
        .iter()
        .position(|&p| p >= 2e5)
        .expect("2e5 Pa is on the curve");
    let (w_a, w_b) = (
        num(&levels[i - 1], "displacement"),
        num(&levels[i], "displacement"),
    );
    assert!(w_op > w_a && w_op <= w_b, "{w_a} < {w_op} <= {w_b}");
    assert!((num(&v, "secant_stiffness") - 2e5 / w_op).abs() < 1e-6 * 2e5 / w_op);
    for key in ["c1", "c2", "w_sat", "residual"] {
        assert!(num(&v["fit_eq13"], key).is_finite(), "fit_eq13.{key}");
    }
    for key in ["c1", "c2", "w_sat", "p_sat", "residual"] {
        assert!(num(&v["fit_eq15"], key).is_finite(), "fit_eq15.{key}");
    }
    assert_eq!(v["fit_eq13"]["converged"], true);
    assert_eq!(v["fit_eq15"]["converged"], true);
    let last = levels.last().unwrap();
    assert_eq!(num(&v["fit_eq15"], "w_sat"), num(last, "displacement"));
    assert_eq!(num(&v["fit_eq15"], "p_sat"), num(last, "pressure"));
    assert_eq!(num(&v, "k_tread"), 3e9);
}

#[test]
fn pressure_beyond_the_curve_is_a_one_line_error() {
    let out = run(&["pressure", "--operating-pressure", "1e12"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("supports at most"), "{err}");
}

#[test]
fn tyre_file_is_read_and_checked() {
    let dir =
        std::env::temp_dir().join(format!("tyre-contact-cli-pressure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("tyre.toml");
    std::fs::write(&good, "tension = 6e4\n").unwrap();
    let out = run(&["pressure", "--json", "--tyre", good.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(num(&v["tyre"], "tension"), 6e4);
    // K_ts = 2 pi^2 (N_x + S_x) / L^2 with N_x = 6e4
    let l = &v["levels"][3];
    let l_n = num(l, "mean_interval");
    let kts = 2.0 * std::f64::consts::PI.powi(2) * (6e4 + 1.5e5) / (l_n * l_n);
    assert!((num(l, "k_tension_shear") / kts - 1.0).abs() < 1e-12);

    let bad = dir.join("tyre.json");
    std::fs::write(&bad, "{\"poisson_ratio\": 0.7}").unwrap();
    let out = run(&["pressure", "--tyre", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("poisson_ratio") && err.contains("tyre.json"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `curve` is the default (bearing) law's pressure-displacement points, increasing, from the
/// origin, consistent with `law.operating_point`; `--model paper` gives the level table's
/// monotone points and its operating point, equal to `operating_point`.
#[test]
fn pressure_json_curve_of_each_model() {
    let parse = |args: &[&str]| -> serde_json::Value {
        let out = run(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).expect("JSON")
    };
    let v = parse(&["pressure", "--json"]);
    assert_eq!(v["model"], "bearing");
    let curve = v["curve"].as_array().expect("curve");
    assert!(curve.len() > 100, "the bearing law integrates a fine grid");
    assert_eq!(num(&curve[0], "pressure"), 0.0);
    assert_eq!(num(&curve[0], "displacement"), 0.0);
    for pair in curve.windows(2) {
        assert!(num(&pair[1], "pressure") > num(&pair[0], "pressure"));
        assert!(num(&pair[1], "displacement") > num(&pair[0], "displacement"));
    }
    // the operating point lies on the curve: interpolate it at 2e5 Pa
    let i = curve
        .iter()
        .position(|c| num(c, "pressure") >= 2e5)
        .expect("2e5 Pa on the curve");
    let (a, b) = (&curve[i - 1], &curve[i]);
    let t = (2e5 - num(a, "pressure")) / (num(b, "pressure") - num(a, "pressure"));
    let w = num(a, "displacement") + t * (num(b, "displacement") - num(a, "displacement"));
    let law = &v["law"];
    assert!((num(&law["operating_point"], "displacement") - w).abs() < 1e-12);
    assert!((num(law, "secant_stiffness") - 2e5 / w).abs() < 1e-6 * 2e5 / w);
    assert!(num(law, "tangent_stiffness") > num(law, "secant_stiffness"));

    let p = parse(&["pressure", "--json", "--model", "paper"]);
    assert_eq!(p["model"], "paper");
    let op = num(&p["law"]["operating_point"], "displacement");
    assert_eq!(op, num(&p["operating_point"], "displacement"));
    let levels = p["curve"].as_array().expect("curve").len();
    assert!(levels <= p["levels"].as_array().unwrap().len() + 1);

    let bad = run(&["pressure", "--model", "exactly"]);
    assert_eq!(bad.status.code(), Some(2));
}

/// A profile on which the eq. 15 fit fails (`fixtures/small/sine-10mm.csv`, a pure 10 mm
/// sine: its levels rise as one power of the pressure, so one constant of eq. 15 runs off
/// beyond 1e12). The fit is auxiliary: exit 0, one warning line on stderr, the complete curve
/// and levels, and `{"converged": false, "reason": ...}` in `fit_eq15`.
#[test]
fn a_failed_eq15_fit_keeps_the_curve() {
    let input = test_fixtures::path_str("small/sine-10mm.csv");
    let out = run(&["pressure", "--input", &input, "--dx", "1e-4", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.starts_with("warning: ") && err.contains("eq. 15") && err.contains("1e12"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["fit_eq15"]["converged"], false, "{}", v["fit_eq15"]);
    let reason = v["fit_eq15"]["reason"].as_str().expect("reason");
    assert!(
        reason.contains("eq. 15") && reason.contains("1e12"),
        "{reason}"
    );
    // The other fit and the curve are untouched by the failure.
    assert_eq!(v["fit_eq13"]["converged"], true, "{}", v["fit_eq13"]);
    assert_eq!(num(&v, "samples"), 4000.0);
    let levels = v["levels"].as_array().expect("levels");
    assert!(levels.len() >= 8, "{} levels", levels.len());
    let curve = v["curve"].as_array().expect("curve");
    assert!(curve.len() >= 1000, "{} curve points", curve.len());
    let (mut w_prev, mut p_prev) = (-1.0, -1.0);
    for c in curve {
        let (w, p) = (num(c, "displacement"), num(c, "pressure"));
        assert!(
            w.is_finite() && p.is_finite() && w >= w_prev && p >= p_prev,
            "{c}"
        );
        (w_prev, p_prev) = (w, p);
    }
    // The curve spans its levels (and the operating point).
    let last = levels.last().unwrap();
    assert!(p_prev >= num(last, "pressure"), "{p_prev} {last}");
    assert!(w_prev >= num(last, "displacement"), "{w_prev} {last}");
    let op = &v["operating_point"];
    assert_eq!(num(op, "pressure"), 2e5);
    assert!(
        num(op, "displacement") > 0.0 && num(op, "displacement") < w_prev,
        "{op}"
    );
}
