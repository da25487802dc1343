//! `tyre-contact report`: writes the figures and the report for a small profile, and refuses a
//! missing input with a one-line error and exit code 2.

use std::path::PathBuf;
use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
}

/// A fresh folder `<name>-<pid>` in the temporary directory holding `small.csv`: 0.3 m of a
/// triple strip profile of the embedded surface as a `z` column at 0.25 mm; the folder, the
/// file and the spacing as a `--dx` argument.
fn small_profile(name: &str) -> (PathBuf, PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let surface = tyre_contact::profile_core::synth::default_surface();
    let p = tyre_contact::profile_core::strip::strip_profile(
        &surface,
        0.075,
        0.01,
        tyre_contact::profile_core::strip::StripVariant::Triple,
    )
    .unwrap();
    let n = (0.3 / p.dx) as usize;
    let mut csv = String::from("z\n");
    for z in &p.z[..n] {
        csv.push_str(&format!("{z:.9e}\n"));
    }
    let input = dir.join("small.csv");
    std::fs::write(&input, csv).unwrap();
    (dir, input, p.dx.to_string())
}

#[test]
fn report_on_a_small_profile_writes_every_file() {
    let (dir, input, dx) = small_profile("cli-report");
    let out = dir.join("out");
    let o = exe()
        .args(["report", "--input"])
        .arg(&input)
        .args([
            "--dx",
            &dx,
            "--duration",
            "0.02",
            "--dynamics-duration",
            "0.005",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        o.stderr.is_empty(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut pngs = 0;
    for entry in std::fs::read_dir(&out).unwrap() {
        let path = entry.unwrap().path();
        let len = std::fs::metadata(&path).unwrap().len();
        match path.extension().and_then(|e| e.to_str()) {
            Some("png") => {
                pngs += 1;
                assert!(len > 15_000, "{} only {len} bytes", path.display());
            }
            Some("svg") => assert!(len > 5_000, "{} only {len} bytes", path.display()),
            _ => {}
        }
    }
    assert_eq!(pngs, 10, "ten figures");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Comparison with the paper"));
    assert!(
        md.contains("| wheel load | 2500 |"),
        "the static solution meets the load"
    );
    assert!(out.join("report.html").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_input_is_a_one_line_error_with_exit_code_2() {
    let o = exe()
        .args(["report", "--input", "/nonexistent/road.csv", "--out"])
        .arg(std::env::temp_dir().join("cli-report-never"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("/nonexistent/road.csv"), "{err}");
}

/// Rows of a CSV file with a header, split at commas (the report's names hold none).
fn csv_rows(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect::<Vec<_>>();
    let rows = lines
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>())
        .inspect(|r| assert_eq!(r.len(), header.len(), "{r:?}"))
        .collect();
    (header, rows)
}

/// The report of the default surface: the laws against the exact contact of its centred
/// window and of the seeded gradings, read back from what the report writes.
#[test]
fn report_on_the_default_surface_compares_the_laws_with_exact_contact() {
    use tyre_contact::contact_mech::exact::{ExactParams, ExactSolver, centred_window};
    use tyre_contact::report::{ReportOptions, exact::ExactOptions, generate};
    let dir = std::env::temp_dir().join(format!("report-exact-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let input = tyre_contact::input::InputArgs::default().load().unwrap();
    // A 64 mm window (the default is 100 mm) keeps the test short.
    let eo = ExactOptions {
        window: 0.064,
        ..ExactOptions::default()
    };
    let opts = ReportOptions {
        duration: Some(0.02),
        dynamics_duration: None,
        exact: Some(eo.clone()),
        ..ReportOptions::default()
    };
    let summary = generate(&input, &opts, &dir).unwrap();
    for (stage, secs) in &summary.timings {
        eprintln!("{stage}: {secs:.1} s");
    }
    // Only the belt dynamics, not asked for here, are missing.
    assert!(
        summary
            .missing
            .iter()
            .all(|m| m.starts_with("belt dynamics")),
        "missing: {:?}",
        summary.missing
    );
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for needle in [
        "## Pressure laws against the exact contact",
        "### This surface",
        "### Stone gradings",
        "RMS vs exact (%)",
        "model (default): RMS vs exact (%)",
        "mean force / wheel load = ",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }

    // The exact curve of the report is the solver's on the centred window of the surface.
    let surface = match &input.data {
        tyre_contact::profile_core::read::SurfaceData::Surface(s) => s.clone(),
        _ => panic!("the default input is a surface"),
    };
    let window = centred_window(&surface, eo.window, eo.window).unwrap();
    let params = ExactParams {
        e_star: opts.tyre.e_star(),
        ..ExactParams::default()
    };
    let direct = ExactSolver::new(&window, params)
        .unwrap()
        .curve(&eo.pressures)
        .unwrap();

    // Fig. 9's data hold the exact curve (approach against pressure) beside the models.
    let (header, rows) = csv_rows(&dir.join("fig09_pressure.csv"));
    assert_eq!(header, ["series", "displacement_m", "pressure_pa"]);
    let exact: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r[0].starts_with("exact contact"))
        .map(|r| (r[1].parse().unwrap(), r[2].parse().unwrap()))
        .collect();
    assert_eq!(exact.len(), direct.points.len());
    for ((w, p), d) in exact.iter().zip(&direct.points) {
        assert!(
            (p / d.pressure - 1.0).abs() < 1e-8,
            "{p} against {}",
            d.pressure
        );
        assert!(
            (w / d.approach - 1.0).abs() < 1e-8,
            "{w} against {}",
            d.approach
        );
    }
    for name in [
        "single strip profile",
        "triple strip profile",
        "full strip profile",
    ] {
        assert!(rows.iter().any(|r| r[0] == name), "fig09 lacks {name}");
    }
    assert!(rows.iter().any(|r| r[0].starts_with("default law")));

    // The table: every law's RMS is finite and is the RMS of its own rows.
    let (header, rows) = csv_rows(&dir.join("model_vs_exact.csv"));
    assert_eq!(header[0], "case");
    let mut laws: Vec<(String, String)> =
        rows.iter().map(|r| (r[0].clone(), r[1].clone())).collect();
    laws.dedup();
    // window: 3 paper + 3 default; gradings: 3 x (paper, default)
    assert_eq!(laws.len(), 12, "{laws:?}");
    let mut rms_of = std::collections::HashMap::new();
    for (case, law) in &laws {
        let mine: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| &r[0] == case && &r[1] == law)
            .collect();
        let rel: Vec<f64> = mine
            .iter()
            .filter(|r| !r[5].is_empty())
            .map(|r| {
                let (a, w): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
                (w - a) / a
            })
            .collect();
        assert!(rel.len() >= 4, "{case} {law}: {} pressures", rel.len());
        let rms = (rel.iter().map(|v| v * v).sum::<f64>() / rel.len() as f64).sqrt();
        let stated: f64 = mine[0][6].parse().unwrap();
        assert!(stated.is_finite() && stated > 0.0, "{case} {law}: {stated}");
        assert!(
            (stated - rms).abs() < 1e-6 * rms,
            "{case} {law}: {stated} vs {rms}"
        );
        eprintln!("{case}, {law}: {:.1} %", rms * 100.0);
        rms_of.insert((case.clone(), law.clone()), rms);
    }
    // Per grading the default law is within the bound of the fidelity suite and better
    // than the paper's.
    for case in ["grading 2-6 mm", "grading 4-10 mm", "grading 6-14 mm"] {
        let paper = rms_of[&(case.into(), "paper (eq. 9-14): centre triple strip".into())];
        let default = rms_of[&(
            case.into(),
            "default (bearing): full strips tiling the area".into(),
        )];
        assert!(default < 0.15, "{case}: default law {default}");
        assert!(
            default < paper,
            "{case}: default {default} against paper {paper}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A relative difference.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// The JSON of a command's stdout.
fn json_of(o: &std::process::Output) -> serde_json::Value {
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `rolling --json` and `report` run the one chain (`tyre_contact::chain`): on the same input
/// and options they give the same static solution, `K_s0` and forces, and `pressure`, `rolling
/// --road-law table` and the report take `K_s0` from the same curve (the road profile of the
/// strip variant, the report's choice).
#[test]
fn rolling_pressure_and_report_give_the_same_numbers() {
    let (dir, input, dx) = small_profile("cli-report-same");
    let common = ["--dx", dx.as_str(), "--duration", "0.02"];
    let out = dir.join("out");
    let o = exe()
        .args(["report", "--input"])
        .arg(&input)
        .args(common)
        .args(["--dynamics-duration", "0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let rolling = |extra: &[&str]| {
        json_of(
            &exe()
                .args(["rolling", "--input"])
                .arg(&input)
                .args(common)
                .args(["--json", "--force-dx", "2.5e-4"])
                .args(extra)
                .output()
                .unwrap(),
        )
    };
    let r = rolling(&[]);
    for (group, field) in [
        ("static", "load"),
        ("static", "contact_length"),
        ("static", "approach"),
        ("static", "peak_pressure"),
        ("static", "mean_pressure"),
        ("static", "force_factor"),
        ("forces", "dt"),
        ("forces", "mean"),
        ("forces", "mean_over_load"),
        ("forces", "rms"),
        ("forces", "long_wave_rms"),
        ("forces", "k_d0"),
        ("forces", "k_l"),
    ] {
        let a = r[group][field].as_f64().unwrap();
        let b = report[group][field].as_f64().unwrap();
        assert!(
            rel(a, b) < 1e-12,
            "{group}.{field}: rolling {a}, report {b}"
        );
    }
    let k_s0 = |v: &serde_json::Value| v["static"]["params"]["static_contact_stiffness"].as_f64();
    assert_eq!(k_s0(&r), k_s0(&report));
    assert_eq!(
        r["forces"]["total"].as_array().unwrap().len() as u64,
        report["forces"]["steps"].as_u64().unwrap()
    );
    assert_eq!(report["forces"]["road_law"], "consistent");
    // the 2500 N load is met and the pass carries it
    assert!(rel(r["static"]["load"].as_f64().unwrap(), 2500.0) < 1e-6);
    // the curve laws keep the curve's secant at 2e5 Pa as K_s0: the same in all three
    let table = rolling(&["--road-law", "table"]);
    let secant = report["secant_stiffness"].as_f64().unwrap();
    assert!(rel(k_s0(&table).unwrap(), secant) < 1e-12);
    let pressure = json_of(
        &exe()
            .args(["pressure", "--input"])
            .arg(&input)
            .args(["--dx", dx.as_str(), "--json"])
            .output()
            .unwrap(),
    );
    let ks = pressure["secant_stiffness"].as_f64().unwrap();
    assert!(rel(ks, secant) < 1e-9, "pressure {ks}, report {secant}");
    // the secant of a real road is of the paper's order (4.25e8 N/m^3)
    assert!(secant > 1e8 && secant < 3e9, "K_s0 {secant}");
    let _ = std::fs::remove_dir_all(&dir);
}
