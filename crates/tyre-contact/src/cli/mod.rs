//! Subcommands of the `tyre-contact` binary, one module each.

pub mod dynamics;
pub mod envelope;
pub mod exact;
pub mod export;
pub mod info;
pub mod pressure;
pub mod report;
pub mod rolling;
pub mod survey;
pub mod texture;

/// `value` when it is finite and positive, else an error with `message`: the one check of a
/// positive option, each caller keeping its own wording (flag, unit, what it is).
pub(crate) fn positive_flag(value: f64, message: impl FnOnce() -> String) -> anyhow::Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(anyhow::Error::msg(message()))
    }
}

/// `--road-law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RoadLawArg {
    /// The law the force pass implies on its own tracks (the whole-pass mean contact force
    /// is the wheel load).
    Consistent,
    /// The computed table of the levels (the paper's construction).
    Table,
    /// The fits of eq. 15 and eq. 13.
    Fit,
}

impl From<RoadLawArg> for tyre_fd::road_law::RoadLawKind {
    fn from(v: RoadLawArg) -> Self {
        match v {
            RoadLawArg::Consistent => Self::Consistent,
            RoadLawArg::Table => Self::Table,
            RoadLawArg::Fit => Self::Fit,
        }
    }
}
