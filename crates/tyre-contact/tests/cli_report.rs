//! `tyre-contact report`: writes the figures and the report for a small profile, and refuses a
//! missing input with a one-line error and exit code 2.

use std::process::Command;

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
}

#[test]
fn report_on_a_small_profile_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("cli-report-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // 0.3 m of a triple strip profile of the embedded surface, as a z column at 0.25 mm.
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
    let out = dir.join("out");
    let o = exe()
        .args(["report", "--input"])
        .arg(&input)
        .args([
            "--dx",
            &p.dx.to_string(),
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
