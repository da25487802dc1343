//! The `--dynamics` options of `tyre-contact rolling`: the belt dynamics of eq. 23 and 24
//! ([`tyre_fd::dynamics`]) driven by the rolling command's static solution and tracks.
//!
//! `rolling` flattens [`DynamicsArgs`] into its options, turns them into the chain's
//! [`DynamicsScenario`] ([`scenario`]) and prints the result with [`finish`]; the JSON value
//! goes under `"dynamics"`. A progress bar is drawn on stderr (hidden when stderr is not a
//! terminal) and Ctrl-C stops the integration, keeping the time series computed so far
//! (`"completed": false`).

use std::path::Path;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;
use serde_json::json;
use tyre_fd::dynamics::{Axle, BeltSolver, DynamicsParams, DynamicsResult, DynamicsVariant};

use crate::chain::{DynamicsScenario, RunLength};

/// Which belt equation `--dynamics` integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VariantArg {
    /// Eq. 23: 1-D belt of unit width with the moving contact stiffness.
    #[value(name = "1d")]
    OneD,
    /// Eq. 24a/b with the moving contact stiffness, one strip per track.
    #[value(name = "2d")]
    TwoD,
    /// Eq. 24a: 2-D with the steady K_d(x) (constant matrix, factored once).
    Linear,
}

impl From<VariantArg> for DynamicsVariant {
    fn from(v: VariantArg) -> Self {
        match v {
            VariantArg::OneD => DynamicsVariant::OneD,
            VariantArg::TwoD => DynamicsVariant::TwoD,
            VariantArg::Linear => DynamicsVariant::Linear,
        }
    }
}

/// Which linear solver a belt step uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolverArg {
    /// The modal path for the linear variant, the split belt otherwise (the block
    /// factorization where the split belt's patch iteration would contract slowly).
    Auto,
    /// faer sparse Cholesky of the whole belt (every variant; the reference).
    Sparse,
    /// Twisted block factorization refactoring only the patch rows (every variant).
    Block,
    /// Cosine modes across, tridiagonal solves along (linear variant only).
    Modal,
    /// The belt split at the patch: cosine modes outside it, strips inside it (every variant).
    Split,
}

impl From<SolverArg> for BeltSolver {
    fn from(v: SolverArg) -> Self {
        match v {
            SolverArg::Auto => BeltSolver::Auto,
            SolverArg::Sparse => BeltSolver::Sparse,
            SolverArg::Block => BeltSolver::Block,
            SolverArg::Modal => BeltSolver::Modal,
            SolverArg::Split => BeltSolver::Split,
        }
    }
}

/// Where the axle stands during the belt dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum AxleArg {
    /// The axle settles under the wheel load: a uniform approach, found by iterating whole
    /// passes, makes the mean contact force the load.
    Settled,
    /// The axle held at the static approach (the first reading: under the moving stiffness
    /// the mean contact force falls short of the load).
    Held,
}

impl From<AxleArg> for Axle {
    fn from(v: AxleArg) -> Self {
        match v {
            AxleArg::Settled => Axle::Settled,
            AxleArg::Held => Axle::Held,
        }
    }
}

/// Belt-dynamics options flattened into `tyre-contact rolling`.
#[derive(Debug, Clone, clap::Args)]
pub struct DynamicsArgs {
    /// Integrate the belt dynamics under the moving contact forces: 1d (eq. 23), 2d
    /// (eq. 24 with the moving stiffness) or linear (eq. 24a with K_d). Absent: no dynamics.
    #[arg(long, value_enum)]
    pub dynamics: Option<VariantArg>,
    /// Belt displacement probe, metres from the patch centre (+x = leading edge); repeatable.
    #[arg(long = "probe", value_name = "X", allow_hyphen_values = true)]
    pub probe: Vec<f64>,
    /// Snapshot of w(x, y) at time T (s); repeatable.
    #[arg(long = "snapshot", value_name = "T")]
    pub snapshot: Vec<f64>,
    /// Belt grid and road spacing of the dynamics (m). A finer road is coarsened to it by the
    /// maximum over each bin, which keeps the peak tips (default 1 mm, the belt grid of the
    /// `belt_dynamics` bench; the force pass keeps the road's own spacing)
    #[arg(
        long = "dynamics-dx",
        value_name = "DX",
        default_value_t = 1e-3,
        allow_hyphen_values = true
    )]
    pub dynamics_dx: f64,
    /// Time step of the dynamics (s). Default: one road sample per step, dx / c_r; a smaller
    /// step (the road resampled) resolves the contact resonance (2-3 kHz) better.
    #[arg(long = "dynamics-dt", value_name = "DT", allow_hyphen_values = true)]
    pub dynamics_dt: Option<f64>,
    /// Linear solver of a step: auto (modal for linear, else the split belt, or block where the
    /// split belt would contract slowly), sparse, block, modal or split.
    #[arg(long = "dynamics-solver", value_enum, default_value_t = SolverArg::Auto)]
    pub dynamics_solver: SolverArg,
    /// Axle of the dynamics: settled (a uniform approach carries the wheel load, the mean
    /// contact force over a pass is the load) or held (at the static approach).
    #[arg(long = "dynamics-axle", value_enum, default_value_t = AxleArg::Settled)]
    pub dynamics_axle: AxleArg,
}

/// The process-wide cancel flag, set by Ctrl-C once [`install_ctrlc`] has run.
pub fn cancel_flag() -> &'static AtomicBool {
    static FLAG: AtomicBool = AtomicBool::new(false);
    &FLAG
}

/// Installs the Ctrl-C handler that sets [`cancel_flag`] (once per process; if another
/// handler is already installed, Ctrl-C keeps its default meaning).
pub fn install_ctrlc() {
    static INSTALLED: OnceLock<bool> = OnceLock::new();
    INSTALLED
        .get_or_init(|| ctrlc::set_handler(|| cancel_flag().store(true, Ordering::SeqCst)).is_ok());
}

/// The belt dynamics of the chain for the `--dynamics` options, run as long as the force pass
/// (`run`), within the budget `max_steps`; `None` without `--dynamics`.
pub fn scenario(
    args: &DynamicsArgs,
    run: RunLength,
    max_steps: u64,
) -> anyhow::Result<Option<DynamicsScenario>> {
    let Some(variant) = args.dynamics else {
        return Ok(None);
    };
    let dx = args.dynamics_dx;
    super::positive_flag(dx, || {
        format!("--dynamics-dx {dx}: must be a positive length in metres")
    })?;
    if let Some(t) = args
        .snapshot
        .iter()
        .find(|t| !(t.is_finite() && **t >= 0.0))
    {
        anyhow::bail!("--snapshot {t}: must be a non-negative time in seconds");
    }
    if let Some(x) = args.probe.iter().find(|x| !x.is_finite()) {
        anyhow::bail!("--probe {x}: must be a finite position in metres");
    }
    if let Some(dt) = args.dynamics_dt {
        super::positive_flag(dt, || {
            format!("--dynamics-dt {dt}: must be a positive time in seconds")
        })?;
    }
    Ok(Some(DynamicsScenario {
        variant: variant.into(),
        params: DynamicsParams {
            time_step: args.dynamics_dt,
            solver: args.dynamics_solver.into(),
            max_steps,
            axle: args.dynamics_axle.into(),
            ..DynamicsParams::default()
        },
        dx,
        run,
        probes: args.probe.clone(),
        snapshots: args.snapshot.clone(),
    }))
}

/// The JSON object for `"dynamics"` of a run under the wheel load `load` (N) (see
/// [`to_json`]); prints a one-line summary on stderr and, with `out_dir`, writes
/// `dynamics.csv` (t, force, probes) there.
pub fn finish(
    result: &DynamicsResult,
    load: f64,
    out_dir: Option<&Path>,
) -> anyhow::Result<serde_json::Value> {
    let (mean, rms) = result.mean_rms();
    eprintln!(
        "belt dynamics ({}): {} steps of {:.3e} s{}, force mean {:.1} N ({:.5} x load), RMS {:.1} N, axle {} (approach {:.4} mm, {} runs)",
        variant_name(result.variant),
        result.steps,
        result.dt,
        if result.completed {
            ""
        } else {
            " (stopped by Ctrl-C)"
        },
        mean,
        mean / load,
        rms,
        serde_json::to_value(result.axle)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default(),
        result.approach * 1e3,
        result.settle_rounds,
    );
    if let Some(dir) = out_dir {
        write_csv(dir, result)?;
    }
    Ok(to_json(result, load))
}

fn variant_name(v: DynamicsVariant) -> &'static str {
    match v {
        DynamicsVariant::OneD => "1d",
        DynamicsVariant::TwoD => "2d",
        DynamicsVariant::Linear => "linear",
    }
}

/// The JSON object of a belt-dynamics run under the wheel load `load` (N).
pub fn to_json(r: &DynamicsResult, load: f64) -> serde_json::Value {
    let (mean, rms) = r.mean_rms();
    let variant = variant_name(r.variant);
    json!({
        "variant": variant,
        "dt": r.dt,
        "force": r.force,
        "displacement_probe": r.probe_x.iter().zip(&r.displacement_probe)
            .map(|(x, w)| json!({"x": x, "w": w})).collect::<Vec<_>>(),
        "third_octave": super::rolling::bands_json(&r.third_octave),
        "snapshots": r.snapshots.iter()
            .map(|s| json!({"time": s.time, "w": s.w})).collect::<Vec<_>>(),
        "x": r.x,
        "y": r.y,
        "mean": mean,
        "rms": rms,
        "static_force": r.static_force,
        "load": load,
        "mean_over_load": mean / load,
        "steps": r.steps,
        "completed": r.completed,
        "solver": r.solver,
        "factorizations": r.factorizations,
        "axle": r.axle,
        "approach": r.approach,
        "settle_rounds": r.settle_rounds,
        "settle_converged": r.settle_converged,
    })
}

fn write_csv(dir: &Path, r: &DynamicsResult) -> anyhow::Result<()> {
    use std::fmt::Write as _;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut text = String::from("t_s,force_n");
    for x in &r.probe_x {
        let _ = write!(text, ",w_at_{x:.4}_m");
    }
    text.push('\n');
    for (k, f) in r.force.iter().enumerate() {
        let _ = write!(text, "{:.9e},{:.9e}", (k + 1) as f64 * r.dt, f);
        for p in &r.displacement_probe {
            let _ = write!(text, ",{:.9e}", p[k]);
        }
        text.push('\n');
    }
    let path = dir.join("dynamics.csv");
    std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
