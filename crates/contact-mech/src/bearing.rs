//! The bearing law: pressure against displacement from the bearing geometry at every depth
//! (`docs/method.md`, section 12).
//!
//! The paper's law (eq. 9-14, [`crate::contact_curve`]) integrates the stiffness over the
//! envelope levels by trapezoids: the first levels are coarse steps, and the contact
//! geometry of a level is read as a square array of spacing `L_n` in both directions. This
//! law keeps the paper's picture (the tread settles onto the road, each contact is an
//! indenter, eq. 1a, and the belt bends between them, eq. 10b, 10c) and changes how the
//! geometry is read and integrated:
//!
//! 1. **Depth grid.** The rubber plane at depth `w` below first contact cuts the strip
//!    profiles; at each `w` of a fine uniform grid the strips give their bearing fraction
//!    `phi(w)` (samples above the plane) and their chords per metre `lambda(w)` (runs above
//!    the plane).
//! 2. **Areal statistics (Boolean model).** The contacts at depth `w` are taken as discs of
//!    diameter `d` placed at random, `N` per unit area. A strip's profile is the maximum over
//!    its rows at offsets `y_j` across it, so it sees a disc whose centre lies within the
//!    band `W(d)` where the disc reaches a row, with a chord of mean length `A(d) / W(d)`,
//!    `A(d)` the integral over the centre's offset of the longest chord any row cuts. The
//!    strip's one-dimensional set is then a Boolean model of segments, so
//!
//!    $$ \phi = 1 - e^{-N A(d)}, \qquad \lambda = (1 - \phi) N W(d) , $$
//!
//!    two equations for `N` and `d`. One row (`W = d`, `A = pi d^2 / 4`) is the stereology of
//!    a line transect.
//! 3. **Stiffness.** A contact of real radius `a` has the normal stiffness `2 E* a` of any
//!    axisymmetric indenter (eq. 1a); for a smooth cap the real contact diameter is `1/sqrt 2`
//!    of the geometric chord at the same approach (Hertz: `a^2 = R delta` against the chord's
//!    `2 R delta`; [`crate::sphere_force_ratio_to_hertz`]). As the plane goes deeper the
//!    contacts merge, and when it lies under the whole surface the real contact is all of
//!    it: the real contact fraction `phi_c` runs from Hertz's share of the geometric
//!    fraction to all of it, and the real diameter from `c_H d` to `d`. Neighbouring
//!    contacts lift the rubber between them; in a mean field over a cell of the array this
//!    stiffens the array by `1 / (1 - (4/pi) sqrt(phi_c))` (module docs below). With the belt
//!    in series (eq. 9, 10b, 10c at `L = N^{-1/2}`):
//!
//!    $$ K_i(w) = \frac{E^\ast N d \sqrt{\phi_c / \phi_A}}{1 - c_I \sqrt{\phi_c}}, \qquad
//!    \phi_c = c_H^2 \phi_A + (1 - c_H^2) \phi_A^2, \qquad
//!    \phi_A = 1 - e^{-N \pi d^2 / 4}, \qquad
//!    \frac1K = \frac1{K_i} + \frac1{K_{ts}} + \frac1{K_b} . $$
//!
//! 4. **Pressure** (eq. 14 as an integral): $p(w) = \int_0^w K(w') dw'$, by trapezoids on
//!    the fine grid, down to the lowest sample or to full contact, whichever comes first:
//!    where the mean height of the area is known (an areal input, or one line, which samples
//!    it without bias) the rubber's mean displacement cannot pass first contact less that
//!    mean (in full contact the rubber surface is the road's), so the law ends there
//!    ([`BearingCurve::full_contact`]) and holds it at any higher pressure.
//!
//! ## The two constants and their reasons
//! - `c_H = 1/sqrt(2)` ([`HERTZ_DIAMETER_FACTOR`]): Hertz's contact diameter over the
//!   geometric chord at equal approach, exact for paraboloidal tips.
//! - `c_I = 4/pi` ([`INTERACTION`]): contacts of radius `a` in cells of area `L^2`. The
//!   approach of a contact under force `P` is its own `P / (2 E* a)` less the lift of the
//!   mean plane by the other contacts: in the periodic (mean-plane) frame that lift is the
//!   displacement at the centre of a disc of the cell's area, radius `L / sqrt(pi)`, under the
//!   mean pressure `P / L^2`, i.e. `2 (P/L^2)(L/sqrt(pi)) / E*`. The ratio of the two is
//!   `(4/sqrt(pi)) a / L = (4/pi) sqrt(phi_c)` with `phi_c = pi a^2 / L^2`.
//!
//! Neither is fitted. On seeded particulate surfaces (gradings 2-6, 4-10, 6-14 mm, 64 mm
//! windows, full strips) a least-squares `c_I` fitted on two gradings comes out larger
//! (1.40 to 1.56) and holds the third within 6 %; `4/pi` holds every grading within 10 %
//! (`tests/fidelity.rs`).
//!
//! ## First contact
//! The displacement is measured from first contact, the highest point of the road under the
//! rubber ([`Reference`]). For an areal input the model sees every strip of the area and
//! first contact is the area's highest point ([`Reference::Height`]), as in the exact
//! solution. A single profile only knows its own highest point, which lies below the
//! area's by about as much as the whole approach at 1e4 Pa; nothing in one profile says by
//! how much (the floor of any single-profile model). Its default,
//! [`Reference::Clearance`], puts first contact a clearance above the profile's highest
//! sample that scales with what the profile is blind to:
//!
//! $$ \Delta = c_\Delta\ \sigma \left( \frac{W(d)}{d} \right)^{-2/3} , $$
//!
//! with `sigma` the standard deviation of the profile's heights (the gap between the highest
//! points of two samples of one surface scales with its height spread) and `W(d)/d` the
//! lines' worth of the area its rows see (1 for a measured line; `(D + d)/d` for a full
//! strip of width `D`; `d` the Boolean model's contact diameter at the bearing fraction
//! `tail_bearing[1]`). The power: with the summit heights of locally uniform density of the
//! Hertzian tail, a line sees summits at a rate that grows as `u^{3/2}` with the depth `u`
//! (its band is the chord, `~ u^{1/2}`), so the depth of the highest one it sees scales as
//! the `-2/3` power of the band. `c_Delta` ([`CLEARANCE`], 0.28) is the one fitted constant
//! of the law: fitted on the full strips of two gradings it holds the third within 6 %
//! (`tests/fidelity.rs::clearance_leave_one_grading_out`). From first contact down to the
//! height where the profile's bearing fraction reaches `tail_bearing[0]` the profile holds
//! too few chords to count; there the stiffness follows the Greenwood-Williamson tail of
//! Hertzian summits of uniform height density, `K ~ w^{3/2}` (`p ~ w^{5/2}`), joined
//! continuously to the counted stiffness.
//!
//! Two other references are kept selectable. [`Reference::Extrapolated`] (the default
//! before) takes the zero of `sqrt(phi)`, which is linear in height near the top for caps of
//! uniform summit density, fitted between the bearing fractions of
//! [`BearingParams::tail_bearing`]: it reads the few highest samples of the profile and puts
//! first contact 0.01-0.11 mm above them whatever the stones, where the area's top lies up
//! to 1.3 mm above on coarse stones. [`Reference::AreaSummit`] puts first contact at the
//! expected highest summit of the area the profile stands for (as wide as the profile is
//! long unless given): with `a` summits per metre of height at the top of the strip (from
//! the depth at which its run count reaches [`BearingParams::summits`]) and the area `R`
//! times the band of rows that sees a stone's top, `(1 - 1/R)/a` above the strip's highest
//! sample; the number of summits it reads does not carry from two gradings to the third
//! (`docs/method.md`, section 12).
//!
//! ## Cost
//! Sorting each strip once, then `O(M log R)` for `M` depths of a strip of `R` samples; the
//! table of `W(d)`, `A(d)` is `O(T (G log J))` for `T` diameters, `G` offsets and `J` rows.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

use profile_core::Profile;
use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::stiffness::{k_bending, k_series, k_tension_shear};
use crate::{ContactCurve, ContactError, OperatingPoint, TyreParams};

/// Hertz's contact diameter over the geometric chord at equal approach, `1/sqrt(2)`.
pub const HERTZ_DIAMETER_FACTOR: f64 = FRAC_1_SQRT_2;

/// Mean-field interaction constant of neighbouring contacts, `4/pi` (module doc).
pub const INTERACTION: f64 = 4.0 / PI;

/// First contact of one profile above its highest sample, in standard deviations of its
/// heights ([`Reference::Clearance`], module doc).
pub const CLEARANCE: f64 = 0.28;

/// Which pressure-displacement law a command uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureModel {
    /// The paper's law: eq. 9-14 over the envelope levels ([`crate::contact_curve`]).
    Paper,
    /// The bearing law of this module, the default: within a few per cent of the exact
    /// contact on surface input where the paper's law is 20-70 % off (`docs/method.md`,
    /// section 12).
    #[default]
    Bearing,
}

impl std::str::FromStr for PressureModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "paper" => Ok(Self::Paper),
            "bearing" => Ok(Self::Bearing),
            _ => Err(format!(
                "unknown pressure model `{s}`: expected bearing or paper"
            )),
        }
    }
}

impl std::fmt::Display for PressureModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Paper => "paper",
            Self::Bearing => "bearing",
        })
    }
}

/// A pressure-displacement law: the mean displacement (from first contact) at a mean
/// pressure. Both models implement it, so a comparison takes either.
pub trait PressureLaw {
    /// Mean displacement (m) at mean pressure `p` (Pa); an error beyond the law's range.
    fn displacement_at_pressure(&self, p: f64) -> Result<f64, ContactError>;
    /// The law's points `(pressure, displacement)`, increasing, from the origin.
    fn points(&self) -> Vec<OperatingPoint>;
}

impl PressureLaw for ContactCurve {
    fn displacement_at_pressure(&self, p: f64) -> Result<f64, ContactError> {
        ContactCurve::displacement_at_pressure(self, p)
    }
    fn points(&self) -> Vec<OperatingPoint> {
        self.monotone_points()
    }
}

/// Where the displacement is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// First contact at this height (m), e.g. the highest point of the area the strips were
    /// cut from. Must not lie below the strips' highest sample.
    Height(f64),
    /// The strips' own highest sample.
    Highest,
    /// Extrapolated from the strips' summits with a Hertzian tail: the upper edge of their
    /// summit heights, the zero of `sqrt(phi)` (module doc).
    Extrapolated,
    /// [`BearingParams::clearance`] standard deviations of the strips' heights above their
    /// highest sample, with the Hertzian tail of [`Reference::Extrapolated`]: what one
    /// profile reads by default (module doc).
    Clearance,
    /// The expected highest summit of the area the strips stand for, `area_width` (m) wide
    /// (`None`: as wide as the strips are long, a square) and as long as the strips, from the
    /// density of the strips' own highest summits, with the Hertzian tail of
    /// [`Reference::Extrapolated`] (module doc).
    AreaSummit {
        /// Width of the area across the strips (m); `None`: the strips' length.
        area_width: Option<f64>,
    },
}

/// Parameters of [`bearing_curve`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BearingParams {
    /// Real contact diameter over the geometric chord; default [`HERTZ_DIAMETER_FACTOR`].
    pub hertz_factor: f64,
    /// Interaction constant `c_I`; default [`INTERACTION`]; 0 switches the interaction off.
    pub interaction: f64,
    /// Points of the uniform depth grid from first contact to the lowest sample; default
    /// 2048.
    pub depth_points: usize,
    /// The belt terms (eq. 10b, 10c) in series with the indentation; default true (the exact
    /// contact of a half-space has no belt: they change its comparison by 1-3 %).
    pub belt: bool,
    /// Bearing fractions between which `sqrt(phi)` is fitted for
    /// [`Reference::Extrapolated`]; default `[0.003, 0.03]`.
    pub tail_bearing: [f64; 2],
    /// Summits from which [`Reference::AreaSummit`] estimates the density of summit heights
    /// at the top: the strips' highest and the next `summits - 1`; default 4.
    pub summits: usize,
    /// First contact of [`Reference::Clearance`] above the strips' highest sample, in
    /// standard deviations of their heights; default [`CLEARANCE`].
    pub clearance: f64,
}

impl Default for BearingParams {
    fn default() -> Self {
        Self {
            hertz_factor: HERTZ_DIAMETER_FACTOR,
            interaction: INTERACTION,
            depth_points: 2048,
            belt: true,
            tail_bearing: [0.003, 0.03],
            summits: 4,
            clearance: CLEARANCE,
        }
    }
}

/// Largest depth grid accepted.
pub const MAX_DEPTH_POINTS: usize = 1 << 20;

impl BearingParams {
    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), ContactError> {
        let bad = |name, value, reason| {
            Err(ContactError::InvalidArgument {
                name,
                value,
                reason,
            })
        };
        if !(self.hertz_factor.is_finite() && self.hertz_factor > 0.0 && self.hertz_factor <= 1.0) {
            return bad("hertz_factor", self.hertz_factor, "must lie in (0, 1]");
        }
        if !(self.interaction.is_finite() && self.interaction >= 0.0 && self.interaction < 2.0) {
            return bad("interaction", self.interaction, "must lie in [0, 2)");
        }
        if !(16..=MAX_DEPTH_POINTS).contains(&self.depth_points) {
            return bad(
                "depth_points",
                self.depth_points as f64,
                "the depth grid needs 16 to 2^20 points",
            );
        }
        let [lo, hi] = self.tail_bearing;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi && hi < 1.0) {
            return bad(
                "tail_bearing",
                lo,
                "needs 0 < lower < upper < 1 bearing fractions",
            );
        }
        if !(2..=1000).contains(&self.summits) {
            return bad(
                "summits",
                self.summits as f64,
                "the summit density needs 2 to 1000 summits",
            );
        }
        if !(self.clearance.is_finite() && (0.0..=1.0).contains(&self.clearance)) {
            return bad(
                "clearance",
                self.clearance,
                "must lie in [0, 1] standard deviations",
            );
        }
        Ok(())
    }
}

/// One depth of a [`BearingCurve`] (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BearingPoint {
    /// Mean displacement from first contact, the depth of the rubber plane (m).
    pub displacement: f64,
    /// Mean pressure (Pa).
    pub pressure: f64,
    /// Tangent stiffness `dp/dw` (N/m^3).
    pub stiffness: f64,
    /// Strip bearing fraction `phi` (samples above the plane).
    pub bearing_fraction: f64,
    /// Strip chords per metre `lambda`.
    pub chords_per_metre: f64,
    /// Contacts per unit area `N` (1/m^2) of the Boolean model.
    pub contacts_per_area: f64,
    /// Geometric contact diameter `d` (m) of the Boolean model.
    pub contact_diameter: f64,
    /// Real contact fraction `phi_c = c_H^2 phi_A + (1 - c_H^2) phi_A^2`.
    pub contact_fraction: f64,
}

/// The bearing law of a set of strips: one point per depth of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BearingCurve {
    /// Height of first contact (m), in the strips' height frame.
    pub first_contact: f64,
    /// First contact above the strips' highest sample (m); 0 for [`Reference::Height`] at
    /// the highest sample and for [`Reference::Highest`].
    pub first_contact_offset: f64,
    /// Depth of the Hertzian tail (m); 0 without one.
    pub tail_depth: f64,
    /// The approach of full contact (m), first contact less the mean height, where the
    /// rubber fills every trough: the law ends there and holds it at any higher pressure.
    /// `None` where the mean height of the area is not known (strips of several rows) or
    /// the grid ends first.
    #[serde(default)]
    pub full_contact: Option<f64>,
    /// The grid, from `displacement = 0`.
    pub points: Vec<BearingPoint>,
}

/// The bearing law (module doc) of `strips`, profiles of equal spacing whose rows stand at
/// the offsets `rows` (m, across the strip; `[0.0]` for a measured line) and share the
/// height frame of `reference`.
///
/// Errors: no strip, strips of different spacing or fewer than 8 samples, no or a
/// non-finite row offset, a reference below the highest sample, invalid tyre or law
/// parameters.
pub fn bearing_curve(
    strips: &[Profile],
    rows: &[f64],
    reference: Reference,
    tyre: &TyreParams,
    params: &BearingParams,
) -> Result<BearingCurve, ContactError> {
    // one line samples the area's heights without bias: its mean is the area's
    let one_line = !rows.is_empty() && rows.iter().all(|&r| r == rows[0]);
    let mean = one_line.then(|| {
        let n: usize = strips.iter().map(|s| s.len()).sum();
        strips.iter().flat_map(|s| s.z.iter()).sum::<f64>() / n as f64
    });
    bearing_curve_in(strips, rows, reference, mean, tyre, params)
}

/// [`bearing_curve`] with the mean height of the area, if known, which sets the approach of
/// full contact.
fn bearing_curve_in(
    strips: &[Profile],
    rows: &[f64],
    reference: Reference,
    area_mean: Option<f64>,
    tyre: &TyreParams,
    params: &BearingParams,
) -> Result<BearingCurve, ContactError> {
    tyre.validate()?;
    params.validate()?;
    let dx = check_strips(strips, rows)?;
    let sorted: Vec<Vec<f64>> = strips
        .iter()
        .map(|s| {
            let mut v = s.z.clone();
            v.sort_unstable_by(f64::total_cmp);
            v
        })
        .collect();
    let top = sorted
        .iter()
        .map(|v| v[v.len() - 1])
        .fold(f64::NEG_INFINITY, f64::max);
    let bottom = sorted.iter().map(|v| v[0]).fold(f64::INFINITY, f64::min);
    let samples: usize = strips.iter().map(|s| s.len()).sum();
    let length = samples as f64 * dx;
    let seen = SeenTable::new(rows, dx, length);
    let (first_contact, tail_join) = first_contact_of(
        reference,
        strips,
        &sorted,
        rows,
        &seen,
        (top, bottom),
        params,
    )?;
    if first_contact.is_nan() || bottom.is_nan() || first_contact <= bottom {
        return Err(ContactError::BadLevels {
            reason: "the strip profiles are flat: no depth to integrate".into(),
        });
    }
    let m = params.depth_points;
    let w_max = first_contact - bottom;
    let depths: Vec<f64> = (0..m).map(|k| w_max * k as f64 / (m - 1) as f64).collect();
    let thresholds: Vec<f64> = depths.iter().map(|w| first_contact - w).collect();
    // strip statistics pooled over the strips
    let mut above = vec![0usize; m];
    let mut runs = vec![0usize; m];
    for (s, v) in strips.iter().zip(&sorted) {
        count_above(v, &thresholds, &mut above);
        count_runs(&s.z, &thresholds, &mut runs);
    }
    let mut points: Vec<BearingPoint> = (0..m)
        .map(|k| {
            let phi = above[k] as f64 / samples as f64;
            let lambda = runs[k] as f64 / length;
            bearing_point(depths[k], phi, lambda, &seen, tyre, params)
        })
        .collect();
    let tail_depth = tail_join.map_or(0.0, |z| hertzian_tail(&mut points, first_contact - z));
    let mut p = 0.0;
    for k in 1..m {
        p += 0.5 * (points[k].stiffness + points[k - 1].stiffness) * (depths[k] - depths[k - 1]);
        points[k].pressure = p;
    }
    let full_contact = area_mean
        .map(|mean| first_contact - mean)
        .filter(|&w| w > 0.0 && w < w_max)
        .inspect(|&w| end_at_full_contact(&mut points, w));
    Ok(BearingCurve {
        first_contact,
        first_contact_offset: first_contact - top,
        tail_depth,
        full_contact,
        points,
    })
}

/// Checks the strips (at least one, 8 samples or more each, one spacing) and the row
/// offsets; returns the spacing.
fn check_strips(strips: &[Profile], rows: &[f64]) -> Result<f64, ContactError> {
    let Some(first) = strips.first() else {
        return Err(ContactError::BadLevels {
            reason: "the bearing law needs at least one strip profile".into(),
        });
    };
    let dx = first.dx;
    for (i, s) in strips.iter().enumerate() {
        if s.len() < 8 {
            return Err(ContactError::InvalidArgument {
                name: "strip",
                value: i as f64,
                reason: "a strip profile needs at least 8 samples",
            });
        }
        if s.dx != dx {
            return Err(ContactError::InvalidArgument {
                name: "dx",
                value: s.dx,
                reason: "the strips of one bearing law must share their spacing",
            });
        }
    }
    if rows.is_empty() || rows.iter().any(|r| !r.is_finite()) {
        return Err(ContactError::InvalidArgument {
            name: "rows",
            value: rows.len() as f64,
            reason: "the strip's row offsets must be finite, at least one",
        });
    }
    Ok(dx)
}

/// The height of first contact of `reference` and the height where the Hertzian tail joins
/// the counted stiffness (none without a tail).
fn first_contact_of(
    reference: Reference,
    strips: &[Profile],
    sorted: &[Vec<f64>],
    rows: &[f64],
    seen: &SeenTable,
    (top, bottom): (f64, f64),
    params: &BearingParams,
) -> Result<(f64, Option<f64>), ContactError> {
    // the heights of all strips in one sorted list, for the references that read it
    let pooled = || {
        let mut all: Vec<f64> = sorted.iter().flatten().copied().collect();
        all.sort_unstable_by(f64::total_cmp);
        all
    };
    Ok(match reference {
        Reference::Height(h) => {
            if !(h.is_finite() && h >= top) {
                return Err(ContactError::InvalidArgument {
                    name: "reference",
                    value: h,
                    reason: "first contact must not lie below the strips' highest sample",
                });
            }
            (h, None)
        }
        Reference::Highest => (top, None),
        Reference::Extrapolated => extrapolate_top(&pooled(), top, params.tail_bearing),
        Reference::Clearance => {
            let all = pooled();
            let (_, join) = extrapolate_top(&all, top, params.tail_bearing);
            let lines = lines_seen(strips, sorted, &all, rows, seen, params.tail_bearing[1]);
            (
                top + params.clearance * pooled_std(sorted) / lines.powf(2.0 / 3.0),
                join,
            )
        }
        Reference::AreaSummit { area_width } => {
            if let Some(b) = area_width {
                positive_finite(
                    "area_width",
                    b,
                    "the area's width must be positive and finite",
                )?;
            }
            let (_, join) = extrapolate_top(&pooled(), top, params.tail_bearing);
            let offset = area_summit_offset(
                strips,
                sorted,
                rows,
                top,
                bottom,
                area_width,
                params.summits,
            );
            (top + offset, join)
        }
    })
}

/// The stiffness of the contacts at depth `w` (module doc, step 3), from the strips'
/// bearing fraction `phi` and chords per metre `lambda`; the pressure is filled in later.
fn bearing_point(
    w: f64,
    phi: f64,
    lambda: f64,
    seen: &SeenTable,
    tyre: &TyreParams,
    params: &BearingParams,
) -> BearingPoint {
    let c_h = params.hertz_factor;
    let (n, d) = seen.invert(phi, lambda);
    let phi_a = 1.0 - (-n * PI * d * d / 4.0).exp();
    let frac = contact_fraction(c_h, phi_a);
    let stiffness = if n > 0.0 && d > 0.0 {
        let lift = (1.0 - params.interaction * frac.sqrt()).max(1e-3);
        // real contact diameter: c_H d for isolated contacts, d at full contact
        let dr = if phi_a > 0.0 {
            d * (frac / phi_a).sqrt()
        } else {
            c_h * d
        };
        let ki = tyre.e_star() * n * dr / lift;
        if params.belt {
            let l = n.sqrt().recip();
            k_series(&[
                ki,
                k_tension_shear(tyre.tension, tyre.shear, l),
                k_bending(tyre.bending, l),
            ])
        } else {
            ki
        }
    } else {
        0.0
    };
    BearingPoint {
        displacement: w,
        pressure: 0.0,
        stiffness,
        bearing_fraction: phi,
        chords_per_metre: lambda,
        contacts_per_area: n,
        contact_diameter: d,
        contact_fraction: frac,
    }
}

/// The Greenwood-Williamson tail `K ~ w^{3/2}` above the depth `w_join`, joined to the
/// counted stiffness at the first grid depth not above it; returns the tail's depth (0
/// when the join is the first point).
fn hertzian_tail(points: &mut [BearingPoint], w_join: f64) -> f64 {
    let j = points
        .partition_point(|q| q.displacement < w_join)
        .min(points.len() - 1);
    if j == 0 {
        return 0.0;
    }
    let (wj, kj) = (points[j].displacement, points[j].stiffness);
    for pt in &mut points[..j] {
        pt.stiffness = kj * (pt.displacement / wj).powf(1.5);
    }
    wj
}

/// Ends the grid at the approach of full contact `w_full`: the last point is interpolated
/// there. The mean displacement of the rubber cannot pass it (in full contact the rubber
/// surface is the road's, whose mean lies `w_full` below first contact).
fn end_at_full_contact(points: &mut Vec<BearingPoint>, w_full: f64) {
    let k = points.partition_point(|q| q.displacement < w_full);
    if k == 0 || k >= points.len() {
        return;
    }
    let (a, b) = (points[k - 1], points[k]);
    let t = (w_full - a.displacement) / (b.displacement - a.displacement);
    let mix = |u: f64, v: f64| u + t * (v - u);
    points.truncate(k);
    points.push(BearingPoint {
        displacement: w_full,
        pressure: mix(a.pressure, b.pressure),
        stiffness: mix(a.stiffness, b.stiffness),
        bearing_fraction: mix(a.bearing_fraction, b.bearing_fraction),
        chords_per_metre: mix(a.chords_per_metre, b.chords_per_metre),
        contacts_per_area: mix(a.contacts_per_area, b.contacts_per_area),
        contact_diameter: mix(a.contact_diameter, b.contact_diameter),
        contact_fraction: mix(a.contact_fraction, b.contact_fraction),
    });
}

/// First contact extrapolated from the pooled sorted heights: the zero of the line fitted
/// to `sqrt(phi)` against height between the bearing fractions `[lo, hi]`, not below the
/// highest sample; with the height where the fit starts (`phi = lo`), where the tail joins.
/// Falls back to the highest sample when too few samples lie in the range or the fit does
/// not rise towards the top.
fn extrapolate_top(all: &[f64], top: f64, [lo, hi]: [f64; 2]) -> (f64, Option<f64>) {
    let r = all.len();
    let i0 = ((r as f64) * (1.0 - hi)).floor() as usize;
    let i1 = ((r as f64) * (1.0 - lo)).floor() as usize;
    if i1 >= r || i1 < i0 + 4 {
        return (top, None);
    }
    // least squares sqrt(phi) = a z + b, phi of sample i = 1 - (i + 1/2) / r
    let (mut sz, mut sy, mut szz, mut szy) = (0.0, 0.0, 0.0, 0.0);
    for (i, &z) in all.iter().enumerate().take(i1).skip(i0) {
        let y = (1.0 - (i as f64 + 0.5) / r as f64).sqrt();
        sz += z;
        sy += y;
        szz += z * z;
        szy += z * y;
    }
    let n = (i1 - i0) as f64;
    let var = szz - sz * sz / n;
    if var.is_nan() || var <= 0.0 {
        return (top, None);
    }
    let a = (szy - sz * sy / n) / var;
    let b = (sy - a * sz) / n;
    if a.is_nan() || a >= 0.0 {
        return (top, None);
    }
    let zero = -b / a;
    (zero.max(top), Some(all[i1]))
}

/// The real contact fraction at the geometric (areal) bearing fraction `phi_a`:
/// `c_H^2 phi_a + (1 - c_H^2) phi_a^2`, Hertz's share `c_H^2` of the geometric area while the
/// contacts stand apart, all of it when the plane lies under the whole surface.
fn contact_fraction(c_h: f64, phi_a: f64) -> f64 {
    let h = c_h * c_h;
    h * phi_a + (1.0 - h) * phi_a * phi_a
}

/// How many lines' worth of the area the rows of the strips see: `W(d) / d` for the
/// Boolean model's contact diameter `d` at the pooled bearing fraction `phi` (1 for one
/// line, about `(D + d) / d` for a full strip of width `D`); 1 when no contact is counted
/// there.
fn lines_seen(
    strips: &[Profile],
    sorted: &[Vec<f64>],
    all: &[f64],
    rows: &[f64],
    seen: &SeenTable,
    phi: f64,
) -> f64 {
    let r = all.len();
    let i = (((r as f64) * (1.0 - phi)).floor() as usize).min(r - 1);
    let threshold = [all[i]];
    let (mut above, mut runs) = ([0usize], [0usize]);
    for (s, v) in strips.iter().zip(sorted) {
        count_above(v, &threshold, &mut above);
        count_runs(&s.z, &threshold, &mut runs);
    }
    let length = r as f64 * strips[0].dx;
    let (_, d) = seen.invert(above[0] as f64 / r as f64, runs[0] as f64 / length);
    let mut y: Vec<f64> = rows.to_vec();
    y.sort_unstable_by(f64::total_cmp);
    y.dedup();
    let band = seen_by_rows(&y, d).0;
    if d > 0.0 && band >= d { band / d } else { 1.0 }
}

/// Standard deviation of the pooled heights of the strips (each from its own mean).
fn pooled_std(sorted: &[Vec<f64>]) -> f64 {
    let (mut ss, mut n) = (0.0, 0usize);
    for v in sorted {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        ss += v.iter().map(|z| (z - mean) * (z - mean)).sum::<f64>();
        n += v.len();
    }
    (ss / n as f64).sqrt()
}

/// How far the expected highest summit of an area `area_width` wide (default: the strips'
/// length) and as long as the strips lies above the strips' highest sample `top`.
///
/// Near the top the summits' heights have a locally uniform density, `a` per metre of
/// height in the strips (the assumption of the Hertzian tail): the `k`-th highest summit of
/// the strips lies `(k - 1)/a` below the highest, found where the pooled run count first
/// reaches `k`. The strips see the summits of the stones whose tops lie within the band
/// `W(d)` of their rows (`d` the mean chord there), a fraction `1/R` of the area, so the
/// area holds `R a` summits per metre of height. Summits of uniform density `a` up to an
/// edge lie on average `1/a` below it, so the edge stands `1/a` above the strips' highest and
/// the area's highest lies `1/(R a)` below the edge: `(1 - 1/R)/a` above `top`. 0 when the
/// strips hold fewer than `k` summits or the area is no larger than the band.
fn area_summit_offset(
    strips: &[Profile],
    sorted: &[Vec<f64>],
    rows: &[f64],
    top: f64,
    bottom: f64,
    area_width: Option<f64>,
    k: usize,
) -> f64 {
    const DEPTHS: usize = 4096;
    let thresholds: Vec<f64> = (0..DEPTHS)
        .map(|j| top - (top - bottom) * j as f64 / DEPTHS as f64)
        .collect();
    let mut runs = vec![0usize; DEPTHS];
    let mut above = vec![0usize; DEPTHS];
    for (s, v) in strips.iter().zip(sorted) {
        count_runs(&s.z, &thresholds, &mut runs);
        count_above(v, &thresholds, &mut above);
    }
    let Some(j) = runs.iter().position(|&r| r >= k) else {
        return 0.0;
    };
    let depth = top - thresholds[j];
    if depth.is_nan() || depth <= 0.0 {
        return 0.0;
    }
    let dx = strips[0].dx;
    let chord = above[j] as f64 * dx / runs[j] as f64;
    let mut y: Vec<f64> = rows.to_vec();
    y.sort_unstable_by(f64::total_cmp);
    y.dedup();
    let band = seen_by_rows(&y, chord).0;
    let length = strips.iter().map(|s| s.len()).max().unwrap_or(0) as f64 * dx;
    let total: f64 = strips.iter().map(|s| s.len() as f64 * dx).sum();
    let width = area_width.unwrap_or(length);
    let ratio = width * length / (band * total);
    if ratio.is_nan() || ratio <= 1.0 {
        return 0.0;
    }
    let spacing = depth / (k - 1) as f64;
    (1.0 - 1.0 / ratio) * spacing
}

/// Adds to `out[k]` the number of samples above `thresholds[k]` (strictly).
fn count_above(sorted: &[f64], thresholds: &[f64], out: &mut [usize]) {
    for (o, &c) in out.iter_mut().zip(thresholds) {
        *o += sorted.len() - sorted.partition_point(|&v| v <= c);
    }
}

/// Adds to `out[k]` the number of maximal runs of samples above `thresholds[k]`: a run
/// starts at `i` when `z[i] > c >= z[i-1]` (or `z[0] > c`), so it counts the `i` with
/// `c` in `[z[i-1], z[i])`.
fn count_runs(z: &[f64], thresholds: &[f64], out: &mut [usize]) {
    let mut lo = Vec::with_capacity(z.len());
    let mut hi = Vec::with_capacity(z.len());
    lo.push(f64::NEG_INFINITY);
    hi.push(z[0]);
    for w in z.windows(2) {
        if w[1] > w[0] {
            lo.push(w[0]);
            hi.push(w[1]);
        }
    }
    lo.sort_unstable_by(f64::total_cmp);
    hi.sort_unstable_by(f64::total_cmp);
    for (o, &c) in out.iter_mut().zip(thresholds) {
        let started = lo.partition_point(|&v| v <= c);
        let ended = hi.partition_point(|&v| v <= c);
        *o += started - ended;
    }
}

/// `W(d)` and `A(d)` of the rows of a strip on a log grid of diameters (module doc).
struct SeenTable {
    d: Vec<f64>,
    w: Vec<f64>,
    /// `A / W`, the mean chord a strip sees of a disc of diameter `d`; increasing in `d`.
    chord: Vec<f64>,
}

impl SeenTable {
    const DIAMETERS: usize = 320;
    const OFFSETS: usize = 1025;

    fn new(rows: &[f64], dx: f64, length: f64) -> Self {
        let mut y: Vec<f64> = rows.to_vec();
        y.sort_unstable_by(f64::total_cmp);
        y.dedup();
        let (d_min, d_max) = (dx * 1e-2, (4.0 * length).max(dx * 1e3));
        let t = Self::DIAMETERS;
        let ratio = (d_max / d_min).powf(1.0 / (t - 1) as f64);
        let mut d = Vec::with_capacity(t);
        let mut w = Vec::with_capacity(t);
        let mut chord = Vec::with_capacity(t);
        for i in 0..t {
            let di = d_min * ratio.powi(i as i32);
            let (wi, ai) = seen_by_rows(&y, di);
            d.push(di);
            w.push(wi);
            chord.push(ai / wi);
        }
        Self { d, w, chord }
    }

    /// `(N, d)` of the Boolean model with strip bearing `phi` and chords per metre `lambda`;
    /// `(0, 0)` without contact.
    fn invert(&self, phi: f64, lambda: f64) -> (f64, f64) {
        if !(phi > 0.0 && lambda > 0.0) {
            return (0.0, 0.0);
        }
        let phi = phi.min(0.999);
        let target = -(1.0 - phi).ln() * (1.0 - phi) / lambda;
        let i = self.chord.partition_point(|&c| c < target);
        let (d, w) = if i == 0 {
            // below the table: the chord is linear in d there (one row: pi d / 4)
            let s = target / self.chord[0];
            (self.d[0] * s, self.w[0] * s)
        } else if i >= self.chord.len() {
            let k = self.chord.len() - 1;
            (self.d[k], self.w[k])
        } else {
            let (c0, c1) = (self.chord[i - 1], self.chord[i]);
            let t = ((target / c0).ln() / (c1 / c0).ln()).clamp(0.0, 1.0);
            let d = self.d[i - 1] * (self.d[i] / self.d[i - 1]).powf(t);
            let w = self.w[i - 1] * (self.w[i] / self.w[i - 1]).powf(t);
            (d, w)
        };
        (lambda / ((1.0 - phi) * w), d)
    }
}

/// `W(d)`, the width of centre offsets from which a disc of diameter `d` reaches one of the
/// rows at sorted offsets `y`, and `A(d)`, the integral over those offsets of the longest
/// chord a row cuts (the chord at the nearest row).
fn seen_by_rows(y: &[f64], d: f64) -> (f64, f64) {
    let r = 0.5 * d;
    // union of the intervals [y_j - r, y_j + r]
    let mut width = 0.0;
    let mut end = f64::NEG_INFINITY;
    for &yj in y {
        let (a, b) = (yj - r, yj + r);
        if a >= end {
            width += b - a;
        } else if b > end {
            width += b - end;
        }
        end = end.max(b);
    }
    // A = the integral of 2 sqrt(r^2 - s^2), s the distance to the nearest row: midpoint rule
    // on a grid over [y_0 - r, y_last + r], exact for one row (pi r^2)
    if y.len() == 1 {
        return (width, PI * r * r);
    }
    let (a, b) = (y[0] - r, y[y.len() - 1] + r);
    let g = SeenTable::OFFSETS;
    let h = (b - a) / g as f64;
    let mut area = 0.0;
    for k in 0..g {
        let yk = a + (k as f64 + 0.5) * h;
        let j = y.partition_point(|&v| v < yk);
        let mut s = f64::INFINITY;
        if j < y.len() {
            s = s.min(y[j] - yk);
        }
        if j > 0 {
            s = s.min(yk - y[j - 1]);
        }
        if s < r {
            area += 2.0 * (r * r - s * s).sqrt();
        }
    }
    (width, area * h)
}

impl BearingCurve {
    /// The curve's last (largest) pressure (Pa).
    pub fn max_pressure(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.pressure)
    }

    /// Displacement at pressure `p` (Pa): linear between the grid points (the grid is fine).
    ///
    /// Beyond the last depth: the approach of full contact where the law reached it
    /// ([`BearingCurve::full_contact`]), else [`ContactError::PressureBeyondCurve`].
    /// Errors also: `p` negative or not finite; [`ContactError::EmptyCurve`] without contact.
    pub fn displacement_at_pressure(&self, p: f64) -> Result<f64, ContactError> {
        if !(p.is_finite() && p >= 0.0) {
            return Err(ContactError::InvalidArgument {
                name: "pressure",
                value: p,
                reason: "must be non-negative and finite",
            });
        }
        let max = self.max_pressure();
        if max.is_nan() || max <= 0.0 {
            return Err(ContactError::EmptyCurve);
        }
        if p > max {
            return match self.full_contact {
                Some(w) => Ok(w),
                None => Err(ContactError::PressureBeyondCurve {
                    pressure: p,
                    max_pressure: max,
                }),
            };
        }
        let pts = &self.points;
        // first point whose pressure reaches p (pressure is non-decreasing)
        let i = pts.partition_point(|q| q.pressure < p);
        if i == 0 {
            // p = 0: the plane just touches; the displacement is where the pressure starts
            return Ok(pts
                .iter()
                .take_while(|q| q.pressure <= 0.0)
                .last()
                .map_or(0.0, |q| q.displacement));
        }
        let (a, b) = (pts[i - 1], pts[i]);
        let t = (p - a.pressure) / (b.pressure - a.pressure);
        Ok(a.displacement + t * (b.displacement - a.displacement))
    }

    /// Tangent stiffness `dp/dw` (N/m^3) at pressure `p`, linear between the grid points.
    pub fn tangent_stiffness_at_pressure(&self, p: f64) -> Result<f64, ContactError> {
        let w = self.displacement_at_pressure(p)?;
        let pts = &self.points;
        let i = pts
            .partition_point(|q| q.displacement < w)
            .clamp(1, pts.len() - 1);
        let (a, b) = (pts[i - 1], pts[i]);
        let t = ((w - a.displacement) / (b.displacement - a.displacement)).clamp(0.0, 1.0);
        Ok(a.stiffness + t * (b.stiffness - a.stiffness))
    }

    /// Secant stiffness `p / w(p)` (N/m^3), the `K_s0` of the rolling model at `p_s0`.
    pub fn secant_stiffness(&self, p: f64) -> Result<f64, ContactError> {
        positive_finite(
            "pressure",
            p,
            "the secant stiffness needs a positive, finite pressure",
        )?;
        Ok(p / self.displacement_at_pressure(p)?)
    }

    /// The operating point at pressure `p` (Pa).
    pub fn operating_point(&self, p: f64) -> Result<OperatingPoint, ContactError> {
        Ok(OperatingPoint {
            pressure: p,
            displacement: self.displacement_at_pressure(p)?,
        })
    }
}

impl PressureLaw for BearingCurve {
    fn displacement_at_pressure(&self, p: f64) -> Result<f64, ContactError> {
        BearingCurve::displacement_at_pressure(self, p)
    }
    fn points(&self) -> Vec<OperatingPoint> {
        let mut out = vec![OperatingPoint {
            pressure: 0.0,
            displacement: 0.0,
        }];
        out.extend(
            self.points
                .iter()
                .filter(|q| q.pressure > 0.0)
                .map(|q| OperatingPoint {
                    pressure: q.pressure,
                    displacement: q.displacement,
                }),
        );
        out
    }
}

/// The bearing law of an areal surface: strips of `variant` tiling its whole width, first
/// contact at the surface's highest point. This is what the model sees of an area, as the
/// exact solution does. The strips are `floor(width / D)` of equal width `width / floor(width
/// / D)` (`D = tyre.strip_width`), so that full strips hold every row and the highest point
/// lies in one of them; the strip width only samples the area here (the row offsets enter
/// the Boolean model), it is not a property of the tyre.
pub fn surface_bearing_curve(
    surface: &profile_core::Surface,
    variant: profile_core::strip::StripVariant,
    tyre: &TyreParams,
    params: &BearingParams,
) -> Result<BearingCurve, ContactError> {
    use profile_core::strip::strip_profile;
    let width = surface.ny() as f64 * surface.dy;
    let count = (width / tyre.strip_width * (1.0 + 1e-9)).floor();
    if count.is_nan() || count < 1.0 {
        return Err(ContactError::InvalidArgument {
            name: "strip_width",
            value: tyre.strip_width,
            reason: "the strip is wider than the surface",
        });
    }
    let strip_width = width / count;
    let centres: Vec<f64> = (0..count as usize)
        .map(|k| -0.5 * surface.dy + (k as f64 + 0.5) * strip_width)
        .collect();
    let strips = centres
        .iter()
        .map(|&y| strip_profile(surface, y, strip_width, variant))
        .collect::<Result<Vec<_>, _>>()?;
    let rows = row_offsets(surface, centres[centres.len() / 2], strip_width, variant)?;
    let top = surface.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = surface.z.mean();
    bearing_curve_in(&strips, &rows, Reference::Height(top), mean, tyre, params)
}

/// The row offsets (m, from their mean) of the strip of `variant` centred at `centre`.
pub fn row_offsets(
    surface: &profile_core::Surface,
    centre: f64,
    strip_width: f64,
    variant: profile_core::strip::StripVariant,
) -> Result<Vec<f64>, ContactError> {
    let rows = profile_core::strip::strip_rows(surface, centre, strip_width, variant)?;
    let y: Vec<f64> = rows.iter().map(|&j| j as f64 * surface.dy).collect();
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    Ok(y.iter().map(|v| v - mean).collect())
}

/// The bearing law of one strip profile of a surface alone (the strip of `variant` centred
/// at `centre`), first contact at [`Reference::Clearance`] above the strip's highest
/// sample: what a single-profile input gives.
pub fn strip_bearing_curve(
    surface: &profile_core::Surface,
    centre: f64,
    variant: profile_core::strip::StripVariant,
    tyre: &TyreParams,
    params: &BearingParams,
) -> Result<BearingCurve, ContactError> {
    strip_bearing_curve_from(surface, centre, variant, Reference::Clearance, tyre, params)
}

/// [`strip_bearing_curve`] with first contact at `reference` (e.g.
/// [`Reference::AreaSummit`]).
pub fn strip_bearing_curve_from(
    surface: &profile_core::Surface,
    centre: f64,
    variant: profile_core::strip::StripVariant,
    reference: Reference,
    tyre: &TyreParams,
    params: &BearingParams,
) -> Result<BearingCurve, ContactError> {
    let strip = profile_core::strip::strip_profile(surface, centre, tyre.strip_width, variant)?;
    let rows = row_offsets(surface, centre, tyre.strip_width, variant)?;
    bearing_curve(&[strip], &rows, reference, tyre, params)
}

/// Any [`PressureLaw`] against an exact curve at its pressures: the same figure as
/// [`crate::exact::compare`] (RMS relative difference of the displacement from the exact
/// approach). Errors: a pressure beyond the law, an exact approach that is not positive.
pub fn compare_law(
    law: &impl PressureLaw,
    exact: &crate::exact::ExactCurve,
) -> Result<crate::exact::Comparison, ContactError> {
    crate::exact::compare(law, exact)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_bearing_are_counted_per_threshold() {
        let z = [0.0, 2.0, 1.0, 3.0, 0.0, 2.5];
        let th = [2.5, 1.5, 0.5, -1.0];
        let mut runs = vec![0; 4];
        count_runs(&z, &th, &mut runs);
        // above 2.5: {3}; above 1.5: {2}, {3}, {2.5}; above 0.5: {2,1,3}, {2.5}; all: one
        assert_eq!(runs, vec![1, 3, 2, 1]);
        let mut s = z.to_vec();
        s.sort_unstable_by(f64::total_cmp);
        let mut above = vec![0; 4];
        count_above(&s, &th, &mut above);
        assert_eq!(above, vec![1, 3, 4, 6]);
    }

    #[test]
    fn one_row_sees_a_disc_as_a_line_transect() {
        let (w, a) = seen_by_rows(&[0.0], 2e-3);
        assert_eq!(w, 2e-3);
        assert!((a - PI * 1e-6).abs() < 1e-18);
        // a band of rows much denser than the disc: W = D + d, A = D d + pi d^2 / 4
        let rows: Vec<f64> = (0..=400).map(|j| -5e-3 + j as f64 * 2.5e-5).collect();
        let d = 4e-3;
        let (w, a) = seen_by_rows(&rows, d);
        assert!((w - (10e-3 + d)).abs() < 1e-12, "{w}");
        let expected = 10e-3 * d + PI * d * d / 4.0;
        assert!((a / expected - 1.0).abs() < 2e-3, "{a} vs {expected}");
    }

    #[test]
    fn boolean_inversion_recovers_density_and_diameter() {
        // one row: phi = 1 - exp(-N pi d^2/4), lambda = (1 - phi) N d
        let (n, d) = (2e4, 3e-3);
        let phi = 1.0 - (-n * PI * d * d / 4.0).exp();
        let lambda = (1.0 - phi) * n * d;
        let table = SeenTable::new(&[0.0], 2.5e-4, 1.0);
        let (n2, d2) = table.invert(phi, lambda);
        assert!((n2 / n - 1.0).abs() < 1e-3, "{n2}");
        assert!((d2 / d - 1.0).abs() < 1e-3, "{d2}");
    }

    #[test]
    fn real_contact_runs_from_hertz_to_full_contact() {
        let c_h = HERTZ_DIAMETER_FACTOR;
        assert_eq!(contact_fraction(c_h, 0.0), 0.0);
        assert!((contact_fraction(c_h, 1.0) - 1.0).abs() < 1e-15);
        // Hertz's half of the geometric area while the contacts stand apart
        let small = 1e-6;
        assert!((contact_fraction(c_h, small) / small - 0.5).abs() < 1e-6);
        // never more than the geometric fraction
        for k in 1..100 {
            let phi = k as f64 / 100.0;
            assert!(contact_fraction(c_h, phi) <= phi + 1e-15);
        }
    }

    #[test]
    fn a_line_sees_one_line_and_a_strip_more() {
        // two sine waves of different period: summits of several heights
        let z: Vec<f64> = (0..4000)
            .map(|i| {
                let x = i as f64 * 1e-4;
                1e-3 * (x * 700.0).sin() + 4e-4 * (x * 2300.0).sin()
            })
            .collect();
        let p = Profile::new(1e-4, z).unwrap();
        let mut sorted = p.z.clone();
        sorted.sort_unstable_by(f64::total_cmp);
        let all = sorted.clone();
        let sorted = [sorted];
        let strips = std::slice::from_ref(&p);
        let seen_by = |rows: &[f64]| {
            let table = SeenTable::new(rows, p.dx, p.len() as f64 * p.dx);
            lines_seen(strips, &sorted, &all, rows, &table, 0.03)
        };
        assert_eq!(seen_by(&[0.0]), 1.0);
        let rows: Vec<f64> = (0..40).map(|j| (j as f64 - 19.5) * 2.5e-4).collect();
        let strip = seen_by(&rows);
        assert!(strip > 2.0, "{strip}");
        // the clearance of a line: c sigma above its highest sample
        let law = bearing_curve(
            std::slice::from_ref(&p),
            &[0.0],
            Reference::Clearance,
            &TyreParams::default(),
            &BearingParams::default(),
        )
        .unwrap();
        let expected = CLEARANCE * pooled_std(&sorted);
        assert!((law.first_contact_offset / expected - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_line_ends_at_full_contact() {
        let z: Vec<f64> = (0..2000)
            .map(|i| 2e-4 + 1e-3 * (i as f64 * 1e-4 * 900.0).sin())
            .collect();
        let p = Profile::new(1e-4, z).unwrap();
        let mean = p.z.iter().sum::<f64>() / p.len() as f64;
        let top = p.z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let law = bearing_curve(
            std::slice::from_ref(&p),
            &[0.0],
            Reference::Highest,
            &TyreParams::default(),
            &BearingParams::default(),
        )
        .unwrap();
        let w_full = law.full_contact.unwrap();
        assert!((w_full - (top - mean)).abs() < 1e-15);
        let last = law.points.last().unwrap();
        assert_eq!(last.displacement, w_full);
        // no pressure takes the rubber past the road's mean height
        for p in [
            last.pressure * 0.5,
            last.pressure,
            last.pressure * 10.0,
            1e12,
        ] {
            let w = law.displacement_at_pressure(p).unwrap();
            assert!(w <= w_full, "{p}: {w} > {w_full}");
        }
        assert_eq!(law.displacement_at_pressure(1e12).unwrap(), w_full);
        // several rows do not know the area's mean: the law ends at the lowest sample
        let strip = bearing_curve(
            std::slice::from_ref(&p),
            &[-1e-3, 0.0, 1e-3],
            Reference::Highest,
            &TyreParams::default(),
            &BearingParams::default(),
        )
        .unwrap();
        assert_eq!(strip.full_contact, None);
    }
}
