//! `tyre-contact export`: the input, after the readers' cleaning (units to metres, dropouts
//! filled, profiles resampled to a uniform spacing), written as ASAM OpenCRG or ISO 5436-2
//! X3P for vehicle and tyre simulation or metrology tools.
//!
//! - `--to crg`: a surface is a grid of long sections on a straight reference line, a profile
//!   a lane of two identical long sections (`profile_core::write::crg`); `--crg-format`
//!   chooses the data variant (`krbi`, the specification's default, `kdbi`, `lrfi`, `ldfi`).
//! - `--to x3p`: a surface is `FeatureType SUR`, a profile `PRF` (one row); heights as
//!   doubles, with their MD5 checksums.
//! - `--profile`: write the analysis profile instead of the data as read: the strip profile
//!   of a surface (`--strip`, `--strip-width`, as the other commands analyse it).
//!
//! Without `--input` the embedded default surface is written. The file written is read back
//! and compared with what was meant to be written; the line printed says the largest
//! difference (zero for KDBI and X3P, the f32 or text rounding otherwise).

use std::path::PathBuf;

use crate::input::InputArgs;
use anyhow::Context;
use profile_core::read::crg::CrgVariant;
use profile_core::read::{DropoutPolicy, ReadOptions, SurfaceData, read_path};
use profile_core::write::{write_crg_profile, write_crg_surface, write_x3p, write_x3p_profile};

/// Options of `tyre-contact export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Target format: crg (ASAM OpenCRG) or x3p (ISO 5436-2).
    #[arg(long, value_name = "crg|x3p")]
    pub to: String,
    /// Output file.
    #[arg(long, value_name = "PATH")]
    pub out: PathBuf,
    /// OpenCRG data variant: krbi, kdbi, lrfi or ldfi.
    #[arg(long, value_name = "VARIANT", default_value = "krbi")]
    pub crg_format: String,
    /// Write the analysis profile (the strip profile of a surface) instead of the data.
    #[arg(long)]
    pub profile: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let to = args.to.to_ascii_lowercase();
    if to != "crg" && to != "x3p" {
        anyhow::bail!("--to {}: unknown target, expected crg or x3p", args.to);
    }
    let variant: CrgVariant = args
        .crg_format
        .parse()
        .map_err(|e| anyhow::anyhow!("--crg-format: {e}"))?;
    let loaded = args.input.load()?;
    let data = if args.profile {
        let p = loaded.analysis_profile(args.input.strip, args.input.strip_width)?;
        SurfaceData::Profile(profile_core::read::MeasuredProfile {
            profile: p,
            x0: 0.0,
            dropout_fraction: 0.0,
            longest_gap: 0.0,
            trimmed: None,
        })
    } else {
        loaded.data.clone()
    };
    let out = &args.out;
    let written = match (&data, to.as_str()) {
        (SurfaceData::Surface(s), "crg") => write_crg_surface(out, s, variant),
        (SurfaceData::Profile(m), "crg") => write_crg_profile(out, &m.profile, variant),
        (SurfaceData::Surface(s), _) => write_x3p(out, s),
        (SurfaceData::Profile(m), _) => write_x3p_profile(out, &m.profile),
    };
    written.map_err(|e| anyhow::anyhow!("{e}"))?;
    // Read it back: everything written is finite, so no dropout limit applies.
    let opts = ReadOptions {
        dropouts: DropoutPolicy {
            max_gap: f64::INFINITY,
            max_fraction: 1.0,
        },
        ..ReadOptions::default()
    };
    let back = read_path(out, &opts)
        .with_context(|| format!("{}: reading the written file back", out.display()))?;
    let (want, got): (Vec<f64>, Vec<f64>) = match (&data, &back) {
        (SurfaceData::Surface(a), SurfaceData::Surface(b)) if a.z.dim() == b.z.dim() => {
            (a.z.iter().copied().collect(), b.z.iter().copied().collect())
        }
        (SurfaceData::Profile(a), SurfaceData::Profile(b))
            if a.profile.len() == b.profile.len() =>
        {
            (a.profile.z.clone(), b.profile.z.clone())
        }
        _ => anyhow::bail!(
            "{}: the file read back does not have the shape written",
            out.display()
        ),
    };
    let dmax = want
        .iter()
        .zip(&got)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    let what = match &data {
        SurfaceData::Surface(s) => format!("surface of {} x {} samples", s.nx(), s.ny()),
        SurfaceData::Profile(m) => format!("profile of {} samples", m.profile.len()),
    };
    let target = if to == "crg" {
        format!("OpenCRG {}", variant.code())
    } else {
        "X3P".to_string()
    };
    println!(
        "wrote {}: {target}, {what} from {}; read back with largest height difference {dmax:e} m",
        out.display(),
        loaded.name
    );
    Ok(())
}
