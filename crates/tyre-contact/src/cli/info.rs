//! `tyre-contact info`: what was read from a file, so that a user sees at a glance that it
//! was understood: the format, the text encoding and layout (separator, decimal mark, header,
//! metadata and trailer lines), how each column was used, every unit applied and where it
//! came from, the samples or grid size, the spacings and extent, the dropouts and the range
//! of the heights, and the reader's notes (what was ignored or is not supported).
//!
//! `--json` prints one object in SI units: `input`, `format`, `format_name`, `kind` (`profile` or
//! `surface`), `nx`, `ny`, `dx`, `dy`, `length_x`, `length_y`, `x0`, `values`, `missing`,
//! `dropout_fraction`, `longest_gap`, `z_min`, `z_max`, `z_mean`, `z_rms` (about the mean),
//! `encoding`, `encoding_name`, `gzip`, `separator`, `decimal_comma`, `header`, `header_line`,
//! `metadata_lines`, `metadata`, `trailer_lines`, `columns`, `units` (`axis`, `unit`,
//! `metres`, `source`) and `notes`.

use crate::input::InputArgs;
use profile_core::read::{ReadReport, SurfaceData};
use serde_json::{Value, json};

/// Options of `tyre-contact info`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Input data.
    #[command(flatten)]
    pub input: InputArgs,
    /// Print one JSON object instead of the text.
    #[arg(long)]
    pub json: bool,
}

fn stats(z: impl Iterator<Item = f64> + Clone) -> (f64, f64, f64, f64) {
    let n = z.clone().count().max(1) as f64;
    let mean = z.clone().sum::<f64>() / n;
    let rms = (z.clone().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let (lo, hi) = z.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    (lo, hi, mean, rms)
}

/// The summary as JSON (module doc).
fn summary(name: &str, data: &SurfaceData, rep: &ReadReport) -> Value {
    let mut v = match data {
        SurfaceData::Profile(m) => {
            let (lo, hi, mean, rms) = stats(m.profile.z.iter().copied());
            json!({
                "kind": "profile", "nx": m.profile.len(), "ny": 1,
                "dx": m.profile.dx, "dy": null,
                "length_x": m.profile.length(), "length_y": null, "x0": m.x0,
                "dropout_fraction": m.dropout_fraction, "longest_gap": m.longest_gap,
                "z_min": lo, "z_max": hi, "z_mean": mean, "z_rms": rms,
            })
        }
        SurfaceData::Surface(s) => {
            let (lo, hi, mean, rms) = stats(s.z.iter().copied());
            let n = s.z.len().max(1) as f64;
            json!({
                "kind": "surface", "nx": s.nx(), "ny": s.ny(),
                "dx": s.dx, "dy": s.dy,
                "length_x": s.nx() as f64 * s.dx, "length_y": s.ny() as f64 * s.dy, "x0": 0.0,
                "dropout_fraction": rep.missing as f64 / n, "longest_gap": null,
                "z_min": lo, "z_max": hi, "z_mean": mean, "z_rms": rms,
            })
        }
    };
    let r = serde_json::to_value(rep).expect("the report serializes");
    let o = v.as_object_mut().expect("an object");
    o.insert("input".into(), json!(name));
    o.insert(
        "encoding_name".into(),
        json!(rep.encoding.map(|e| e.to_string())),
    );
    o.insert(
        "format_name".into(),
        json!(rep.format.map(|f| f.to_string())),
    );
    for (k, x) in r.as_object().expect("an object") {
        o.insert(k.clone(), x.clone());
    }
    v
}

/// A length with a unit a reader takes in at a glance.
fn len(m: f64) -> String {
    let a = m.abs();
    if a == 0.0 {
        "0 m".into()
    } else if a >= 1.0 {
        format!("{m:.4} m")
    } else if a >= 1e-3 {
        format!("{:.4} mm", m * 1e3)
    } else if a >= 1e-6 {
        format!("{:.4} µm", m * 1e6)
    } else {
        format!("{:.4} nm", m * 1e9)
    }
}

fn text(v: &Value) -> String {
    let f = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let s = |k: &str| v[k].as_str().map(String::from);
    let mut out = vec![format!("input:      {}", s("input").unwrap_or_default())];
    if let Some(fmt) = s("format_name") {
        out.push(format!("format:     {fmt}"));
    }
    if let Some(e) = s("encoding_name") {
        let gz = if v["gzip"] == json!(true) {
            ", gzip-compressed"
        } else {
            ""
        };
        out.push(format!("encoding:   {e}{gz}"));
    }
    if let Some(sep) = s("separator") {
        let dec = if v["decimal_comma"] == json!(true) {
            "comma"
        } else {
            "point"
        };
        out.push(format!("layout:     {sep} separated, decimal {dec}"));
    }
    if let Some(h) = s("header") {
        out.push(format!("header:     line {}: {h}", v["header_line"]));
    }
    let meta = v["metadata_lines"].as_u64().unwrap_or(0);
    if meta > 0 {
        out.push(format!("metadata:   {meta} lines before the data"));
        for l in v["metadata"].as_array().into_iter().flatten().take(5) {
            out.push(format!("            {}", l.as_str().unwrap_or("")));
        }
    }
    if v["trailer_lines"].as_u64().unwrap_or(0) > 0 {
        out.push(format!(
            "trailer:    {} lines after the data, ignored",
            v["trailer_lines"]
        ));
    }
    for c in v["columns"].as_array().into_iter().flatten() {
        out.push(format!("column:     {}", c.as_str().unwrap_or("")));
    }
    for u in v["units"].as_array().into_iter().flatten() {
        out.push(format!(
            "unit:       {} in {} ({})",
            u["axis"].as_str().unwrap_or(""),
            u["unit"].as_str().unwrap_or(""),
            u["source"].as_str().unwrap_or("")
        ));
    }
    if v["kind"] == json!("profile") {
        out.push(format!(
            "read:       profile of {} samples at dx = {} ({} long, from x0 = {})",
            v["nx"],
            len(f("dx")),
            len(f("length_x")),
            len(f("x0"))
        ));
    } else {
        out.push(format!(
            "read:       surface of {} x {} samples at dx = {}, dy = {} ({} x {})",
            v["nx"],
            v["ny"],
            len(f("dx")),
            len(f("dy")),
            len(f("length_x")),
            len(f("length_y"))
        ));
    }
    if v["values"].as_u64().unwrap_or(0) > 0 || v["missing"].as_u64().unwrap_or(0) > 0 {
        out.push(format!(
            "dropouts:   {} of {} values missing in the file ({:.2} %){}",
            v["missing"],
            v["values"],
            100.0 * f("dropout_fraction"),
            if v["missing"].as_u64().unwrap_or(0) > 0 {
                ", filled"
            } else {
                ""
            }
        ));
    }
    out.push(format!(
        "heights:    {} .. {} (mean {}, rms {})",
        len(f("z_min")),
        len(f("z_max")),
        len(f("z_mean")),
        len(f("z_rms"))
    ));
    for n in v["notes"].as_array().into_iter().flatten() {
        out.push(format!("note:       {}", n.as_str().unwrap_or("")));
    }
    out.join("\n")
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let (loaded, report) = args.input.load_with_report()?;
    let mut rep = report.unwrap_or_default();
    if args.input.input.is_none() {
        rep.note("no --input: the embedded default particulate surface");
    }
    let v = summary(&loaded.name, &loaded.data, &rep);
    if args.json {
        println!("{v}");
    } else {
        println!("{}", text(&v));
    }
    Ok(())
}
