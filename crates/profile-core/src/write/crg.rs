//! ASAM OpenCRG writer: a surface (or a profile) on a straight reference line, in any of
//! the four data variants (the layout that [`crate::read::crg`] describes).
//!
//! What is written, in the specification's recommended order:
//!
//! - `$CT`: what wrote the file and the grid's size;
//! - `$ROAD_CRG`: `REFERENCE_LINE_START_U = 0`, `REFERENCE_LINE_END_U = (nx - 1) dx`,
//!   `REFERENCE_LINE_INCREMENT = dx`, the start and end positions `X`, `Y` and heading `PHI`
//!   of the straight reference line (it runs along `x`), and `LONG_SECTION_V_RIGHT =
//!   -(ny - 1) dy / 2`, `LONG_SECTION_V_LEFT = +(ny - 1) dy / 2`, `LONG_SECTION_V_INCREMENT =
//!   dy` (the reference line runs down the middle of the surface);
//! - `$KD_DEFINITION`: `#:KRBI` (or `KDBI`, `LRFI`, `LDFI`) and `D:long section N,m` for
//!   `N = 1..ny`: long section `N` is surface row `N - 1` (`v` grows with `y`, from the
//!   right border to the left, as OpenCRG's `u/v` axes are right-handed with `z` up);
//! - the separator `$$$$...`, then one row per cross section `i` (surface column `i`),
//!   `ny` numbers a row.
//!
//! Every header line is at most 72 characters; numbers of the road parameters are written
//! with the shortest decimal that reads back to the same f64.
//!
//! Stored precision: `KDBI` exact; `KRBI` the nearest f32; `LDFI` 20-character fields
//! (15 significant digits or better); `LRFI` 10-character fields (at least 5 significant
//! digits in scientific notation, or 7 decimals in fixed point, whichever is nearer). Text
//! fields are right-aligned and start with a space or a minus sign, as in the specification's
//! examples.
//!
//! A profile is written as a lane of two identical long sections `dx` apart (`v = ±dx/2`):
//! the reference C library refuses fewer than two long sections. This project's reader reads
//! such a lane back as one profile.

use std::io::Write;
use std::path::Path;

use ndarray::Array2;

use crate::error::positive_finite;
use crate::read::crg::CrgVariant;
use crate::{Profile, ProfileError, Result, Surface};

/// The most precise representation of `v` in a field of `width` characters (module doc).
pub fn fixed_field(v: f64, width: usize) -> String {
    if v.is_nan() {
        let mut s = String::from("*missing*");
        s.truncate(width);
        while s.len() < width {
            s.push('*');
        }
        return format!(" {}", &s[..width - 1]);
    }
    // Positive numbers keep a leading space; a minus sign takes its place.
    let budget = if v < 0.0 { width } else { width - 1 };
    let exact = [format!("{v}"), format!("{v:e}")];
    let best = exact
        .into_iter()
        .filter(|s| s.len() <= budget)
        .min_by_key(String::len)
        .unwrap_or_else(|| {
            // The most digits that fit, in fixed point and in scientific notation: start
            // from the count the lengths allow and step down when rounding adds a digit.
            let fit = |mut d: usize, f: &dyn Fn(usize) -> String| -> Option<String> {
                loop {
                    let s = f(d);
                    if s.len() <= budget {
                        return Some(s);
                    }
                    d = d.checked_sub(1)?;
                }
            };
            let int_len = format!("{:.0}", v.abs()).len() + usize::from(v < 0.0);
            let fixed = fit(budget.saturating_sub(int_len + 1), &|d| format!("{v:.d$}"));
            let exp_len = format!("{v:e}").split('e').nth(1).map_or(1, str::len) + 1;
            let sci = fit(
                budget.saturating_sub(exp_len + 2 + usize::from(v < 0.0)),
                &|p| format!("{v:.p$e}"),
            );
            let err = |s: &String| (s.parse::<f64>().unwrap_or(f64::INFINITY) - v).abs();
            match (fixed, sci) {
                (Some(a), Some(b)) => {
                    if err(&a) <= err(&b) {
                        a
                    } else {
                        b
                    }
                }
                (a, b) => a.or(b).unwrap_or_else(|| "*overflow*".into()),
            }
        });
    format!("{best:>width$}")
}

/// The value as stored by the variant (f32 for the real variants).
fn stored(v: f64, variant: CrgVariant) -> f64 {
    if variant.double() { v } else { v as f32 as f64 }
}

/// A header line, refusing one longer than the specification's 72 characters.
fn line(out: &mut String, text: &str) {
    debug_assert!(text.len() <= 72, "OpenCRG header line too long: {text}");
    out.push_str(text);
    out.push('\n');
}

/// The bytes of an OpenCRG file of `z` (long sections by cross sections) with spacings
/// `du` along and `dv` across (module doc).
fn crg_bytes_of(z: &Array2<f64>, du: f64, dv: f64, variant: CrgVariant, what: &str) -> Vec<u8> {
    let (nv, nu) = z.dim();
    let half = (nv - 1) as f64 * dv / 2.0;
    let end_u = (nu - 1) as f64 * du;
    let mut h = String::new();
    line(&mut h, "$CT");
    line(
        &mut h,
        &format!("{what}; {nu} cross sections x {nv} long sections"),
    );
    line(
        &mut h,
        &format!("written by tyre-contact {}", env!("CARGO_PKG_VERSION")),
    );
    line(&mut h, "heights in metres above a straight reference line");
    line(&mut h, "$");
    line(&mut h, "$ROAD_CRG");
    for (k, v) in [
        ("REFERENCE_LINE_START_U", 0.0),
        ("REFERENCE_LINE_END_U", end_u),
        ("REFERENCE_LINE_INCREMENT", du),
        ("REFERENCE_LINE_START_X", 0.0),
        ("REFERENCE_LINE_START_Y", 0.0),
        ("REFERENCE_LINE_START_PHI", 0.0),
        ("REFERENCE_LINE_END_X", end_u),
        ("REFERENCE_LINE_END_Y", 0.0),
        ("REFERENCE_LINE_END_PHI", 0.0),
        ("LONG_SECTION_V_RIGHT", -half),
        ("LONG_SECTION_V_LEFT", half),
        ("LONG_SECTION_V_INCREMENT", dv),
    ] {
        line(&mut h, &format!("{k:<24} = {v:?}"));
    }
    line(&mut h, "$");
    line(&mut h, "$KD_DEFINITION");
    line(&mut h, &format!("#:{}", variant.code()));
    for n in 1..=nv {
        line(&mut h, &format!("D:long section {n},m"));
    }
    line(&mut h, "$");
    line(&mut h, &"$".repeat(72));
    let mut out = h.into_bytes();
    let (w, per) = (variant.width(), variant.per_record());
    if variant.binary() {
        let mut n = 0;
        for i in 0..nu {
            for l in 0..nv {
                let v = z[[l, i]];
                if variant.double() {
                    out.extend_from_slice(&v.to_be_bytes());
                } else {
                    out.extend_from_slice(&(v as f32).to_be_bytes());
                }
                n += 1;
            }
        }
        while n % per != 0 {
            if variant.double() {
                out.extend_from_slice(&f64::NAN.to_be_bytes());
            } else {
                out.extend_from_slice(&f32::NAN.to_be_bytes());
            }
            n += 1;
        }
    } else {
        let mut rec = String::with_capacity(82);
        for i in 0..nu {
            for l in 0..nv {
                rec.push_str(&fixed_field(stored(z[[l, i]], variant), w));
                if (l + 1) % per == 0 || l + 1 == nv {
                    rec.push('\n');
                    out.extend_from_slice(rec.as_bytes());
                    rec.clear();
                }
            }
        }
    }
    out
}

/// Refuses grids that cannot be written: non-finite heights or spacings, too few samples.
fn check(z: &Array2<f64>, du: f64, dv: f64) -> Result<()> {
    for (name, v) in [("dx", du), ("dy", dv)] {
        positive_finite(
            name,
            v,
            "spacing must be positive and finite to write OpenCRG",
        )?;
    }
    if z.ncols() < 2 {
        return Err(ProfileError::TooShort {
            samples: z.ncols(),
            needed: 2,
        });
    }
    if let Some(((l, i), _)) = z.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(ProfileError::Invalid(format!(
            "height at row {l}, column {i} is not finite: OpenCRG is written from finite heights only"
        )));
    }
    Ok(())
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| ProfileError::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut f = std::fs::File::create(path).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.flush().map_err(io)
}

/// The OpenCRG bytes of a surface (module doc).
pub fn crg_surface_bytes(surface: &Surface, variant: CrgVariant) -> Result<Vec<u8>> {
    check(&surface.z, surface.dx, surface.dy)?;
    if surface.ny() < 2 {
        return Err(ProfileError::TooShort {
            samples: surface.ny(),
            needed: 2,
        });
    }
    Ok(crg_bytes_of(
        &surface.z,
        surface.dx,
        surface.dy,
        variant,
        "road surface",
    ))
}

/// The OpenCRG bytes of a profile: a lane of two identical long sections (module doc).
pub fn crg_profile_bytes(profile: &Profile, variant: CrgVariant) -> Result<Vec<u8>> {
    let z = Array2::from_shape_fn((2, profile.len()), |(_, i)| profile.z[i]);
    check(&z, profile.dx, profile.dx)?;
    Ok(crg_bytes_of(
        &z,
        profile.dx,
        profile.dx,
        variant,
        "profile: 2 identical long sections",
    ))
}

/// Writes a surface as OpenCRG (module doc).
pub fn write_crg_surface(path: &Path, surface: &Surface, variant: CrgVariant) -> Result<()> {
    write_file(path, &crg_surface_bytes(surface, variant)?)
}

/// Writes a profile as an OpenCRG lane of two identical long sections (module doc).
pub fn write_crg_profile(path: &Path, profile: &Profile, variant: CrgVariant) -> Result<()> {
    write_file(path, &crg_profile_bytes(profile, variant)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_fixed_width_and_as_precise_as_they_fit() {
        for w in [10, 20] {
            for v in [
                0.0,
                1.5,
                -0.0111111,
                1.234567e-5,
                -9.87654321e-8,
                123456.789,
                f64::NAN,
            ] {
                let s = fixed_field(v, w);
                assert_eq!(s.len(), w, "{v} -> {s:?}");
                assert!(s.starts_with(' ') || s.starts_with('-'), "{s:?}");
            }
        }
        assert_eq!(fixed_field(0.0111111, 10), " 0.0111111");
        assert_eq!(fixed_field(-0.0111111, 10), "-0.0111111");
        assert_eq!(fixed_field(f64::NAN, 10), " *missing*");
        // 10 characters: scientific with 5 significant digits beats fixed point here.
        assert_eq!(fixed_field(1.234567e-5, 10), " 1.2346e-5");
        // 20 characters hold the shortest exact form when it fits.
        assert_eq!(fixed_field(-0.0111111, 20).trim(), "-0.0111111");
    }
}
