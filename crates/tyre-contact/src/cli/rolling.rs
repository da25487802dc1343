//! `tyre-contact rolling`: the static contact patch and the time-varying contact forces of
//! a rolling tyre (paper section 6, eq. 16-22 and 24b; library: `tyre_fd::rolling`).
//!
//! The command builds a [`Scenario`] ([`scenario`]) and runs the one chain
//! ([`crate::chain::run`]) that `tyre-contact report` runs too. The road's contact law comes
//! from the input itself: the pressure-displacement curve of the road profile of the strip
//! variant (`--strip` of the centre strip of a surface, or the profile), its secant stiffness at the operating pressure 2e5 Pa as `K_s0` (unless
//! `--static-contact-stiffness` is given), and the static envelope and dynamic stiffness from
//! the road law `--road-law`: the law the force pass implies on its own tracks (`consistent`,
//! default: `K_s0` is then that law's secant at 2e5 Pa, and the whole-pass mean contact force
//! is the wheel load), the computed table or the eq. 15 / eq. 13 fits
//! (`docs/method.md`, section 9; `tyre_fd::rolling::prepare`).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use super::RoadLawArg;
use crate::chain::{self, ChainRun, Hooks, RunLength, Scenario, Skip, Stage};
use crate::input::{InputArgs, LoadedInput};
use anyhow::Context;
use contact_mech::{DEFAULT_OPERATING_PRESSURE, TyreParams};
use serde_json::json;
use tyre_fd::road_law::RoadLawKind;
use tyre_fd::rolling::{RollingParams, RollingResult};
use tyre_fd::static_patch::{LoadCase, PatchModel};

/// Options of `tyre-contact rolling`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Tyre parameter file, TOML (`.toml`) or JSON (`.json`); fields not named keep the
    /// paper's defaults (contact_mech::TyreParams).
    #[arg(long, value_name = "FILE")]
    pub tyre: Option<PathBuf>,
    /// Wheel load F (N); the approach is found so that b * integral(p dx) = F.
    /// Default 2500 N (the paper's).
    #[arg(long, value_name = "F", conflicts_with = "approach")]
    pub load: Option<f64>,
    /// Approach delta (m) of the undeformed tyre into the road, instead of a load.
    #[arg(long, value_name = "DELTA")]
    pub approach: Option<f64>,
    /// Rolling speed in km/h (50 km/h = 13.89 m/s; the paper gives no speed). Must stay below the
    /// belt wave speed sqrt(N/M) (197 km/h with the defaults).
    #[arg(long, value_name = "KM/H", default_value_t = 50.0)]
    pub speed: f64,
    /// Number of tracks across the tyre: for a surface, the central Q of its floor(b/D)
    /// adjacent strip profiles; for a single profile, Q copies with seeded random shifts.
    /// Default floor(b/D) (14 for b = 0.14 m, D = 0.01 m).
    #[arg(long, value_name = "Q")]
    pub tracks: Option<usize>,
    /// Seed of the random track shifts (single-profile input).
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    pub track_seed: u64,
    /// Simulated time (s); default one pass over the profile (length / speed).
    #[arg(long, value_name = "T")]
    pub duration: Option<f64>,
    /// The paper's fixed patch |x| <= Ls/2 instead of the contact patch found from the
    /// pressure (the load case then sets Ls).
    #[arg(long)]
    pub fixed_patch: bool,
    /// Static contact stiffness K_s0 (N/m^3) instead of the road curve's secant stiffness at
    /// 2e5 Pa.
    #[arg(long, value_name = "K")]
    pub static_contact_stiffness: Option<f64>,
    /// Coarsest road spacing of the force pass (m): a finer road is coarsened to it by the
    /// maximum over bins, which keeps the peak tips (the report's default is 2.5e-4). Default:
    /// the road's own spacing.
    #[arg(long = "force-dx", value_name = "DX")]
    pub force_dx: Option<f64>,
    /// Static grid spacing (m) of the belt solution.
    #[arg(long, value_name = "H", default_value_t = 2.5e-4)]
    pub grid_spacing: f64,
    /// Print one JSON object instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// Folder for CSV files: static.csv (x, w, pressure, static envelope, K_s, K_d),
    /// forces.csv (t, total, long wave, contacts, stiffness, per track), third_octave.csv.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The road law of the rolling model: `consistent` (default: the law the force pass of
    /// eq. 22 implies on its own tracks, p_c(w) = (E* Q/b) mean_q g_q(w), so that the mean
    /// contact force over a whole pass is the wheel load; K_s0 its secant at 2e5 Pa),
    /// `table` (the road curve's computed levels: static envelope by interpolation, K_d the
    /// tangent stiffness K_n; the paper's construction, a few times the load) or `fit`
    /// (eq. 15 and eq. 13 fits, the first reading).
    #[arg(long = "road-law", value_enum, default_value_t = RoadLawArg::Consistent)]
    pub road_law: RoadLawArg,
    /// Budget of time steps times tracks of the run (and of the belt dynamics); a longer
    /// run is refused before it starts, saying what it would need.
    #[arg(long, value_name = "N", default_value_t = tyre_fd::limits::DEFAULT_MAX_STEPS)]
    pub max_steps: u64,
    /// Belt dynamics.
    #[command(flatten)]
    pub dynamics: super::dynamics::DynamicsArgs,
}

/// The tyre of `--tyre`, or the paper's defaults.
pub fn read_tyre(path: Option<&Path>) -> anyhow::Result<TyreParams> {
    let Some(path) = path else {
        return Ok(TyreParams::default());
    };
    let text = fs::read_to_string(path)
        .with_context(|| format!("reading tyre file {}", path.display()))?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    let tyre = if is_json {
        TyreParams::from_json_str(&text)
    } else {
        TyreParams::from_toml_str(&text)
    };
    tyre.with_context(|| format!("tyre file {}", path.display()))
}

/// A computed run: what the summary and the `--json` object are made of.
pub struct Rolled {
    /// The parameters of the run.
    pub params: RollingParams,
    /// The static patch and the forces.
    pub result: RollingResult,
    law_info: LawInfo,
    /// The belt dynamics' JSON (`--dynamics`).
    pub dynamics: Option<serde_json::Value>,
    /// What the tracks are.
    pub track_kind: String,
    /// Where `K_s0` comes from.
    pub k_s0_source: String,
}

impl Rolled {
    /// The `--json` object: the one the command prints.
    pub fn json(&self) -> serde_json::Value {
        let mut j = self.json_head();
        let f = &self.result.forces;
        let rest = j["forces"].take();
        j["forces"] = serde_json::to_value(SeriesJson::of(f, rest)).unwrap_or_default();
        j
    }

    /// [`Rolled::json`] without the force series (`forces.total`, `long_wave`, `contacts`,
    /// `stiffness`, `per_track`), which [`write_json`] streams from the result.
    fn json_head(&self) -> serde_json::Value {
        let mut j = to_json(&self.params, &self.result, &self.law_info);
        if let Some(d) = &self.dynamics {
            j["dynamics"] = d.clone();
        }
        j
    }
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let tyre = read_tyre(args.tyre.as_deref())?;
    check_speed_arg(&args)?;
    super::dynamics::scenario(&args.dynamics, RunLength::WholePass, args.max_steps)?;
    let input = args.input.load()?;
    let rolled = compute(&args, tyre, &input, true)?;
    let Rolled {
        params,
        result,
        law_info,
        dynamics: _,
        track_kind,
        k_s0_source,
    } = &rolled;
    if let Some(dir) = &args.out {
        write_csv(dir, result)?;
    }
    if args.json {
        write_json(rolled.json_head(), &result.forces)?;
    } else {
        print!(
            "{}",
            summary(
                &input.name,
                &input.describe(),
                params,
                result,
                track_kind,
                k_s0_source,
                law_info
            )
        );
        if let Some(dir) = &args.out {
            println!(
                "wrote {}/static.csv, forces.csv, third_octave.csv",
                dir.display()
            );
        }
    }
    Ok(())
}

fn check_speed_arg(args: &Args) -> anyhow::Result<()> {
    super::positive_flag(args.speed, || {
        format!("--speed {} km/h: must be positive and finite", args.speed)
    })?;
    Ok(())
}

/// The chain's scenario of the options of `args` (its `input.input` and `tyre` are not
/// read) with `tyre`.
pub fn scenario(args: &Args, tyre: TyreParams) -> anyhow::Result<Scenario> {
    check_speed_arg(args)?;
    let load = match (args.load, args.approach) {
        (_, Some(d)) => LoadCase::Approach(d),
        (Some(f), None) => LoadCase::Load(f),
        (None, None) => LoadCase::Load(chain::paper::LOAD),
    };
    let run = match args.duration {
        Some(t) => RunLength::Seconds(t),
        None => RunLength::WholePass,
    };
    let tyre = TyreParams {
        strip_width: args.input.strip_width,
        ..tyre
    };
    Ok(Scenario {
        strip: args.input.strip,
        load,
        speed: args.speed / 3.6,
        operating_pressure: DEFAULT_OPERATING_PRESSURE,
        static_contact_stiffness: args.static_contact_stiffness,
        road_law: args.road_law.into(),
        patch: if args.fixed_patch {
            PatchModel::Fixed
        } else {
            PatchModel::Contact
        },
        grid_spacing: args.grid_spacing,
        force_dx: args.force_dx,
        tracks: args.tracks,
        track_seed: args.track_seed,
        run,
        max_steps: args.max_steps,
        dynamics: super::dynamics::scenario(&args.dynamics, run, args.max_steps)?,
        tyre,
        ..Scenario::default()
    })
}

/// The run of the command on loaded input with the options of `args` (its `input.input`
/// and `tyre` are not read; `out` is where the dynamics writes its CSV) and `tyre`;
/// `progress` shows a bar on stderr for a long run.
pub fn compute(
    args: &Args,
    tyre: TyreParams,
    input: &LoadedInput,
    progress: bool,
) -> anyhow::Result<Rolled> {
    let scenario = scenario(args, tyre)?;
    if scenario.dynamics.is_some() {
        super::dynamics::install_ctrlc();
        super::dynamics::cancel_flag().store(false, std::sync::atomic::Ordering::SeqCst);
    }
    let run = chain::run(
        input,
        &scenario,
        Hooks {
            progress,
            cancel: Some(super::dynamics::cancel_flag()),
        },
    )?;
    let k_s0_source = run.k_s0_source(&scenario);
    let track_kind = run.track_kind.to_string();
    let ChainRun {
        road,
        secant,
        prepared,
        force,
        dynamics,
        ..
    } = run;
    // What the command prints needs every stage up to the force pass (and the dynamics when
    // asked for): the first that did not complete is the error.
    road.curve.require()?;
    if scenario.static_contact_stiffness.is_none() {
        secant.require()?;
    }
    let prepared = prepared.require()?;
    let force = force.require()?;
    let dynamics = match dynamics {
        Stage::Skipped(Skip::NotAsked) => None,
        d => {
            let d = d.require()?;
            Some(super::dynamics::finish(
                &d.result,
                d.statics.load,
                args.out.as_deref(),
            )?)
        }
    };
    Ok(Rolled {
        law_info: LawInfo {
            kind: prepared.kind,
            force_factor: force.force_factor,
            rounds: prepared.rounds,
            converged: prepared.converged,
        },
        params: force.params,
        result: force.result,
        dynamics,
        track_kind,
        k_s0_source,
    })
}

/// The road law of a run and what it implies for the mean force.
struct LawInfo {
    kind: RoadLawKind,
    /// Whole-pass mean of the total short-wave force over the static load, from the law
    /// (`full_pass_mean_force`), without time stepping.
    force_factor: f64,
    /// Static solves of the consistent loop.
    rounds: usize,
    /// Whether the consistent loop settled on the split level.
    converged: bool,
}

/// The JSON of a one-third-octave force spectrum (the force pass's and the belt's): centre
/// and edges in Hz, level in dB re 1 N.
pub(crate) fn bands_json(bands: &[profile_core::spectrum::Band]) -> serde_json::Value {
    bands
        .iter()
        .map(|b| {
            json!({
                "centre_hz": b.centre,
                "lower_hz": b.lower,
                "upper_hz": b.upper,
                "level_db": b.level_db,
            })
        })
        .collect()
}

/// The force series of the JSON, serialised from the result's own vectors: a run of many
/// steps is written as it is serialised, not copied into a JSON tree and a string first.
#[derive(serde::Serialize)]
struct SeriesJson<'a> {
    total: &'a [f64],
    long_wave: &'a [f64],
    contacts: &'a [u32],
    stiffness: &'a [f64],
    per_track: &'a [Vec<f64>],
    #[serde(flatten)]
    rest: serde_json::Value,
}

impl<'a> SeriesJson<'a> {
    /// The series of `f` beside the other fields of `forces` (`rest`).
    fn of(f: &'a tyre_fd::rolling::ForceSeries, rest: serde_json::Value) -> Self {
        Self {
            total: &f.total,
            long_wave: &f.long_wave,
            contacts: &f.contacts,
            stiffness: &f.stiffness,
            per_track: &f.per_track,
            rest,
        }
    }
}

/// The JSON of a run: `j` (from [`to_json`], without the series) with the force series of `f`
/// in `forces`.
#[derive(serde::Serialize)]
struct RunJson<'a> {
    forces: SeriesJson<'a>,
    #[serde(flatten)]
    rest: serde_json::Value,
}

/// Writes `j` (from [`to_json`]) with the force series of `f` in `forces`, straight to stdout.
fn write_json(mut j: serde_json::Value, f: &tyre_fd::rolling::ForceSeries) -> anyhow::Result<()> {
    use std::io::Write;
    let rest = j
        .as_object_mut()
        .and_then(|o| o.remove("forces"))
        .unwrap_or_default();
    let run = RunJson {
        forces: SeriesJson::of(f, rest),
        rest: j,
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    serde_json::to_writer(&mut out, &run)?;
    writeln!(out)?;
    out.flush()?;
    Ok(())
}

fn to_json(params: &RollingParams, r: &RollingResult, law: &LawInfo) -> serde_json::Value {
    let s = &r.statics;
    let t = &params.statics.tyre;
    let f = &r.forces;
    json!({
        "static": {
            "x": s.x,
            "w": s.w,
            "pressure": s.pressure,
            "static_envelope": s.static_envelope,
            "k_static": s.k_static,
            "k_dynamic": s.k_dynamic,
            "load": s.load,
            "contact_length": s.contact_length,
            "approach": s.approach,
            "peak_pressure": s.peak_pressure,
            "mean_pressure": s.mean_pressure,
            "edges": [s.edges.0, s.edges.1],
            "iterations": s.iterations,
            "force_factor": law.force_factor,
            "road_law_rounds": law.rounds,
            "road_law_converged": law.converged,
            "patch": match params.statics.patch { PatchModel::Contact => "contact", PatchModel::Fixed => "fixed" },
            "params": {
                "tension": t.tension,
                "effective_tension": s.effective_tension,
                "mass_per_area": t.mass_per_area,
                "speed": params.statics.speed,
                "wave_speed": t.wave_speed(),
                "sidewall_stiffness": t.sidewall_stiffness,
                "tread_stiffness": t.tread_stiffness(),
                "static_contact_stiffness": params.statics.static_contact_stiffness,
                "contact_stiffness_series": s.contact_stiffness,
                "radius": t.radius,
                "width": t.width,
                "tyre_stiffness": t.tyre_stiffness,
                "e_star": t.e_star(),
            },
        },
        "forces": {
            "dt": f.dt,
            "mean": f.mean,
            "mean_over_load": f.mean / s.load,
            "rms": f.rms,
            "long_wave_rms": f.long_wave_mean_rms.1,
            "k_d0": r.k_d0,
            "road_law": law.kind.to_string(),
            "k_l": r.k_l,
            "shifts": r.shifts,
            "levels": r.levels,
            "third_octave": bands_json(&f.third_octave),
            "third_octave_reference": "1 N",
        },
    })
}

fn summary(
    name: &str,
    describe: &str,
    params: &RollingParams,
    r: &RollingResult,
    track_kind: &str,
    k_s0_source: &str,
    law: &LawInfo,
) -> String {
    let road_law = law.kind;
    let s = &r.statics;
    let t = &params.statics.tyre;
    let f = &r.forces;
    let mut o = String::new();
    let _ = writeln!(o, "input: {name}: {describe}");
    let _ = writeln!(
        o,
        "tyre: b = {} m, a = {} m, N = {:.3e} N/m, M = {} kg/m^2 (c = {:.1} m/s), K_w = {:.3e} N/m^3; speed {:.1} km/h ({:.2} m/s)",
        t.width,
        t.radius,
        t.tension,
        t.mass_per_area,
        t.wave_speed(),
        t.sidewall_stiffness,
        params.statics.speed * 3.6,
        params.statics.speed
    );
    let _ = writeln!(
        o,
        "road: K_s0 = {:.3e} N/m^3 ({k_s0_source}), tread K_tr = {:.3e}, in series K_t = {:.3e} N/m^3; K_d0 = {:.3e} N/m^3 ({:.2} K_s0, road law: {road_law})",
        params.statics.static_contact_stiffness,
        t.tread_stiffness(),
        s.contact_stiffness,
        r.k_d0,
        r.k_d0 / params.statics.static_contact_stiffness,
    );
    let _ = writeln!(
        o,
        "static ({} patch): load {:.1} N, approach {:.3} mm, contact length {:.1} mm, peak pressure {:.3e} Pa, mean pressure {:.3e} Pa",
        match params.statics.patch {
            PatchModel::Contact => "contact",
            PatchModel::Fixed => "fixed",
        },
        s.load,
        s.approach * 1e3,
        s.contact_length * 1e3,
        s.peak_pressure,
        s.mean_pressure
    );
    let mean_contacts =
        f.contacts.iter().map(|&c| f64::from(c)).sum::<f64>() / f.contacts.len().max(1) as f64;
    let _ = writeln!(o, "tracks: {track_kind}");
    let _ = writeln!(
        o,
        "road law {road_law}: whole-pass mean force / load {:.4}{}",
        law.force_factor,
        if road_law == RoadLawKind::Consistent {
            format!(
                " ({} static solves{})",
                law.rounds,
                if law.converged {
                    ""
                } else {
                    "; the split level did not settle"
                }
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        o,
        "forces: {:.4} s in {} steps of {:.3e} s: short-wave mean {:.1} N ({:.2} x load), RMS {:.1} N; mean contacts {:.1}; long-wave F_L RMS {:.1} N (K_L = {:.3e} N/m)",
        f.dt * f.total.len() as f64,
        f.total.len(),
        f.dt,
        f.mean,
        f.mean / s.load,
        f.rms,
        mean_contacts,
        f.long_wave_mean_rms.1,
        r.k_l
    );
    match f.dominant_band() {
        Some(b) => {
            let _ = writeln!(
                o,
                "dominant band: {:.0} Hz, {:.1} dB re 1 N",
                b.centre, b.level_db
            );
        }
        None => {
            let _ = writeln!(o, "dominant band: none (record too short for a band)");
        }
    }
    o
}

fn write_csv(dir: &Path, r: &RollingResult) -> anyhow::Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let s = &r.statics;
    let mut t =
        String::from("x_m,w_m,pressure_pa,static_envelope_m,k_static_n_m3,k_dynamic_n_m3\n");
    for i in 0..s.x.len() {
        let _ = writeln!(
            t,
            "{},{},{},{},{},{}",
            s.x[i], s.w[i], s.pressure[i], s.static_envelope[i], s.k_static[i], s.k_dynamic[i]
        );
    }
    let p = dir.join("static.csv");
    fs::write(&p, t).with_context(|| format!("writing {}", p.display()))?;

    let f = &r.forces;
    let mut t = String::from("t_s,total_n,long_wave_n,contacts,stiffness_n_m");
    for q in 0..f.per_track.len() {
        let _ = write!(t, ",track_{q}_n");
    }
    t.push('\n');
    for k in 0..f.total.len() {
        let _ = write!(
            t,
            "{},{},{},{},{}",
            k as f64 * f.dt,
            f.total[k],
            f.long_wave[k],
            f.contacts[k],
            f.stiffness[k]
        );
        for tr in &f.per_track {
            let _ = write!(t, ",{}", tr[k]);
        }
        t.push('\n');
    }
    let p = dir.join("forces.csv");
    fs::write(&p, t).with_context(|| format!("writing {}", p.display()))?;

    let mut t = String::from("centre_hz,lower_hz,upper_hz,level_db_re_1n\n");
    for b in &f.third_octave {
        let _ = writeln!(t, "{},{},{},{}", b.centre, b.lower, b.upper, b.level_db);
    }
    let p = dir.join("third_octave.csv");
    fs::write(&p, t).with_context(|| format!("writing {}", p.display()))?;
    Ok(())
}
