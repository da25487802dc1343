//! Per-level stiffness, displacement shares (eq. 12) and pressure (eq. 14).

use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::stiffness::{k_bending, k_indentation, k_series, k_tension_shear};
use crate::{ContactError, TyreParams};

/// Default operating pressure `p_s0` (Pa), the paper's (`docs/method.md`, eq. 14).
pub const DEFAULT_OPERATING_PRESSURE: f64 = 2e5;

/// Contact mechanics of one envelope level (SI units; the field names are the JSON
/// interface of `tyre-contact pressure --json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelContact {
    /// Level index `n`.
    pub n: usize,
    /// Mean displacement (eq. 11) `wbar_0 - wbar_n` (m).
    pub displacement: f64,
    /// Step `W_n` (m).
    pub step: f64,
    /// Mean contact diameter `d_n` (m).
    pub contact_diameter: f64,
    /// Mean interval `L_n` (m).
    pub mean_interval: f64,
    /// Indentation stiffness `K_in` (eq. 10a), N/m^3; 0 without contact.
    pub k_indentation: f64,
    /// Tension-shear stiffness `K_tsn` (eq. 10b), N/m^3.
    pub k_tension_shear: f64,
    /// Bending stiffness `K_bn` (eq. 10c), N/m^3.
    pub k_bending: f64,
    /// Series combination `K_n` (eq. 9), N/m^3; 0 without contact.
    pub k_total: f64,
    /// Pressure `p_n` (eq. 14), Pa.
    pub pressure: f64,
    /// Indentation share of the displacement `w_in` (eq. 12a), m.
    pub w_indentation: f64,
    /// Tension-shear share `w_tsn` (eq. 12c), m.
    pub w_tension_shear: f64,
    /// Bending share `w_bn` (eq. 12b), m.
    pub w_bending: f64,
}

/// An operating point of the pressure-displacement curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OperatingPoint {
    /// Pressure (Pa).
    pub pressure: f64,
    /// Mean envelope displacement at that pressure (m).
    pub displacement: f64,
}

/// The stiffness- and pressure-displacement laws of a profile, one entry per envelope level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactCurve {
    /// Levels `n = 0..=N`, in order.
    pub levels: Vec<LevelContact>,
}

/// Builds the contact curve of a decomposed profile (eq. 9, 10, 12, 14).
///
/// For every level the stiffnesses follow from `d_n` and `L_n` (eq. 10a-c, with
/// `E* = E/(1 - nu^2)` and the belt's `N_x`, `S_x`, `B_x`) and combine in series (eq. 9); a
/// level with no contact (`d_n = 0`) has `K_n = 0`. The shares (eq. 12) are
/// `w_jn = sum_k (K_k / K_jk) W_k`; at a level with `K_k = 0` the whole step is counted as
/// indentation (the limit `K_ik -> 0`), so the three shares always sum to the displacement.
/// The pressure is the trapezoidal sum of eq. 14 from `p_0 = 0`. The tread stiffness `E/h`
/// is not part of `K_n` (`docs/method.md`, section 3).
///
/// Errors: invalid tyre parameters, an empty level list, a non-finite number, a negative
/// diameter or a non-positive interval.
pub fn contact_curve(
    levels: &[envelope::Level],
    tyre: &TyreParams,
) -> Result<ContactCurve, ContactError> {
    tyre.validate()?;
    if levels.is_empty() {
        return Err(ContactError::BadLevels {
            reason: "no level".into(),
        });
    }
    for l in levels {
        let finite = [l.displacement, l.step, l.contact_diameter, l.mean_interval]
            .iter()
            .all(|v| v.is_finite());
        if !finite || l.contact_diameter < 0.0 || l.mean_interval <= 0.0 {
            return Err(ContactError::BadLevels {
                reason: format!(
                    "level {}: displacement {}, step {}, d {}, L {} (need finite, d >= 0, L > 0)",
                    l.n, l.displacement, l.step, l.contact_diameter, l.mean_interval
                ),
            });
        }
    }
    let e_star = tyre.e_star();
    let mut out = Vec::with_capacity(levels.len());
    let (mut wi, mut wts, mut wb) = (0.0, 0.0, 0.0);
    let mut pressure = 0.0;
    let mut k_prev = 0.0;
    for (idx, l) in levels.iter().enumerate() {
        let (d, len) = (l.contact_diameter, l.mean_interval);
        let ki = k_indentation(e_star, d, len);
        let kts = k_tension_shear(tyre.tension, tyre.shear, len);
        let kb = k_bending(tyre.bending, len);
        let k = if d > 0.0 {
            k_series(&[ki, kts, kb])
        } else {
            0.0
        };
        // the displacement increment of this level: its step, or at the first level its
        // displacement (0 for an envelope result)
        let inc = if idx == 0 { l.displacement } else { l.step };
        let (ri, rts, rb) = shares(k, ki, kts, kb);
        wi += ri * inc;
        wts += rts * inc;
        wb += rb * inc;
        if idx > 0 {
            pressure += 0.5 * (k + k_prev) * l.step;
        }
        k_prev = k;
        out.push(LevelContact {
            n: l.n,
            displacement: l.displacement,
            step: l.step,
            contact_diameter: d,
            mean_interval: len,
            k_indentation: ki,
            k_tension_shear: kts,
            k_bending: kb,
            k_total: k,
            pressure,
            w_indentation: wi,
            w_tension_shear: wts,
            w_bending: wb,
        });
    }
    Ok(ContactCurve { levels: out })
}

/// Fractions `K/K_j` of a step taken by each mechanism; they sum to 1.
fn shares(k: f64, ki: f64, kts: f64, kb: f64) -> (f64, f64, f64) {
    if k <= 0.0 {
        return (1.0, 0.0, 0.0);
    }
    let f = |kj: f64| if kj.is_infinite() { 0.0 } else { k / kj };
    let (ri, rts, rb) = (f(ki), f(kts), f(kb));
    // renormalise the rounding so the shares sum to the displacement to the last bit or so
    let s = ri + rts + rb;
    (ri / s, rts / s, rb / s)
}

impl ContactCurve {
    /// The monotone pressure-displacement points used for interpolation: the origin
    /// `(p_0, w_0) = (0, 0)` followed by every level whose pressure and displacement both
    /// exceed those of the last point kept. Levels skipped are those with no new pressure
    /// (no contact yet: the free approach is absorbed in the first segment) and those after
    /// a negative step (a newly registered peak standing above the chord of its neighbours)
    /// until the curve passes its earlier maximum again.
    pub fn monotone_points(&self) -> Vec<OperatingPoint> {
        let mut pts = vec![OperatingPoint {
            pressure: 0.0,
            displacement: 0.0,
        }];
        pts.extend(self.monotone_levels().map(|l| OperatingPoint {
            pressure: l.pressure,
            displacement: l.displacement,
        }));
        pts
    }

    /// The levels behind [`monotone_points`](Self::monotone_points) (the origin left out):
    /// each one's pressure and displacement exceed those of the last level kept.
    fn monotone_levels(&self) -> impl Iterator<Item = &LevelContact> {
        let (mut last_p, mut last_w) = (0.0, 0.0);
        self.levels.iter().filter(move |l| {
            let keep = l.pressure > last_p && l.displacement > last_w;
            if keep {
                (last_p, last_w) = (l.pressure, l.displacement);
            }
            keep
        })
    }

    /// Largest pressure of the monotone curve (Pa); 0 when nothing is in contact.
    pub fn max_pressure(&self) -> f64 {
        self.monotone_points().last().map_or(0.0, |p| p.pressure)
    }

    /// Largest displacement of the monotone curve (m).
    pub fn max_displacement(&self) -> f64 {
        self.monotone_points()
            .last()
            .map_or(0.0, |p| p.displacement)
    }

    /// Displacement at pressure `p` (Pa): log-log interpolation between the
    /// [`monotone_points`](Self::monotone_points), linear from the origin to the first
    /// level with pressure. Non-decreasing in `p`.
    ///
    /// Errors: `p` negative or not finite; [`ContactError::PressureBeyondCurve`] when `p`
    /// exceeds the last level's pressure; [`ContactError::EmptyCurve`] without contact.
    pub fn displacement_at_pressure(&self, p: f64) -> Result<f64, ContactError> {
        check_non_negative("pressure", p)?;
        let pts = self.monotone_points();
        if pts.len() < 2 {
            return Err(ContactError::EmptyCurve);
        }
        let last = pts[pts.len() - 1];
        if p > last.pressure {
            return Err(ContactError::PressureBeyondCurve {
                pressure: p,
                max_pressure: last.pressure,
            });
        }
        if p == 0.0 {
            return Ok(0.0);
        }
        let i = pts.partition_point(|q| q.pressure < p).max(1);
        let (a, b) = (pts[i - 1], pts[i]);
        Ok(interpolate(
            a.pressure,
            a.displacement,
            b.pressure,
            b.displacement,
            p,
        ))
    }

    /// Pressure at displacement `w` (m), the inverse of
    /// [`displacement_at_pressure`](Self::displacement_at_pressure) on the same points.
    ///
    /// Errors: `w` negative or not finite; [`ContactError::DisplacementBeyondCurve`] beyond
    /// the last level; [`ContactError::EmptyCurve`] without contact.
    pub fn pressure_at_displacement(&self, w: f64) -> Result<f64, ContactError> {
        check_non_negative("displacement", w)?;
        let pts = self.monotone_points();
        if pts.len() < 2 {
            return Err(ContactError::EmptyCurve);
        }
        let last = pts[pts.len() - 1];
        if w > last.displacement {
            return Err(ContactError::DisplacementBeyondCurve {
                displacement: w,
                max_displacement: last.displacement,
            });
        }
        if w == 0.0 {
            return Ok(0.0);
        }
        let i = pts.partition_point(|q| q.displacement < w).max(1);
        let (a, b) = (pts[i - 1], pts[i]);
        Ok(interpolate(
            a.displacement,
            a.pressure,
            b.displacement,
            b.pressure,
            w,
        ))
    }

    /// Secant stiffness `K_s = p / w(p)` (N/m^3); at the operating pressure this is the
    /// `K_s0` of the rolling tyre (eq. 19). `p` must be positive.
    pub fn secant_stiffness(&self, p: f64) -> Result<f64, ContactError> {
        positive_finite(
            "pressure",
            p,
            "the secant stiffness needs a positive, finite pressure",
        )?;
        Ok(p / self.displacement_at_pressure(p)?)
    }

    /// Tangent stiffness $dp/dw$ at displacement `w` (m), in N/m^3, from the computed table.
    ///
    /// By eq. 14 the slope of $p(w)$ across step $n$ is the mean of $K_{n-1}$ and $K_n$, so the
    /// combined stiffness $K_n$ (eq. 9) is the tangent stiffness at $\bar w_n$. It is
    /// interpolated log-log in displacement between the levels of the
    /// [`monotone_points`](Self::monotone_points) (those with $K_n > 0$), and rises linearly
    /// from the origin to the first of them (the small-displacement slope $n_1 = 1$ of eq. 13).
    /// This is the dynamic stiffness $K_d$ without the fit of eq. 13.
    ///
    /// Errors: `w` negative or not finite; [`ContactError::DisplacementBeyondCurve`] beyond
    /// the last level; [`ContactError::EmptyCurve`] without a level in contact.
    pub fn tangent_stiffness(&self, w: f64) -> Result<f64, ContactError> {
        check_non_negative("displacement", w)?;
        let pts: Vec<(f64, f64)> = self
            .monotone_levels()
            .filter(|l| l.k_total > 0.0)
            .map(|l| (l.displacement, l.k_total))
            .collect();
        let Some(&(w_max, k_max)) = pts.last() else {
            return Err(ContactError::EmptyCurve);
        };
        if w > w_max {
            return Err(ContactError::DisplacementBeyondCurve {
                displacement: w,
                max_displacement: w_max,
            });
        }
        let i = pts.partition_point(|q| q.0 < w);
        if i == 0 {
            let (w1, k1) = pts[0];
            return Ok(interpolate(0.0, 0.0, w1, k1, w));
        }
        if i >= pts.len() {
            return Ok(k_max);
        }
        let (a, b) = (pts[i - 1], pts[i]);
        Ok(interpolate(a.0, a.1, b.0, b.1, w))
    }

    /// The operating point at pressure `p` (Pa), e.g. [`DEFAULT_OPERATING_PRESSURE`].
    pub fn operating_point(&self, p: f64) -> Result<OperatingPoint, ContactError> {
        Ok(OperatingPoint {
            pressure: p,
            displacement: self.displacement_at_pressure(p)?,
        })
    }
}

fn check_non_negative(name: &'static str, v: f64) -> Result<(), ContactError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ContactError::InvalidArgument {
            name,
            value: v,
            reason: "must be non-negative and finite",
        })
    }
}

/// `y(x)` between `(x0, y0)` and `(x1, y1)`, `x0 < x <= x1`: linear when `x0 = 0` (the
/// origin), else log-log.
fn interpolate(x0: f64, y0: f64, x1: f64, y1: f64, x: f64) -> f64 {
    if x >= x1 {
        return y1;
    }
    if x0 <= 0.0 || y0 <= 0.0 {
        return y1 * (x / x1);
    }
    let t = (x / x0).ln() / (x1 / x0).ln();
    y0 * (y1 / y0).powf(t)
}
