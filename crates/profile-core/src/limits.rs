//! Plausibility limits and resource budgets of road data: the one place where profile-core
//! decides what a road measurement can be and how much memory an input may ask for
//! (`docs/limits.md`).
//!
//! | limit | value | checked by |
//! |---|---|---|
//! | [`MAX_HEIGHT_RANGE`] | 1 m peak to peak | [`check_heights`], every reader's result |
//! | [`MAX_ABS_HEIGHT`] | 1e4 m | [`check_heights`] |
//! | [`MIN_SPACING`] .. [`MAX_SPACING`] | 10 nm .. 0.1 m along travel | [`check_spacing`], every reader's result |
//! | [`MIN_SPACING`] .. [`MAX_ROW_SPACING`] | 10 nm .. 1 m across travel | [`check_row_spacing`] |
//! | [`MAX_ANALYSIS_LENGTH`] | 100 m | texture segment and filter lengths |
//! | [`MEMORY_BUDGET`] | 1 GiB for one array derived from the input | [`check_budget`]: resampling, X3P, SDF, `.sur`, gzip |
//! | [`MIN_ROAD_SAMPLES`], [`MIN_ROAD_STONES`] | 64 samples and 4 stones | [`check_road_length`] |
//!
//! A height range beyond a metre is not a road texture: it is a unit mistake (millimetres read
//! as metres), a scale field gone wrong or a corrupt file. Numbers in the messages are printed
//! in short form ([`Num`]).

use crate::{Profile, ProfileError, Result, Surface};

/// Largest peak-to-peak height range of a road profile or surface (m).
pub const MAX_HEIGHT_RANGE: f64 = 1.0;
/// Largest absolute height (m): beyond it the texture drowns in the rounding of the offset.
pub const MAX_ABS_HEIGHT: f64 = 1e4;
/// Finest sample spacing (m): 10 nm, below the lateral sampling of optical profilometers
/// (the X3P sample in `fixtures/formats/` is at 0.13 µm).
pub const MIN_SPACING: f64 = 1e-8;
/// Coarsest sample spacing along travel (m): coarser data cannot hold a stone.
pub const MAX_SPACING: f64 = 0.1;
/// Coarsest row spacing across travel (m).
pub const MAX_ROW_SPACING: f64 = 1.0;
/// Longest analysis length (segment, filter wavelength) a parameter may ask for (m).
pub const MAX_ANALYSIS_LENGTH: f64 = 100.0;
/// Largest array one input may ask for (bytes).
pub const MEMORY_BUDGET: u64 = 1 << 30;
/// Fewest samples of a profile that is analysed as a road (envelope, pressure curve).
pub const MIN_ROAD_SAMPLES: usize = 64;
/// Shortest road profile, in stones (strip widths `D`).
pub const MIN_ROAD_STONES: f64 = 4.0;

/// A number printed in short form: shortest round-trip decimal between 1e-4 and 1e6, else
/// scientific (`1e-320`, not three hundred digits); a computed value whose shortest form is
/// long (`0.0006000000000000001`, `2.777777777777778e-301`) is rounded to 6 significant
/// digits (`0.0006`, `2.77778e-301`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        let a = v.abs();
        let plain = !v.is_finite() || v == 0.0 || (1e-4..1e6).contains(&a);
        let shortest = if plain {
            format!("{v}")
        } else {
            format!("{v:e}")
        };
        if shortest.len() <= 12 {
            return f.write_str(&shortest);
        }
        // 6 significant digits; the exponent of the rounded value decides the form.
        let sci = format!("{v:.5e}");
        let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
        let exp: i32 = exp.parse().unwrap_or(0);
        let trim = |t: &str| -> String {
            if t.contains('.') {
                t.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                t.to_string()
            }
        };
        if (-4..6).contains(&exp) {
            let decimals = (5 - exp).max(0) as usize;
            f.write_str(&trim(&format!("{v:.decimals$}")))
        } else {
            write!(f, "{}e{exp}", trim(mantissa))
        }
    }
}

/// Bytes of the message of a read error beyond which it is cut (it quotes the file).
pub const MESSAGE_BYTES: usize = 300;

/// Bytes of a file's text quoted in an error message.
pub const EXCERPT_BYTES: usize = 60;

/// `text` as an error message quotes it: on one line (control characters escaped), at most
/// `max_bytes` bytes of UTF-8, a longer text cut at a character with `…`. Error messages
/// quote the file's own text (a field that is not a number, a header line) and must stay
/// one short line whatever the file holds.
pub fn excerpt(text: &str, max_bytes: usize) -> String {
    let mut out = String::new();
    for c in text.chars() {
        let piece: String = if c.is_control() {
            c.escape_default().collect()
        } else {
            c.to_string()
        };
        if out.len() + piece.len() > max_bytes {
            out.push('…');
            return out;
        }
        out.push_str(&piece);
    }
    out
}

/// Bytes in human units (`1.5 GiB`).
pub fn bytes(b: f64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b;
    for u in UNITS {
        if v < 1024.0 {
            return format!("{v:.1} {u}");
        }
        v /= 1024.0;
    }
    format!("{} B", Num(b))
}

/// `Ok` when `count` values of `each` bytes fit in [`MEMORY_BUDGET`]; `count` is a float so
/// that sizes computed from file contents (possibly infinite or NaN) are checked before any
/// conversion to an index. `hint` says what to change.
pub fn check_budget(what: &str, count: f64, each: usize, hint: &'static str) -> Result<usize> {
    let asked = count * each as f64;
    if count.is_finite() && count >= 0.0 && asked <= MEMORY_BUDGET as f64 {
        Ok(count as usize)
    } else {
        Err(ProfileError::OverBudget {
            what: what.to_string(),
            count,
            bytes: asked,
            limit: MEMORY_BUDGET,
            hint,
        })
    }
}

/// `Ok(v)` when `v` is finite and within `min..=max`, else [`ProfileError::Implausible`].
pub fn check_range(
    name: &'static str,
    v: f64,
    min: f64,
    max: f64,
    unit: &'static str,
) -> Result<f64> {
    if v.is_finite() && (min..=max).contains(&v) {
        Ok(v)
    } else {
        Err(ProfileError::Implausible {
            name,
            value: v,
            min,
            max,
            unit,
            hint: "",
        })
    }
}

/// `Ok(v)` when the spacing along travel lies in [`MIN_SPACING`]..=[`MAX_SPACING`].
pub fn check_spacing(name: &'static str, v: f64) -> Result<f64> {
    check_range(name, v, MIN_SPACING, MAX_SPACING, "m")
}

/// `Ok(v)` when the row spacing lies in [`MIN_SPACING`]..=[`MAX_ROW_SPACING`].
pub fn check_row_spacing(name: &'static str, v: f64) -> Result<f64> {
    check_range(name, v, MIN_SPACING, MAX_ROW_SPACING, "m")
}

/// `Ok` when the heights are finite, within [`MAX_ABS_HEIGHT`] and span at most
/// [`MAX_HEIGHT_RANGE`]; the error hints at millimetres when the range would fit in
/// millimetres.
pub fn check_heights<'a>(z: impl IntoIterator<Item = &'a f64>) -> Result<()> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (index, &v) in z.into_iter().enumerate() {
        if !v.is_finite() {
            return Err(ProfileError::NonFinite { index });
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return Ok(());
    }
    let peak = lo.abs().max(hi.abs());
    if peak > MAX_ABS_HEIGHT {
        return Err(ProfileError::Implausible {
            name: "height",
            value: if hi.abs() >= lo.abs() { hi } else { lo },
            min: -MAX_ABS_HEIGHT,
            max: MAX_ABS_HEIGHT,
            unit: "m",
            hint: "",
        });
    }
    let range = hi - lo;
    if range.is_nan() || range > MAX_HEIGHT_RANGE {
        return Err(ProfileError::Implausible {
            name: "height range",
            value: range,
            min: 0.0,
            max: MAX_HEIGHT_RANGE,
            unit: "m",
            hint: if range <= 1e3 * MAX_HEIGHT_RANGE {
                " (the numbers look like millimetres: --units mm)"
            } else {
                " (a scale or unit field is wrong, or the file is corrupt)"
            },
        });
    }
    Ok(())
}

/// Heights and spacing of a profile read from a file (see the module table).
pub fn check_profile(p: &Profile) -> Result<()> {
    check_spacing("dx", p.dx)?;
    check_heights(&p.z)
}

/// Heights and spacings of a surface read from a file (see the module table).
pub fn check_surface(s: &Surface) -> Result<()> {
    check_spacing("dx", s.dx)?;
    check_row_spacing("dy", s.dy)?;
    check_heights(s.z.iter())
}

/// `Ok` when a profile is long enough to be analysed as a road: at least
/// [`MIN_ROAD_SAMPLES`] samples and [`MIN_ROAD_STONES`] stones of size `stone` (m).
pub fn check_road_length(p: &Profile, stone: f64) -> Result<()> {
    // The relative slack keeps a length of exactly 4 D from rounding up one sample.
    let stones = (MIN_ROAD_STONES * stone / p.dx * (1.0 - 1e-12)).ceil();
    let needed = MIN_ROAD_SAMPLES.max(stones.min(1e12) as usize);
    if p.len() < needed {
        return Err(ProfileError::TooShortRoad {
            samples: p.len(),
            length: p.length(),
            needed,
            stone,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_one_short_line() {
        assert_eq!(excerpt("0.5;x", 60), "0.5;x");
        assert_eq!(excerpt("a\tb\nc\r", 60), "a\\tb\\nc\\r");
        // cut at a character: 'é' is two bytes, so four of them fill 8 bytes, not a fifth
        assert_eq!(excerpt("ééééé", 9), "éééé…");
        let long = "ÿ".repeat(1000) + "\n";
        let e = excerpt(&long, EXCERPT_BYTES);
        assert!(
            e.len() <= EXCERPT_BYTES + '…'.len_utf8() && !e.contains('\n'),
            "{e}"
        );
        let err = ProfileError::Parse {
            path: "f.csv".into(),
            line: 3,
            message: format!("expected a number, found `{long}`"),
        };
        let msg = err.to_string();
        assert!(
            msg.starts_with("f.csv:3: expected a number, found `ÿÿ"),
            "{msg}"
        );
        assert!(msg.len() < 400 && !msg.contains('\n'), "{msg}");
    }

    #[test]
    fn short_numbers() {
        assert_eq!(Num(1e-320).to_string(), "1e-320");
        assert_eq!(Num(0.01).to_string(), "0.01");
        assert_eq!(Num(-2.5e8).to_string(), "-2.5e8");
        assert_eq!(Num(0.0).to_string(), "0");
        // Computed values: 6 significant digits instead of the 17 of their shortest form.
        assert_eq!(Num(0.0006000000000000001).to_string(), "0.0006");
        assert_eq!(Num(3.799999999999897e-5).to_string(), "3.8e-5");
        assert_eq!(Num(1e-300 / 3.6).to_string(), "2.77778e-301");
        assert_eq!(Num(2.6315789473684923e301).to_string(), "2.63158e301");
        assert_eq!(Num(123456.78901234).to_string(), "123457");
        assert_eq!(Num(5e-324).to_string(), "5e-324");
        assert_eq!(bytes(2.0 * 1024.0 * 1024.0 * 1024.0), "2.0 GiB");
    }

    #[test]
    fn budget_refuses_infinite_and_large() {
        assert!(check_budget("bins", f64::INFINITY, 8, "").is_err());
        assert!(check_budget("bins", f64::NAN, 8, "").is_err());
        assert!(check_budget("bins", (MEMORY_BUDGET / 8 + 1) as f64, 8, "").is_err());
        assert_eq!(check_budget("bins", 1000.0, 8, "").unwrap(), 1000);
    }

    #[test]
    fn heights_range_and_hint() {
        assert!(check_heights(&[0.0, 0.004, -0.003]).is_ok());
        let e = check_heights(&[0.0, 4.0, -3.0]).unwrap_err().to_string();
        assert!(e.contains("--units mm"), "{e}");
        let e = check_heights(&[1e9, 0.0]).unwrap_err().to_string();
        assert!(e.contains("1e9"), "{e}");
        // A constant offset is allowed: only the range is a texture.
        assert!(check_heights(&[100.0, 100.004]).is_ok());
    }

    #[test]
    fn road_length_states_the_minimum() {
        let p = Profile::new(2e-4, vec![0.0; 20]).unwrap();
        let e = check_road_length(&p, 0.01).unwrap_err().to_string();
        assert!(e.contains("200 needed"), "{e}");
        let p = Profile::new(1e-3, vec![0.0; 63]).unwrap();
        let e = check_road_length(&p, 1e-3).unwrap_err().to_string();
        assert!(e.contains("64 needed"), "{e}");
    }
}
