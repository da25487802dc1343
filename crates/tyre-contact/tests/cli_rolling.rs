//! `tyre-contact rolling` end to end: the binary on the embedded default surface and on the
//! CAPTIF profile (the paper's load case: 2500 N, b = 0.14 m, 50 km/h).

use std::path::Path;
use std::process::Command;

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
        .arg("rolling")
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The CAPTIF profile of `fixtures/`.
fn captif() -> String {
    test_fixtures::path_str(test_fixtures::CAPTIF)
}

fn json_of(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

/// A JSON array of numbers.
fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn check_paper_case(v: &serde_json::Value, steps: usize) {
    let s = &v["static"];
    let load = s["load"].as_f64().unwrap();
    assert!((load - 2500.0).abs() < 2500.0 * 1e-6, "load {load}");
    let length = s["contact_length"].as_f64().unwrap();
    assert!((0.08..=0.13).contains(&length), "contact length {length}");
    for key in [
        "x",
        "w",
        "pressure",
        "static_envelope",
        "k_static",
        "k_dynamic",
    ] {
        assert_eq!(
            s[key].as_array().unwrap().len(),
            s["x"].as_array().unwrap().len(),
            "{key}"
        );
    }
    for key in [
        "tension",
        "mass_per_area",
        "speed",
        "sidewall_stiffness",
        "tread_stiffness",
        "static_contact_stiffness",
        "contact_stiffness_series",
        "radius",
        "width",
    ] {
        assert!(s["params"][key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert!((s["params"]["speed"].as_f64().unwrap() - 50.0 / 3.6).abs() < 1e-12);
    let f = &v["forces"];
    let total = f["total"].as_array().unwrap();
    assert_eq!(total.len(), steps);
    assert!(total.iter().all(|x| x.as_f64().unwrap() >= 0.0));
    assert!(f["mean"].as_f64().unwrap() > 0.0);
    assert!(f["rms"].as_f64().unwrap() > 0.0);
    assert!(f["dt"].as_f64().unwrap() > 0.0);
    for key in ["long_wave", "contacts", "stiffness"] {
        assert_eq!(f[key].as_array().unwrap().len(), steps, "{key}");
    }
    for b in f["third_octave"].as_array().unwrap() {
        assert!(b["centre_hz"].as_f64().unwrap() > 0.0);
        assert!(b["level_db"].as_f64().unwrap().is_finite());
    }
}

#[test]
fn embedded_default_surface_json() {
    let out = run(&["--json", "--duration", "0.01"]);
    let v = json_of(&out);
    // dx = 0.25 mm at 50 km/h: 0.01 s is 556 steps.
    let steps = (0.01 * 50.0 / 3.6 / 0.25e-3_f64).round() as usize;
    check_paper_case(&v, steps);
    assert!(!v["forces"]["third_octave"].as_array().unwrap().is_empty());
}

#[test]
fn captif_profile_json() {
    let path = captif();
    let path = path.as_str();
    let out = run(&[
        "--input",
        path,
        "--format",
        "captif",
        "--json",
        "--duration",
        "0.002",
    ]);
    let v = json_of(&out);
    let dt = v["forces"]["dt"].as_f64().unwrap();
    check_paper_case(&v, (0.002 / dt).round() as usize);
    // The road's own secant stiffness, not the paper's default.
    assert_ne!(
        v["static"]["params"]["static_contact_stiffness"]
            .as_f64()
            .unwrap(),
        4.25e8
    );
}

/// `--dynamics 2d` on the CAPTIF profile: 14 shifted copies of the profile (0.0375 mm)
/// coarsened by bin maxima towards the 1 mm belt grid (bins of floor(1 / 0.0375) = 26
/// samples, 0.975 mm), one road sample per step, the moving stiffness refactored as contacts
/// come and go.
#[test]
fn captif_profile_dynamics() {
    let path = captif();
    let path = path.as_str();
    let out = run(&[
        "--input",
        path,
        "--json",
        "--duration",
        "0.005",
        "--dynamics",
        "2d",
        "--probe",
        "0",
    ]);
    let v = json_of(&out);
    let d = &v["dynamics"];
    let dt = d["dt"].as_f64().unwrap();
    // the force pass keeps the profile's own spacing: 26 of its steps make one belt step
    let force_dt = v["forces"]["dt"].as_f64().unwrap();
    assert!((dt / force_dt - 26.0).abs() < 1e-9, "dt {dt} vs {force_dt}");
    assert!((dt * 50.0 / 3.6 - 0.975e-3).abs() < 1e-6, "dt {dt}");
    assert_eq!(d["variant"], "2d");
    assert_eq!(d["solver"], "split");
    assert_eq!(d["y"].as_array().unwrap().len(), 14);
    let force: Vec<f64> = floats(&d["force"]);
    assert!(force.len() >= 68, "{} steps", force.len());
    let mean = force.iter().sum::<f64>() / force.len() as f64;
    assert!(
        mean > 0.0 && force.iter().all(|f| f.is_finite()),
        "mean {mean}"
    );
    assert!(d["factorizations"].as_u64().unwrap() > 1);
    assert_eq!(d["completed"], true);
}

#[test]
fn summary_and_csv_output() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rolling-out");
    let _ = std::fs::remove_dir_all(&dir);
    let out = run(&["--duration", "0.005", "--out", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for word in [
        "load 2500.0 N",
        "contact length",
        "peak pressure",
        "RMS",
        "dominant band",
    ] {
        assert!(text.contains(word), "{word} missing in\n{text}");
    }
    for file in ["static.csv", "forces.csv", "third_octave.csv"] {
        let body = std::fs::read_to_string(dir.join(file)).unwrap();
        assert!(body.lines().count() > 2, "{file}");
    }
}

#[test]
fn speed_above_the_wave_speed_is_a_one_line_error() {
    // c = sqrt(3e4 / 10) = 54.8 m/s = 197 km/h.
    let out = run(&["--speed", "250", "--duration", "0.001"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("wave speed"), "{err}");
    assert!(err.contains("69.4"), "{err}");
}

#[test]
fn load_and_approach_conflict() {
    let out = run(&["--load", "2000", "--approach", "0.003"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `--dynamics`: the belt dynamics run on the road coarsened to the 1 mm belt grid, one road
/// sample per step, so dt = 1 mm / c_r = 7.2e-5 s at 50 km/h; the force the belt receives is
/// positive on average and the JSON carries its documented fields.
#[test]
fn rolling_dynamics_on_the_embedded_default() {
    for variant in ["1d", "linear"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
            .args([
                "rolling",
                "--duration",
                "0.01",
                "--json",
                "--dynamics",
                variant,
            ])
            .args(["--probe", "0", "--snapshot", "0.005"])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let d = &j["dynamics"];
        let dt = d["dt"].as_f64().unwrap();
        assert!(
            (dt - 1e-3 / (50.0 / 3.6)).abs() < 1e-9,
            "{variant}: dt {dt}"
        );
        let force = d["force"].as_array().unwrap();
        assert!(force.len() >= 130, "{variant}: {} steps", force.len());
        let mean = force.iter().map(|v| v.as_f64().unwrap()).sum::<f64>() / force.len() as f64;
        assert!(mean > 0.0, "{variant}: mean force {mean}");
        assert!(!d["displacement_probe"].as_array().unwrap().is_empty());
        assert!(!d["third_octave"].as_array().unwrap().is_empty());
        assert_eq!(d["completed"], serde_json::Value::Bool(true));
    }
}

/// `--dynamics-solver`: the linear variant runs on the modal path by default and gives the
/// sparse Cholesky's forces; the modal solver refuses the moving stiffness, and a bad
/// `--dynamics-dt` is refused, each with exit code 2 and a one-line message.
#[test]
fn rolling_dynamics_solvers_agree() {
    let run_json = |extra: &[&str]| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
            .args([
                "rolling",
                "--duration",
                "0.01",
                "--json",
                "--dynamics",
                "linear",
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let fast = run_json(&[]);
    let slow = run_json(&["--dynamics-solver", "sparse"]);
    assert_eq!(fast["dynamics"]["solver"], "modal");
    assert_eq!(slow["dynamics"]["solver"], "sparse");
    let f: Vec<f64> = fast["dynamics"]["force"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let s: Vec<f64> = slow["dynamics"]["force"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), s.len());
    let fmax = s.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(fmax > 10.0, "max force {fmax}");
    assert!(f.iter().zip(&s).all(|(a, b)| (a - b).abs() <= 1e-9 * fmax));

    for (extra, needle) in [
        (
            &["--dynamics", "2d", "--dynamics-solver", "modal"][..],
            "solver",
        ),
        (
            &["--dynamics", "linear", "--dynamics-dt", "-1e-5"][..],
            "--dynamics-dt",
        ),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
            .args(["rolling", "--duration", "0.01"])
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// Mean total contact force over one whole pass (the default duration) over the wheel load,
/// with the JSON fields that state it.
fn whole_pass(extra: &[&str]) -> (f64, serde_json::Value) {
    let mut args = vec!["--load", "2500", "--json"];
    args.extend_from_slice(extra);
    let v = json_of(&run(&args));
    let s = &v["static"];
    let f = &v["forces"];
    let load = s["load"].as_f64().unwrap();
    assert!(
        (load - 2500.0).abs() < 2500.0 * 1e-6,
        "{extra:?}: load {load}"
    );
    let mean = f["mean"].as_f64().unwrap();
    let ratio = f["mean_over_load"].as_f64().unwrap();
    assert!((ratio - mean / load).abs() < 1e-12 * ratio);
    // one whole pass: the steps are the samples of the track
    let total = f["total"].as_array().unwrap();
    let from_series = total.iter().map(|x| x.as_f64().unwrap()).sum::<f64>() / total.len() as f64;
    assert!((from_series / mean - 1.0).abs() < 1e-9);
    // the whole-pass factor of the law, computed without time stepping
    let factor = s["force_factor"].as_f64().unwrap();
    assert!(
        (factor / ratio - 1.0).abs() < 1e-6,
        "{extra:?}: {factor} vs {ratio}"
    );
    // the fluctuation is still there
    assert!(f["rms"].as_f64().unwrap() > 0.01 * load, "{extra:?}: RMS");
    let bands = f["third_octave"].as_array().unwrap();
    assert!(
        bands.iter().any(|b| b["level_db"].as_f64().unwrap() > 0.0),
        "{extra:?}: spectrum"
    );
    (ratio, v)
}

/// The default road law (consistent) on the embedded default surface, another seed of the
/// particulate generator and the CAPTIF profile: over one whole pass the mean total contact
/// force is the 2500 N wheel load within 2 %.
#[test]
fn mean_force_over_a_whole_pass_is_the_wheel_load() {
    let captif = captif();
    for extra in [
        vec![],
        vec!["--seed", "7"],
        vec!["--input", captif.as_str(), "--format", "captif"],
    ] {
        let (ratio, v) = whole_pass(&extra);
        eprintln!("{extra:?}: mean / load {ratio:.5}");
        assert_eq!(v["forces"]["road_law"], "consistent");
        assert!((ratio - 1.0).abs() < 0.02, "{extra:?}: mean / load {ratio}");
        assert_eq!(v["static"]["road_law_converged"], true);
    }
}

/// The paper's construction (`--road-law table`) on the default surface carries more than
/// twice the load, and says so.
#[test]
fn papers_road_law_shows_its_factor() {
    let (ratio, v) = whole_pass(&["--road-law", "table"]);
    eprintln!("table: mean / load {ratio:.4}");
    assert_eq!(v["forces"]["road_law"], "table");
    assert!(ratio > 2.0, "table: mean / load {ratio}");
}

/// The belt dynamics follow the consistent road law and move about the static belt, and the
/// axle settles under the wheel load (`--dynamics-axle settled`, the default): over one whole
/// pass (the default duration) the time mean of the total contact force on the belt is the
/// wheel load within 2 % for every variant. With the axle held at the static approach
/// (`--dynamics-axle held`, the first reading) the moving stiffness of eq. 23 falls short
/// (measured 0.955 for 2-D and 0.866 for 1-D) and the linear belt stays at the load
/// (`docs/method.md`, section 8).
#[test]
fn dynamics_mean_force_over_a_whole_pass_is_the_wheel_load() {
    for variant in ["1d", "2d", "linear"] {
        let mut held_ratio = f64::NAN;
        for axle in ["held", "settled"] {
            let v = json_of(&run(&[
                "--load",
                "2500",
                "--json",
                "--dynamics",
                variant,
                "--dynamics-axle",
                axle,
            ]));
            let d = &v["dynamics"];
            let load = d["load"].as_f64().unwrap();
            assert!(
                (load - 2500.0).abs() < 2500.0 * 1e-6,
                "{variant}: load {load}"
            );
            let force: Vec<f64> = floats(&d["force"]);
            let mean = force.iter().sum::<f64>() / force.len() as f64;
            let ratio = d["mean_over_load"].as_f64().unwrap();
            assert!((ratio - mean / load).abs() < 1e-12, "{variant}");
            let static_force = d["static_force"].as_f64().unwrap();
            let approach = d["approach"].as_f64().unwrap();
            eprintln!(
                "{variant} {axle}: {} steps, mean / load {ratio:.5}, static force / load {:.5}, RMS {:.1} N, approach {:.4} mm, {} runs",
                force.len(),
                static_force / load,
                d["rms"].as_f64().unwrap(),
                approach * 1e3,
                d["settle_rounds"]
            );
            assert_eq!(d["axle"], axle);
            // the static pressure on the belt grid carries the load to its quadrature
            assert!(
                (static_force / load - 1.0).abs() < 0.01,
                "{variant}: {static_force}"
            );
            assert!(d["rms"].as_f64().unwrap() > 0.01 * load, "{variant}: RMS");
            assert_eq!(d["completed"], true);
            if axle == "held" {
                assert_eq!(approach, 0.0, "{variant}");
                held_ratio = ratio;
                continue;
            }
            assert_eq!(d["settle_converged"], true, "{variant}");
            assert!((ratio - 1.0).abs() < 0.02, "{variant}: mean / load {ratio}");
            // the settled mean is the load the static pressure carries, to the tolerance
            assert!(
                (mean / static_force - 1.0).abs() < 1e-3,
                "{variant}: mean {mean}, static force {static_force}"
            );
            if variant == "linear" {
                // the linear belt carries the load at the static approach already
                assert!((held_ratio - 1.0).abs() < 0.02, "linear held {held_ratio}");
            } else {
                // the moving stiffness needs the axle to settle: the held axle falls short
                assert!(held_ratio < 0.98, "{variant}: held {held_ratio}");
                assert!(approach > 0.0, "{variant}: approach {approach}");
            }
        }
    }
}
