//! Project tasks.
//!
//! `cargo xtask reproduce-figures [--out DIR] [--quick]` runs the whole chain
//! (`tyre_contact::report::generate`) on the embedded default particulate surface (fixed
//! seed) and on the CAPTIF profile `fixtures/captif/20211011_aylesbury_dec_station_0.dat`
//! (shipped with the repository; a missing file is an error), writing `DIR/default/` and
//! `DIR/captif/` (default `DIR = target/figures` under the workspace root, never the source
//! tree).
//!
//! `cargo xtask doc [--open]` builds the API docs with the equations rendered (module
//! [`doc`]).
//!
//! `cargo xtask survey --samples N --out FILE [--dx M] [--seed S]` writes a seeded
//! particulate road survey as CSV, streaming (module [`survey`]).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Parser, Subcommand};
use tyre_contact::input::InputArgs;
use tyre_contact::report::{ReportOptions, generate};

mod doc;
mod survey;

/// Project tasks.
#[derive(Debug, Parser)]
#[command(name = "xtask", about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Draw every figure of the paper the method produces, and the report, on the embedded
    /// default surface and on the CAPTIF profile.
    ReproduceFigures {
        /// Output folder (default: target/figures under the workspace root).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Shorter force pass (0.05 s) and no belt dynamics: a smoke run.
        #[arg(long)]
        quick: bool,
    },
    /// Build the API docs of the workspace (`cargo doc --workspace --no-deps`) with the
    /// KaTeX header, so that the equations render, into target/doc.
    Doc {
        /// Open the docs in a browser afterwards.
        #[arg(long)]
        open: bool,
        /// Further arguments of `cargo doc` (after `--`).
        #[arg(last = true, value_name = "CARGO_DOC_ARGS")]
        extra: Vec<String>,
    },
    /// Write a seeded particulate road survey as `x_mm,z_mm` CSV, streaming in bounded
    /// memory, to measure the streamed `envelope` and `texture` runs.
    Survey {
        /// Samples to write.
        #[arg(long, default_value_t = 10_000_000)]
        samples: u64,
        /// Output file (a 10^7-sample survey is about 190 MB).
        #[arg(long, value_name = "FILE")]
        out: PathBuf,
        /// Sample spacing (m).
        #[arg(long, default_value_t = 1e-4)]
        dx: f64,
        /// Seed of the random numbers.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

/// The workspace root: the parent of this crate's manifest folder.
fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// The CAPTIF profile, `fixtures/captif/...` under the workspace root.
fn captif_path(root: &Path) -> PathBuf {
    root.join("fixtures").join(test_fixtures::CAPTIF)
}

/// Runs the report on the default surface and on `captif` into `out`.
/// Returns the folders written.
fn reproduce(out: &Path, captif: &Path, quick: bool) -> anyhow::Result<Vec<PathBuf>> {
    let mut opts = ReportOptions::default();
    if quick {
        opts.duration = Some(0.05);
        opts.dynamics_duration = None;
    }
    let mut written = Vec::new();
    anyhow::ensure!(
        captif.is_file(),
        "the CAPTIF fixture {} is missing (the repository ships it under fixtures/)",
        captif.display()
    );
    let cases = [
        ("default", InputArgs::default()),
        (
            "captif",
            InputArgs {
                input: Some(captif.to_path_buf()),
                ..InputArgs::default()
            },
        ),
    ];
    for (name, args) in cases {
        let t = Instant::now();
        let input = args.load()?;
        let dir = out.join(name);
        let summary = generate(&input, &opts, &dir)?;
        eprintln!(
            "{name}: {} files in {} ({:.1} s)",
            summary.files.len(),
            dir.display(),
            t.elapsed().as_secs_f64()
        );
        for (stage, secs) in &summary.timings {
            eprintln!("  {stage}: {secs:.1} s");
        }
        for m in &summary.missing {
            eprintln!("  not produced: {m}");
        }
        written.push(dir);
    }
    Ok(written)
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::ReproduceFigures { out, quick } => {
            let root = workspace_root();
            let out = out.unwrap_or_else(|| root.join("target/figures"));
            let t = Instant::now();
            reproduce(&out, &captif_path(&root), quick).map(|dirs| {
                println!(
                    "reproduce-figures: {} reports in {:.1} s: {}",
                    dirs.len(),
                    t.elapsed().as_secs_f64(),
                    dirs.iter()
                        .map(|d| d.join("report.html").display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
            })
        }
        Command::Doc { open, extra } => doc::run(&workspace_root(), open, &extra),
        Command::Survey {
            samples,
            out,
            dx,
            seed,
        } => survey::write(
            &survey::SurveyParams {
                samples,
                dx,
                seed,
                ..survey::SurveyParams::default()
            },
            &out,
        ),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            std::process::ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every figure and both reports are written and non-trivial, on a small input: a 0.3 m
    /// profile cut from the embedded surface's triple strip, written as CSV, so the test is
    /// fast and exercises the file path of the chain.
    #[test]
    fn reproduce_writes_every_file() {
        let dir = std::env::temp_dir().join(format!("xtask-reproduce-{}", std::process::id()));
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
        let mut csv = String::from("x,z\n");
        for (r, z) in p.z[..n].iter().enumerate() {
            csv.push_str(&format!("{:.9e},{:.9e}\n", r as f64 * p.dx, z));
        }
        let small = dir.join("small.csv");
        std::fs::write(&small, csv).unwrap();
        let args = InputArgs {
            input: Some(small),
            dx: Some(p.dx),
            ..InputArgs::default()
        };
        let input = args.load().unwrap();
        let opts = ReportOptions {
            duration: Some(0.02),
            dynamics_duration: Some(0.005),
            ..ReportOptions::default()
        };
        let out = dir.join("out");
        let summary = generate(&input, &opts, &out).unwrap();
        assert!(summary.missing.is_empty(), "missing: {:?}", summary.missing);
        let stems = [
            "fig05_envelopes",
            "fig06_strips",
            "fig07_levels",
            "fig08_stiffness",
            "fig09_pressure",
            "fig11_static",
            "fig12_long_wave",
            "fig13_penetration",
            "fig_force_time",
            "fig_force_spectrum",
        ];
        for s in stems {
            let png = std::fs::metadata(out.join(format!("{s}.png")))
                .unwrap()
                .len();
            let svg = std::fs::metadata(out.join(format!("{s}.svg")))
                .unwrap()
                .len();
            assert!(png > 15_000, "{s}.png only {png} bytes");
            assert!(svg > 5_000, "{s}.svg only {svg} bytes");
        }
        let md = std::fs::read_to_string(out.join("report.md")).unwrap();
        for needle in [
            "## Per-level results",
            "| n | L_sn (mm) |",
            "## Operating point and fits",
            "eq. 13 (K_d, N/m^3)",
            "## Static solution and forces",
            "peak pressure",
            "## Comparison with the paper",
            "| K_s0 (secant at p_s0) |",
            "![",
        ] {
            assert!(md.contains(needle), "report.md lacks {needle:?}");
        }
        let html = std::fs::read_to_string(out.join("report.html")).unwrap();
        assert!(html.contains("<img src=\"fig08_stiffness.png\""));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn captif_path_is_the_fixture() {
        let p = captif_path(&workspace_root());
        assert!(p.is_file(), "{}", p.display());
        assert_eq!(
            p.canonicalize().unwrap(),
            test_fixtures::path(test_fixtures::CAPTIF)
                .canonicalize()
                .unwrap()
        );
    }
}
