//! Subcommands of the `tyre-contact` binary, one module each.

pub mod dynamics;
pub mod envelope;
pub mod export;
pub mod info;
pub mod pressure;
pub mod report;
pub mod rolling;
pub mod survey;
pub mod texture;

/// `--road-law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RoadLawArg {
    /// The computed table of the levels.
    Table,
    /// The fits of eq. 15 and eq. 13.
    Fit,
}

impl From<RoadLawArg> for tyre_fd::road_law::RoadLawKind {
    fn from(v: RoadLawArg) -> Self {
        match v {
            RoadLawArg::Table => Self::Table,
            RoadLawArg::Fit => Self::Fit,
        }
    }
}
