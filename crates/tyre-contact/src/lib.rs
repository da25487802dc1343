//! # tyre-contact
//! Facade over the layers of the workspace: it re-exports [`profile_core`], [`envelope`],
//! [`contact_mech`] and [`tyre_fd`], and holds what runs them together:
//!
//! - [`chain`]: the method from input to belt dynamics written once (a [`chain::Scenario`]
//!   in, a [`chain::ChainRun`] of typed stages out), which `rolling`, `report` and the Python
//!   binding call;
//! - [`input`]: the input flags shared by every subcommand, and the embedded default surface
//!   when no file is given;
//! - [`report`]: the figures (SVG and PNG) and `report.md` / `report.html`;
//! - [`cli`]: the subcommands of the `tyre-contact` binary, one module each, each a pure
//!   function on loaded input whose result builds the `--json` object.
//!
//! The method, equation by equation, is `docs/method.md`; the code map is
//! `docs/architecture.md`.
pub use contact_mech;
pub use envelope;
pub use profile_core;
pub use tyre_fd;

pub mod chain;
pub mod cli;
pub mod input;
pub mod report;
