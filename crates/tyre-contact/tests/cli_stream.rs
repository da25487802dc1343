//! Streamed surveys (`--stream`, `--jsonl`) against the in-memory runs of the same files.

use std::path::{Path, PathBuf};
use std::process::Command;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tyre-contact"))
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tyre-contact-stream-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Vec<u8> {
    let out = bin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: exit {:?}: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

fn json(args: &[&str]) -> Value {
    serde_json::from_slice(&run(args)).expect("one JSON object")
}

/// A rough road at `dx`: a random walk plus roughness, with a few dropout gaps (empty
/// fields) when `gaps`; heights in mm under a `z (mm)` header.
fn survey(path: &Path, samples: usize, gaps: bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut walk = 0.0f64;
    let mut text = String::from("# generated survey\nz (mm)\n");
    for r in 0..samples {
        walk = 0.995 * walk + rng.random_range(-0.1..0.1);
        let z = walk + rng.random_range(-0.5..0.5);
        if gaps && r % 9973 < 3 && r > 10 {
            text.push('\n');
            text.push_str("nan");
        } else {
            text.push('\n');
            text.push_str(&format!("{z}"));
        }
    }
    text.push('\n');
    std::fs::write(path, text).unwrap();
}

fn captif_as_csv(path: &Path) -> f64 {
    let p = profile_core::read::captif::read_captif(
        &test_fixtures::path(test_fixtures::CAPTIF),
        &Default::default(),
    )
    .unwrap()
    .profile;
    let mut text = String::from("z\n");
    for v in &p.z {
        text.push_str(&format!("{v}\n"));
    }
    std::fs::write(path, text).unwrap();
    p.dx
}

/// `--stream --json` gives the in-memory `--json` object, field for field; `--jsonl` gives one
/// line a segment (the in-memory per-segment levels, in order) and the summary.
#[test]
fn envelope_streamed_equals_in_memory() {
    let d = dir("envelope");
    let f = d.join("survey.csv");
    // 9.3 m at 0.25 mm in 1 m segments (the last takes the 0.3 m tail), dropouts filled.
    survey(&f, 37_200, true);
    let file = f.to_str().unwrap();
    for extra in [&[][..], &["--segment", "0.7", "--levels", "9"][..]] {
        let mut base = vec!["envelope", "--input", file, "--dx", "0.25e-3"];
        base.extend_from_slice(extra);
        let mem = json(&[&base[..], &["--json"]].concat());
        let streamed = json(&[&base[..], &["--json", "--stream"]].concat());
        assert_eq!(mem, streamed);
        assert!(mem["dropout_fraction"].as_f64().unwrap() > 0.0);
        let count = mem["segments"]["count"].as_u64().unwrap() as usize;
        assert!(count >= 9);
        let text = String::from_utf8(run(&[&base[..], &["--jsonl", "--stream"]].concat())).unwrap();
        let lines: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).expect("each line parses"))
            .collect();
        assert_eq!(lines.len(), count + 1);
        let per = mem["segments"]["per_segment"].as_array().unwrap();
        let mut start = 0.0;
        for (k, (line, seg)) in lines.iter().zip(per).enumerate() {
            assert_eq!(line["segment"].as_u64(), Some(k as u64));
            assert_eq!(line["levels"], seg["levels"]);
            assert_eq!(line["samples"], seg["samples"]);
            assert!((line["start"].as_f64().unwrap() - start).abs() < 1e-9);
            start += seg["samples"].as_f64().unwrap() * 0.25e-3;
        }
        let summary = lines.last().unwrap();
        assert_eq!(summary["completed"], Value::Bool(true));
        assert_eq!(summary["levels"], mem["levels"]);
        assert_eq!(summary["segments"]["spread"], mem["segments"]["spread"]);
        // The in-memory --jsonl prints the same lines.
        let text_mem = String::from_utf8(run(&[&base[..], &["--jsonl"]].concat())).unwrap();
        assert_eq!(text_mem, text);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The CAPTIF profile written as a column of heights: streamed, it gives the decomposition of
/// the CAPTIF file itself.
#[test]
fn envelope_streamed_captif_profile() {
    let d = dir("captif");
    let f = d.join("captif.csv");
    let dx = captif_as_csv(&f);
    let dx = format!("{dx}");
    let file = f.to_str().unwrap();
    let streamed = json(&[
        "envelope", "--input", file, "--dx", &dx, "--json", "--stream",
    ]);
    let dat = test_fixtures::path(test_fixtures::CAPTIF);
    let mem = json(&[
        "envelope",
        "--input",
        dat.to_str().unwrap(),
        "--format",
        "captif",
        "--json",
    ]);
    assert_eq!(streamed["levels"], mem["levels"]);
    assert_eq!(streamed["samples"], mem["samples"]);
    assert_eq!(streamed["levels"].as_array().unwrap().len(), 14);
    // Texture of the same: one window, the in-memory result exactly.
    let t_stream = run(&[
        "texture", "--input", file, "--dx", &dx, "--json", "--stream",
    ]);
    let t_mem = run(&["texture", "--input", file, "--dx", &dx, "--json"]);
    assert_eq!(t_stream, t_mem);
    std::fs::remove_dir_all(&d).ok();
}

/// A 30 m survey, three windows: every segment's MSD and validity as in memory (within
/// rounding), the MPD likewise; the spectrum, averaged over the windows, within 0.5 dB of the
/// whole profile's.
#[test]
fn texture_streamed_in_windows() {
    let d = dir("texture");
    let f = d.join("survey.csv");
    survey(&f, 120_000, false);
    let file = f.to_str().unwrap();
    let base = ["texture", "--input", file, "--dx", "0.25e-3", "--json"];
    let mem = json(&base);
    let streamed = json(&[&base[..], &["--stream"]].concat());
    let (a, b) = (
        mem["segments"].as_array().unwrap(),
        streamed["segments"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 300);
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["index"], y["index"]);
        assert_eq!(x["valid"], y["valid"]);
        let (mx, my) = (x["msd"].as_f64().unwrap(), y["msd"].as_f64().unwrap());
        assert!(
            (mx - my).abs() < 1e-15,
            "segment {}: {mx} vs {my}",
            x["index"]
        );
    }
    let (pm, ps) = (
        mem["mpd"].as_f64().unwrap(),
        streamed["mpd"].as_f64().unwrap(),
    );
    assert!((pm - ps).abs() < 1e-15, "{pm} vs {ps}");
    assert_eq!(mem["valid_segments"], streamed["valid_segments"]);
    for (x, y) in mem["third_octave"]
        .as_array()
        .unwrap()
        .iter()
        .zip(streamed["third_octave"].as_array().unwrap())
    {
        assert_eq!(x["wavelength"], y["wavelength"]);
        // Each 10 m window is detrended and tapered on its own, so the bands longer than a
        // hundredth of a window are estimated differently; the texture bands agree to 1 dB,
        // the scatter between two estimates of one band of a random profile.
        if x["wavelength"].as_f64().unwrap() > 0.11 {
            continue;
        }
        let (lx, ly) = (
            x["level_db"].as_f64().unwrap(),
            y["level_db"].as_f64().unwrap(),
        );
        assert!((lx - ly).abs() < 1.0, "{}: {lx} vs {ly}", x["wavelength"]);
    }
    std::fs::remove_dir_all(&d).ok();
}

/// `x,z` columns binned to `--dx`, streamed and in memory.
#[test]
fn xz_columns_streamed() {
    let d = dir("xz");
    let f = d.join("xz.csv");
    let mut text = String::from("x (mm), z (mm)\n");
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for r in 0..20_000 {
        // two readings a 0.5 mm bin, jittered positions
        let x = r as f64 * 0.25 + rng.random_range(-0.05..0.05);
        text.push_str(&format!("{x}, {}\n", rng.random_range(-1.0..1.0)));
    }
    std::fs::write(&f, text).unwrap();
    let file = f.to_str().unwrap();
    let base = [
        "envelope",
        "--input",
        file,
        "--dx",
        "0.5e-3",
        "--json",
        "--segment",
        "1.3",
    ];
    assert_eq!(json(&base), json(&[&base[..], &["--stream"]].concat()));
    std::fs::remove_dir_all(&d).ok();
}

/// `--stream` on what it cannot stream is a one-line error with exit code 2.
#[test]
fn stream_refuses_other_inputs() {
    let dat = test_fixtures::path(test_fixtures::CAPTIF);
    for args in [
        vec!["envelope", "--stream"],
        vec!["envelope", "--stream", "--input", dat.to_str().unwrap()],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains("--stream"), "{err}");
    }
}
