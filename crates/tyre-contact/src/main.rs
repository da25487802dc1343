//! The `tyre-contact` command: contact forces between a rolling tyre and a measured road.
//!
//! Each subcommand lives in its own module under `cli/`. Errors are printed as one line on
//! stderr and the process exits with status 2.

use std::process::ExitCode;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use tyre_contact::cli;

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
    /// What was read from a file: format, encoding, units and their sources, sizes, dropouts.
    Info(cli::info::Args),
    /// Write the input as ASAM OpenCRG or ISO 5436-2 X3P.
    Export(cli::export::Args),
    /// Exact elastic contact of the tread on a surface (FFT boundary elements).
    Exact(cli::exact::Args),
}

/// True when a panic payload is `println!`'s failure on a closed stdout (`... | head`).
fn is_broken_pipe(payload: &(dyn std::any::Any + Send)) -> bool {
    let text = payload
        .downcast_ref::<String>()
        .map(String::as_str)
        .or_else(|| payload.downcast_ref::<&str>().copied())
        .unwrap_or("");
    text.contains("Broken pipe")
}

fn main() -> ExitCode {
    // A reader that closes the pipe early (`tyre-contact envelope | head`) is not an error:
    // stop quietly instead of printing a panic.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if !is_broken_pipe(info.payload()) {
            default_hook(info);
        }
    }));
    match std::panic::catch_unwind(run) {
        Ok(code) => code,
        Err(payload) if is_broken_pipe(payload.as_ref()) => ExitCode::SUCCESS,
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

fn run() -> ExitCode {
    // A negative number is a value, never a flag (`--dx -1` reaches the parameter check).
    let matches = Cli::command()
        .mut_subcommands(|c| c.allow_negative_numbers(true))
        .get_matches();
    let cli = match Cli::from_arg_matches(&matches) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let result = match cli.command {
        Command::Envelope(a) => cli::envelope::run(a),
        Command::Pressure(a) => cli::pressure::run(a),
        Command::Rolling(a) => cli::rolling::run(a),
        Command::Texture(a) => cli::texture::run(a),
        Command::Report(a) => cli::report::run(a),
        Command::Info(a) => cli::info::run(a),
        Command::Export(a) => cli::export::run(a),
        Command::Exact(a) => cli::exact::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its chain of causes on one line, joined by ": ", each cause left out when the
/// message so far already says it (a typed error's message names its source, as
/// `"{path}: cannot read: {source}"` does, and the source is its cause as well).
fn one_line(e: &anyhow::Error) -> String {
    let mut line = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !line.contains(&cause) {
            line.push_str(": ");
            line.push_str(&cause);
        }
    }
    line.replace('\n', " ")
}
