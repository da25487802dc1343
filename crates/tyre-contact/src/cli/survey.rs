//! Long surveys read piece by piece: the streaming reader of
//! [`profile_core::read::stream`] on a thread of its own, handing out pieces of the profile
//! to the command (which analyses them in parallel with rayon), with a progress bar on
//! stderr when it is a terminal, and Ctrl-C that stops reading and keeps what is done.

use std::io::IsTerminal;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::sync::mpsc::sync_channel;

use crate::input::InputArgs;
use profile_core::read::stream::{ProfileStream, StreamReport};

use super::dynamics::{cancel_flag, install_ctrlc};

/// Text files larger than this are streamed without `--stream` (bytes).
pub const AUTO_STREAM_BYTES: u64 = 64 << 20;

/// Heights a piece handed to the command.
const PIECE: usize = 1 << 18;

/// The streaming reader for `--input`, when the file is streamed: with `--stream`, or when
/// it is a text profile larger than [`AUTO_STREAM_BYTES`]. `--stream` on a file the reader
/// cannot stream is an error.
pub fn open(input: &InputArgs, force: bool) -> anyhow::Result<Option<ProfileStream>> {
    let Some(path) = &input.input else {
        if force {
            anyhow::bail!("--stream needs --input (a text profile)");
        }
        return Ok(None);
    };
    let big = std::fs::metadata(path).is_ok_and(|m| m.len() > AUTO_STREAM_BYTES);
    if !(force || big) {
        return Ok(None);
    }
    let opts = input.read_options();
    let text = matches!(
        opts.format
            .map_or_else(|| profile_core::read::detect_format(path), Ok),
        Ok(profile_core::read::Format::Csv)
    );
    if !text {
        if force {
            anyhow::bail!(
                "{}: --stream reads text profiles (z or x,z columns) only",
                path.display()
            );
        }
        return Ok(None);
    }
    match ProfileStream::open(path, &opts).map_err(|e| anyhow::anyhow!("{e}"))? {
        Some(s) => Ok(Some(s)),
        None if force => anyhow::bail!(
            "{}: cannot be streamed (gzip or UTF-16 text, a surface, or x,z columns without --dx)",
            path.display()
        ),
        None => Ok(None),
    }
}

/// What a streamed run read.
#[derive(Debug, Clone, Copy)]
pub struct Read {
    /// The whole file's report (`None` when Ctrl-C stopped the reading).
    pub report: Option<StreamReport>,
    /// Heights handed out.
    pub samples: usize,
    /// Lowest and highest height (m).
    pub z_min: f64,
    /// Highest height (m).
    pub z_max: f64,
}

enum Msg {
    Piece(Vec<f64>),
    End(Box<profile_core::Result<StreamReport>>),
}

/// Reads the whole stream on a reader thread and hands the pieces, in order, to `sink` on
/// this thread. Ctrl-C stops the reading: `sink` has then seen a prefix of the profile and
/// [`Read::report`] is `None`.
pub fn run(
    stream: ProfileStream,
    label: &str,
    mut sink: impl FnMut(&[f64]) -> anyhow::Result<()>,
) -> anyhow::Result<Read> {
    install_ctrlc();
    let cancel = cancel_flag();
    cancel.store(false, Ordering::SeqCst);
    let bar = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(stream.total_bytes());
        bar.set_style(
            indicatif::ProgressStyle::with_template(&format!(
                "{label} {{bar:40}} {{bytes}}/{{total_bytes}} ({{eta}} left, Ctrl-C stops and keeps the rows written)"
            ))
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    } else {
        indicatif::ProgressBar::hidden()
    };
    let (tx, rx) = sync_channel::<Msg>(2);
    let progress = bar.clone();
    let reader = std::thread::spawn(move || {
        let mut stream = stream;
        loop {
            if cancel.load(Ordering::SeqCst) {
                return;
            }
            let mut piece = Vec::with_capacity(PIECE);
            match stream.read(&mut piece, PIECE) {
                Ok(0) => break,
                Ok(_) => {
                    progress.set_position(stream.bytes_read());
                    if tx.send(Msg::Piece(piece)).is_err() {
                        return;
                    }
                }
                Err(e) => {
                    let _ = tx.send(Msg::End(Box::new(Err(e))));
                    return;
                }
            }
        }
        let mut last = Vec::new();
        let end = stream.finish(&mut last);
        if !last.is_empty() {
            let _ = tx.send(Msg::Piece(last));
        }
        let _ = tx.send(Msg::End(Box::new(end)));
    });
    let mut read = Read {
        report: None,
        samples: 0,
        z_min: f64::INFINITY,
        z_max: f64::NEG_INFINITY,
    };
    let mut result = Ok(());
    for msg in rx.iter() {
        match msg {
            Msg::Piece(p) => {
                read.samples += p.len();
                for &v in &p {
                    read.z_min = read.z_min.min(v);
                    read.z_max = read.z_max.max(v);
                }
                if let Err(e) = sink(&p) {
                    result = Err(e);
                    break;
                }
            }
            Msg::End(end) => {
                match *end {
                    Ok(r) => read.report = Some(r),
                    Err(e) => result = Err(anyhow::anyhow!("{e}")),
                }
                break;
            }
        }
        if cancel.load(Ordering::SeqCst) {
            break;
        }
    }
    drop(rx);
    let _ = reader.join();
    bar.finish_and_clear();
    result.map(|()| read)
}

/// The file name for messages.
pub fn name(input: &InputArgs) -> String {
    input
        .input
        .as_deref()
        .map(Path::display)
        .map(|d| d.to_string())
        .unwrap_or_default()
}
