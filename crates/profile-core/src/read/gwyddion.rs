//! Gwyddion's ASCII data matrix export (`.txt`).
//!
//! Gwyddion writes, when its informational header is on, four comment lines and then the
//! matrix:
//!
//! ```text
//! # Channel: Topography
//! # Width: 2.000 mm
//! # Height: 1.000 mm
//! # Value units: m
//! 1.2e-05    1.3e-05    ...
//! ```
//!
//! The labels are translated when Gwyddion runs in another language (`Breite:`, `Höhe:`,
//! `Einheiten:` in German; French, Czech, Spanish, Italian, Portuguese and Russian labels are
//! known too). Rows are lines (tab separated in the file; a decimal comma when the export was made with a
//! comma locale); row `j` is `y = j dy`, column `i` is `x = i dx`, with `dx = Width / columns`
//! and `dy = Height / rows` (Gwyddion's width is the full extent of the pixels). `Width` and
//! `Height` carry their length unit; `Value units` is the unit of the heights and must be a
//! length. An export of several channels concatenated is read up to its second `Channel`
//! line (the first channel), and the report says so.
//!
//! Missing values (NaN) are filled along rows under [`ReadOptions::dropouts`].

use std::path::Path;

use ndarray::Array2;

use super::ReadOptions;
use super::decode::read_decoded;
use super::report::ReadReport;
use super::table::parse_table;
use super::units::{parse_length, parse_length_unit};
use crate::clean::fill_dropouts;
use crate::{ProfileError, Result, Surface};

const CHANNEL: &[&str] = &[
    "Channel:",
    "Kanal:",
    "Kanál:",
    "Canal:",
    "Canal :",
    "Canale:",
    "Канал:",
];
const WIDTH: &[&str] = &[
    "Width:",
    "Breite:",
    "Šířka:",
    "Anchura:",
    "Largeur :",
    "Larghezza:",
    "Largura:",
    "Ширина:",
];
const HEIGHT: &[&str] = &[
    "Height:",
    "Höhe:",
    "Výška:",
    "Altura:",
    "Hauteur :",
    "Altezza:",
    "Высота:",
];
const UNITS: &[&str] = &[
    "Value units:",
    "Einheiten:",
    "Jednotky hodnot:",
    "Unités :",
    "unità valore:",
    "Unidades de valor:",
    "Единицы измерения:",
];

/// The value of a `# Label value` line when the label is one of `labels`.
fn field<'a>(line: &'a str, labels: &[&str]) -> Option<&'a str> {
    let rest = line.trim_start_matches('\u{feff}').strip_prefix("# ")?;
    labels
        .iter()
        .find_map(|l| rest.strip_prefix(l))
        .map(str::trim)
}

/// True when the text starts with Gwyddion's `Channel` and `Width` header lines.
pub fn looks_like(text: &str) -> bool {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let first = lines.next().unwrap_or("");
    let second = lines.next().unwrap_or("");
    field(first, CHANNEL).is_some() && field(second, WIDTH).is_some()
}

/// Reads a Gwyddion ASCII export into a surface (module doc), filling `rep`.
pub fn read_gwyddion(path: &Path, opts: &ReadOptions, rep: &mut ReadReport) -> Result<Surface> {
    let d = read_decoded(path)?;
    rep.encoding = Some(d.encoding);
    rep.gzip = d.gzip;
    let perr = |line: usize, message: String| ProfileError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let (mut width, mut height, mut zunit) = (None, None, None);
    let mut end = d.text.len();
    let mut channels = 0;
    let mut offset = 0;
    for (i, l) in d.text.split_inclusive('\n').enumerate() {
        let line = l.trim_end_matches(['\r', '\n']);
        if let Some(c) = field(line, CHANNEL) {
            channels += 1;
            if channels == 1 {
                rep.columns.push(format!("channel {c:?}: z"));
            } else if channels == 2 {
                end = offset;
            }
        } else if channels == 1 {
            if let Some(w) = field(line, WIDTH) {
                width = Some((i + 1, w.to_string()));
            } else if let Some(h) = field(line, HEIGHT) {
                height = Some((i + 1, h.to_string()));
            } else if let Some(u) = field(line, UNITS) {
                zunit = Some((i + 1, u.to_string()));
            }
        }
        offset += l.len();
    }
    if channels > 1 {
        rep.note(format!(
            "{channels} channels concatenated in the file: the first is read"
        ));
    }
    let missing = |what: &str| ProfileError::Format {
        path: path.to_path_buf(),
        message: format!("Gwyddion ASCII export without its `# {what}` header line"),
    };
    let length = |(line, text): (usize, String),
                  what: &str|
     -> Result<(f64, super::units::LengthUnit, String)> {
        match parse_length(&text) {
            Some((v, u)) if v > 0.0 => Ok((v, u, text)),
            _ => Err(perr(
                line,
                format!(
                    "{what} `{}` is not a positive length with a unit",
                    crate::limits::excerpt(&text, crate::limits::EXCERPT_BYTES)
                ),
            )),
        }
    };
    let (w, wm, wtext) = length(width.ok_or_else(|| missing("Width:"))?, "Width")?;
    let (h, hm, htext) = length(height.ok_or_else(|| missing("Height:"))?, "Height")?;
    let (uline, utext) = zunit.ok_or_else(|| missing("Value units:"))?;
    let zu = parse_length_unit(&utext).ok_or_else(|| {
        perr(
            uline,
            format!(
                "Value units `{}` are not a length: this channel is not a height map",
                crate::limits::excerpt(&utext, crate::limits::EXCERPT_BYTES)
            ),
        )
    })?;
    let t = parse_table(path, &d.text[..end])?;
    rep.separator = Some(t.separator);
    rep.decimal_comma = t.decimal_comma;
    rep.trailer_lines = t.trailer.len();
    let (nx, ny) = (t.ncols, t.nrows());
    let (dx, dy) = (w / nx as f64, h / ny as f64);
    rep.unit(
        "x",
        &wm.symbol,
        wm.metres,
        format!("header `Width: {wtext}`"),
    );
    rep.unit(
        "y",
        &hm.symbol,
        hm.metres,
        format!("header `Height: {htext}`"),
    );
    rep.unit(
        "z",
        &zu.symbol,
        zu.metres,
        format!("header `Value units: {utext}`"),
    );
    rep.note(format!(
        "dx = Width / {nx} columns = {dx} m, dy = Height / {ny} rows = {dy} m"
    ));
    rep.values = t.values.len();
    rep.missing = t.values.iter().filter(|v| v.is_nan()).count();
    let mut z = Array2::from_shape_vec((ny, nx), t.values.iter().map(|v| v * zu.metres).collect())
        .map_err(|e| ProfileError::Invalid(format!("{}: {e}", path.display())))?;
    for (j, mut row) in z.rows_mut().into_iter().enumerate() {
        if row.iter().any(|v| !v.is_finite()) {
            let mut r: Vec<f64> = row
                .iter()
                .map(|v| if v.is_finite() { *v } else { f64::NAN })
                .collect();
            fill_dropouts(&mut r, dx, &opts.dropouts)
                .map_err(|e| perr(t.row_lines[j], format!("row {j} cannot be filled: {e}")))?;
            row.iter_mut().zip(r).for_each(|(a, b)| *a = b);
        }
    }
    Surface::new(dx, dy, z)
}
