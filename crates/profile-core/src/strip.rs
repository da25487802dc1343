//! Strip profiles (`docs/method.md`, section 1).
//!
//! A tyre strip of width `D` (default 0.01 m, the largest stone) rests on the highest points
//! across it, so its profile is the element-wise maximum over the surface rows inside it:
//!
//! $$ z_i^{strip} = \max_{j \in S} z_{j,i} . $$
//!
//! Row `j` lies at `y_j = j dy`. The row set `S` of a strip centred at `y_c`:
//! - [`StripVariant::Single`]: the row nearest `y_c`;
//! - [`StripVariant::Triple`]: the rows nearest `y_c` and `y_c +- D/3` (the paper's three
//!   lines; coinciding rows count once);
//! - [`StripVariant::Full`]: every row with `y_c - D/2 <= y_j < y_c + D/2` (half-open, so
//!   adjacent strips share no row), or the nearest row when `D < dy`.
//!
//! A tyre of width `b` covers `floor(b/D)` adjacent strips centred in the surface width
//! ([`strips_across`], on rayon's pool or one by one as [`Parallelism`] says, the same
//! profiles either way). The surface width is `ny dy` (each row stands for a band `dy`
//! wide); a strip or tyre wider than it is an error.
//!
//! Speed (`cargo bench -p profile-core --bench strips`, 2 cores, default surface 4000 x 600):
//! 14 triple strips across 0.14 m take about 0.2-0.3 ms (rayon gains nothing at this size),
//! 14 full strips about 3.1 ms in parallel against 4.6 ms serial.

use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::{Parallelism, Profile, ProfileError, Result, Surface};

/// Which rows of a strip make its profile (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StripVariant {
    /// The centre row only.
    Single,
    /// The centre row and the rows at `+-D/3`.
    #[default]
    Triple,
    /// Every row in the strip.
    Full,
}

impl std::str::FromStr for StripVariant {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "single" => Ok(Self::Single),
            "triple" => Ok(Self::Triple),
            "full" => Ok(Self::Full),
            _ => Err(format!(
                "unknown strip variant `{s}`: expected single, triple or full"
            )),
        }
    }
}

impl std::fmt::Display for StripVariant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Single => "single",
            Self::Triple => "triple",
            Self::Full => "full",
        })
    }
}

fn nearest_row(surface: &Surface, y: f64) -> usize {
    let j = (y / surface.dy).round();
    (j.max(0.0) as usize).min(surface.ny() - 1)
}

/// The rows that make the strip centred at `centre_y` (m from row 0).
pub fn strip_rows(
    surface: &Surface,
    centre_y: f64,
    width: f64,
    variant: StripVariant,
) -> Result<Vec<usize>> {
    positive_finite(
        "strip_width",
        width,
        "the strip width must be positive and finite (m)",
    )?;
    if surface.ny() == 0 || surface.nx() == 0 {
        return Err(ProfileError::Invalid("strip of an empty surface".into()));
    }
    let dy = surface.dy;
    let eps = 1e-9 * dy;
    let (lo, hi) = (centre_y - width / 2.0, centre_y + width / 2.0);
    let (slo, shi) = (-dy / 2.0, (surface.ny() as f64 - 0.5) * dy);
    if !centre_y.is_finite() || lo < slo - eps || hi > shi + eps {
        return Err(ProfileError::Invalid(format!(
            "strip of width {width} m centred at y = {centre_y} m leaves the surface ({} rows at dy = {dy} m, {} m wide)",
            surface.ny(),
            surface.ny() as f64 * dy
        )));
    }
    let mut rows = match variant {
        StripVariant::Single => vec![nearest_row(surface, centre_y)],
        StripVariant::Triple => [centre_y - width / 3.0, centre_y, centre_y + width / 3.0]
            .iter()
            .map(|&y| nearest_row(surface, y))
            .collect(),
        StripVariant::Full => {
            let first = ((lo - eps) / dy).ceil().max(0.0) as usize;
            let rows: Vec<usize> = (first..surface.ny())
                .take_while(|&j| (j as f64) * dy < hi - eps)
                .collect();
            if rows.is_empty() {
                vec![nearest_row(surface, centre_y)]
            } else {
                rows
            }
        }
    };
    rows.sort_unstable();
    rows.dedup();
    Ok(rows)
}

/// The strip profile centred at `centre_y` (m from row 0): element-wise maximum over the
/// strip's rows (module doc).
pub fn strip_profile(
    surface: &Surface,
    centre_y: f64,
    width: f64,
    variant: StripVariant,
) -> Result<Profile> {
    let rows = strip_rows(surface, centre_y, width, variant)?;
    let mut z = surface.z.row(rows[0]).to_vec();
    for &j in &rows[1..] {
        for (m, &v) in z.iter_mut().zip(surface.z.row(j)) {
            if v > *m {
                *m = v;
            }
        }
    }
    Profile::new(surface.dx, z)
}

/// Centres of the `floor(b/D)` adjacent strips of width `D` centred in the surface width.
pub fn strip_centres(surface: &Surface, tyre_width: f64, strip_width: f64) -> Result<Vec<f64>> {
    for (name, v) in [("tyre_width", tyre_width), ("strip_width", strip_width)] {
        positive_finite(name, v, "the width must be positive and finite (m)")?;
    }
    // One profile of nx heights a strip: the count is checked before the strips are made.
    let count = crate::limits::check_budget(
        &format!("strips of {strip_width} m across {tyre_width} m"),
        (tyre_width / strip_width * (1.0 + 1e-9)).floor(),
        8 * surface.nx().max(1),
        "use a wider --strip-width",
    )?;
    if count == 0 {
        return Err(ProfileError::Invalid(format!(
            "tyre width {tyre_width} m is narrower than one strip of {strip_width} m"
        )));
    }
    let surface_width = surface.ny() as f64 * surface.dy;
    if tyre_width > surface_width * (1.0 + 1e-9) {
        return Err(ProfileError::Invalid(format!(
            "tyre width {tyre_width} m exceeds the surface width {surface_width} m ({} rows at dy = {} m)",
            surface.ny(),
            surface.dy
        )));
    }
    let yc = (surface.ny() as f64 - 1.0) * surface.dy / 2.0;
    let y0 = yc - count as f64 * strip_width / 2.0;
    Ok((0..count)
        .map(|k| y0 + (k as f64 + 0.5) * strip_width)
        .collect())
}

/// The strip profiles across a tyre width (module doc), on rayon's pool or serially; the
/// result is the same either way.
pub fn strips_across(
    surface: &Surface,
    tyre_width: f64,
    strip_width: f64,
    variant: StripVariant,
    par: Parallelism,
) -> Result<Vec<Profile>> {
    par.map_slice(&strip_centres(surface, tyre_width, strip_width)?, |&y| {
        strip_profile(surface, y, strip_width, variant)
    })
    .into_iter()
    .collect()
}
