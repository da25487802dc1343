//! The `tyre-contact` command: contact forces between a rolling tyre and a measured road.
//!
//! Each subcommand lives in its own module under `cli/`. Errors are printed as one line on
//! stderr and the process exits with status 2.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Tyre-road contact forces from measured road texture (Pinnington's particle-envelope method).
#[derive(Debug, Parser)]
#[command(name = "tyre-contact", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Peak-envelope decomposition of a profile: one row a level.
    Envelope(cli::envelope::Args),
    /// Stiffness and pressure against displacement, the operating point and the fits.
    Pressure(cli::pressure::Args),
    /// Static contact patch and the time-varying contact forces of a rolling tyre.
    Rolling(cli::rolling::Args),
    /// ISO 13473-1 mean profile depth and the texture spectrum.
    Texture(cli::texture::Args),
    /// The whole chain: figures and a report into a folder.
    Report(cli::report::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Envelope(a) => cli::envelope::run(a),
        Command::Pressure(a) => cli::pressure::run(a),
        Command::Rolling(a) => cli::rolling::run(a),
        Command::Texture(a) => cli::texture::run(a),
        Command::Report(a) => cli::report::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the chain of causes joined by ": ".
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
