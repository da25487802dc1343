//! Empirical fits of eq. 13 (stiffness) and eq. 15 (displacement against pressure).

use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::{ContactCurve, ContactError};

/// Exponent `n` of eq. 15 (the paper's value).
pub const EQ15_N: f64 = 8.0;

/// Bound on the dimensionless constants of eq. 15: beyond it (or below its inverse) the fit
/// is reported as failed ([`ContactError::FitFailed`]).
pub const EQ15_MAX_CONSTANT: f64 = 1e12;

/// `ln(e^x + e^y + ...)` without overflow.
fn log_sum_exp(xs: &[f64]) -> f64 {
    let m = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + xs.iter().map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// Levenberg-Marquardt on two parameters. `model(x)` returns the residuals and their
/// gradients. Returns the minimiser and its residual sum of squares.
fn levenberg_marquardt<F>(model: F, x0: [f64; 2]) -> Option<([f64; 2], f64)>
where
    F: Fn([f64; 2]) -> (Vec<f64>, Vec<[f64; 2]>),
{
    let cost = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
    let mut x = x0;
    let (mut r, mut j) = model(x);
    let mut c = cost(&r);
    if !c.is_finite() {
        return None;
    }
    let mut lambda = 1e-3;
    for _ in 0..500 {
        let (mut a11, mut a12, mut a22, mut g1, mut g2) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (ri, ji) in r.iter().zip(&j) {
            a11 += ji[0] * ji[0];
            a12 += ji[0] * ji[1];
            a22 += ji[1] * ji[1];
            g1 += ji[0] * ri;
            g2 += ji[1] * ri;
        }
        let mut improved = false;
        for _ in 0..60 {
            let d11 = a11 + lambda * (a11 + 1e-12);
            let d22 = a22 + lambda * (a22 + 1e-12);
            let det = d11 * d22 - a12 * a12;
            if !(det.is_finite() && det > 0.0) {
                lambda *= 10.0;
                continue;
            }
            let s1 = -(d22 * g1 - a12 * g2) / det;
            let s2 = -(d11 * g2 - a12 * g1) / det;
            let xn = [x[0] + s1, x[1] + s2];
            let (rn, jn) = model(xn);
            let cn = cost(&rn);
            if cn.is_finite() && cn <= c {
                let converged = c - cn <= 1e-15 * c.max(1e-300) || (s1.abs() + s2.abs()) < 1e-13;
                x = xn;
                r = rn;
                j = jn;
                c = cn;
                lambda = (lambda / 3.0).max(1e-15);
                improved = true;
                if converged {
                    return Some((x, c));
                }
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    Some((x, c))
}

/// Fit of eq. 13, the dynamic stiffness against normalised displacement:
///
/// $$ K_d(\hat w) = \frac{C_1 \hat w + C_2 \hat w^4}{1 - \hat w^8}, \qquad
///    \hat w = \bar w / w_{sat} \quad (\mathrm{N/m^3}). $$
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eq13Fit {
    /// `C1` (N/m^3).
    pub c1: f64,
    /// `C2` (N/m^3).
    pub c2: f64,
    /// Saturation displacement `w_sat` (m).
    pub w_sat: f64,
    /// RMS of the log10 residuals `log10 K_d(w_n) - log10 K_n` over the fitted levels.
    pub residual: f64,
}

impl Eq13Fit {
    /// Least squares on log axes of eq. 13 to the levels' `K_n` against displacement, the
    /// exponents fixed (1, 4, 8).
    ///
    /// `w_sat` defaults to the last level's displacement (`docs/method.md`, eq. 13). The law is
    /// singular at `w_hat = 1`, so only levels with `0 < w_hat < 1` and `K_n > 0` are fitted
    /// (with the default `w_sat` the last level itself is left out, and so is any level
    /// beyond it: on measured profiles the last level can step back, see
    /// [`ContactCurve::monotone_points`], and the levels before it then lie beyond `w_sat`).
    /// Measured stiffness often levels off near saturation instead of rising as
    /// `1/(1 - w^8)`; leaving those levels out (the default) fits the rest better. The unknowns are `ln C1` and
    /// `ln C2` (so the constants stay positive), started from the asymptotes (`C1` the
    /// smallest `K (1 - w^8)/w`, `C2` the smallest `K (1 - w^8)/w^4` over the levels, both
    /// upper bounds) and refined by Levenberg-Marquardt with the analytic Jacobian.
    ///
    /// `C2` comes out 0 (the minimiser drives `ln C2` to `-inf`) when the levels show no
    /// `w^4` rise before saturation, as on the CAPTIF chip seal whose stiffness levels off.
    ///
    /// Errors: fewer than 2 usable levels, an invalid `w_sat`.
    pub fn fit(curve: &ContactCurve, w_sat: Option<f64>) -> Result<Self, ContactError> {
        let w_sat = saturation("w_sat", w_sat, curve.levels.last().map(|l| l.displacement))?;
        let pts: Vec<(f64, f64)> = curve
            .levels
            .iter()
            .map(|l| (l.displacement / w_sat, l.k_total))
            .filter(|&(w, k)| w > 0.0 && w < 1.0 && k > 0.0 && k.is_finite())
            .collect();
        if pts.len() < 2 {
            return Err(ContactError::FitTooFewPoints {
                equation: 13,
                points: pts.len(),
                needed: 2,
                reason: "levels with 0 < displacement < w_sat and K > 0",
            });
        }
        let lw: Vec<f64> = pts.iter().map(|p| p.0.ln()).collect();
        let target: Vec<f64> = pts
            .iter()
            .map(|&(w, k)| k.ln() + (1.0 - w.powi(8)).ln())
            .collect();
        let a0 = lw
            .iter()
            .zip(&target)
            .map(|(l, t)| t - l)
            .fold(f64::INFINITY, f64::min);
        let b0 = lw
            .iter()
            .zip(&target)
            .map(|(l, t)| t - 4.0 * l)
            .fold(f64::INFINITY, f64::min);
        let model = |x: [f64; 2]| {
            let mut r = Vec::with_capacity(lw.len());
            let mut j = Vec::with_capacity(lw.len());
            for (l, t) in lw.iter().zip(&target) {
                let (u1, u2) = (x[0] + l, x[1] + 4.0 * l);
                let s = log_sum_exp(&[u1, u2]);
                r.push(s - t);
                j.push([(u1 - s).exp(), (u2 - s).exp()]);
            }
            (r, j)
        };
        let (x, cost) = levenberg_marquardt(model, [a0, b0]).ok_or(ContactError::FitFailed {
            equation: 13,
            reason: "non-finite start",
        })?;
        let (c1, c2) = (x[0].exp(), x[1].exp());
        if !(c1.is_finite() && c2.is_finite() && c1 + c2 > 0.0) {
            return Err(ContactError::FitFailed {
                equation: 13,
                reason: "constants not finite",
            });
        }
        Ok(Self {
            c1,
            c2,
            w_sat,
            residual: (cost / pts.len() as f64).sqrt() / std::f64::consts::LN_10,
        })
    }

    /// `K_d` at a displacement (m): 0 at or below 0, `+inf` at or beyond `w_sat`
    /// (saturation), NaN for NaN.
    pub fn eval(&self, displacement: f64) -> f64 {
        let w = displacement / self.w_sat;
        if w <= 0.0 {
            return 0.0;
        }
        if w >= 1.0 {
            return f64::INFINITY;
        }
        (self.c1 * w + self.c2 * w.powi(4)) / (1.0 - w.powi(8))
    }
}

/// Fit of eq. 15, the displacement against normalised pressure:
///
/// $$ \hat w = \left[1 + (C_1 \hat p^{4/7})^{-n} + (C_2 \hat p^{1/4})^{-n}\right]^{-1/n},
///    \qquad \hat w = \bar w/w_{sat},\ \hat p = p/p_{sat},\ n = 8. $$
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eq15Fit {
    /// `C1` (dimensionless).
    pub c1: f64,
    /// `C2` (dimensionless).
    pub c2: f64,
    /// Saturation displacement `w_sat` (m).
    pub w_sat: f64,
    /// Saturation pressure `p_sat` (Pa).
    pub p_sat: f64,
    /// The exponent `n` (8, the paper's).
    pub n: f64,
    /// RMS of the log10 residuals `log10 w(p_n) - log10 w_n` over the fitted levels.
    pub residual: f64,
}

impl Eq15Fit {
    fn log_w(&self, lp: f64) -> f64 {
        log_w15(self.c1.ln(), self.c2.ln(), self.n, lp)
    }

    /// Least squares on log axes of eq. 15 to the levels' displacement against pressure, the
    /// exponents fixed (4/7, 1/4, n = 8).
    ///
    /// `w_sat` and `p_sat` default to the last level's displacement and pressure
    /// (`docs/method.md`, eq. 15). The law
    /// stays below `w_hat = 1`, so only levels with `p > 0` and `0 < w_hat < 1` are fitted.
    /// The unknowns are `ln C1`, `ln C2`, started from the asymptotes (each level bounds
    /// `C1 >= w_hat / p_hat^{4/7}` and `C2 >= w_hat / p_hat^{1/4}`; the start is the largest
    /// of each bound, i.e. the asymptote through the extreme level) and refined by
    /// Levenberg-Marquardt with the analytic Jacobian.
    ///
    /// Errors: fewer than 2 usable levels, an invalid `w_sat` or `p_sat`.
    pub fn fit(
        curve: &ContactCurve,
        w_sat: Option<f64>,
        p_sat: Option<f64>,
    ) -> Result<Self, ContactError> {
        let last = curve.levels.last();
        let w_sat = saturation("w_sat", w_sat, last.map(|l| l.displacement))?;
        let p_sat = saturation("p_sat", p_sat, last.map(|l| l.pressure))?;
        let pts: Vec<(f64, f64)> = curve
            .levels
            .iter()
            .map(|l| ((l.pressure / p_sat).ln(), (l.displacement / w_sat).ln()))
            .filter(|&(lp, lw)| lp.is_finite() && lw.is_finite() && lw < 0.0)
            .collect();
        if pts.len() < 2 {
            return Err(ContactError::FitTooFewPoints {
                equation: 15,
                points: pts.len(),
                needed: 2,
                reason: "levels with pressure > 0 and 0 < displacement < w_sat",
            });
        }
        let a0 = pts
            .iter()
            .map(|&(lp, lw)| lw - 4.0 / 7.0 * lp)
            .fold(f64::NEG_INFINITY, f64::max);
        let b0 = pts
            .iter()
            .map(|&(lp, lw)| lw - 0.25 * lp)
            .fold(f64::NEG_INFINITY, f64::max);
        let n = EQ15_N;
        let model = |x: [f64; 2]| {
            let mut r = Vec::with_capacity(pts.len());
            let mut j = Vec::with_capacity(pts.len());
            for &(lp, lw) in &pts {
                let (e1, e2) = (-n * (x[0] + 4.0 / 7.0 * lp), -n * (x[1] + 0.25 * lp));
                let s = log_sum_exp(&[0.0, e1, e2]);
                r.push(-s / n - lw);
                j.push([(e1 - s).exp(), (e2 - s).exp()]);
            }
            (r, j)
        };
        let (x, cost) = levenberg_marquardt(model, [a0, b0]).ok_or(ContactError::FitFailed {
            equation: 15,
            reason: "non-finite start",
        })?;
        let (c1, c2) = (x[0].exp(), x[1].exp());
        if !(c1.is_finite() && c2.is_finite() && c1 > 0.0 && c2 > 0.0) {
            return Err(ContactError::FitFailed {
                equation: 15,
                reason: "constants not finite and positive",
            });
        }
        // The constants are dimensionless and of order one on a road; one that runs off
        // to a huge value means its branch never reaches the levels: the levels do not
        // determine it, and the number would be noise.
        if c1.max(c2) > EQ15_MAX_CONSTANT || c1.min(c2) < 1.0 / EQ15_MAX_CONSTANT {
            return Err(ContactError::FitFailed {
                equation: 15,
                reason: "a constant ran off beyond 1e12 or below 1e-12: the levels do not determine it",
            });
        }
        Ok(Self {
            c1,
            c2,
            w_sat,
            p_sat,
            n,
            residual: (cost / pts.len() as f64).sqrt() / std::f64::consts::LN_10,
        })
    }

    /// Displacement (m) at a pressure (Pa): 0 at or below 0, NaN for NaN; below `w_sat`.
    pub fn displacement(&self, pressure: f64) -> f64 {
        if pressure.is_nan() {
            return f64::NAN;
        }
        if pressure <= 0.0 {
            return 0.0;
        }
        self.w_sat * self.log_w((pressure / self.p_sat).ln()).exp()
    }

    /// Pressure (Pa) at a displacement (m), the inverse of
    /// [`displacement`](Self::displacement), by bisection on `ln p` to machine precision
    /// (the law is strictly increasing).
    ///
    /// Errors: a negative or non-finite displacement, or one at or beyond `w_sat`
    /// ([`ContactError::BeyondSaturation`]).
    pub fn pressure(&self, displacement: f64) -> Result<f64, ContactError> {
        if !(displacement.is_finite() && displacement >= 0.0) {
            return Err(ContactError::InvalidArgument {
                name: "displacement",
                value: displacement,
                reason: "must be non-negative and finite",
            });
        }
        if displacement == 0.0 {
            return Ok(0.0);
        }
        let t = (displacement / self.w_sat).ln();
        if t >= 0.0 {
            return Err(ContactError::BeyondSaturation {
                displacement,
                w_sat: self.w_sat,
            });
        }
        let (a, b) = (self.c1.ln(), self.c2.ln());
        // below both asymptotes at lo
        let mut lo = ((t - a) * 7.0 / 4.0).min((t - b) * 4.0) - 1.0;
        let mut hi = ((t - a) * 7.0 / 4.0).max((t - b) * 4.0).max(0.0) + 1.0;
        let mut guard = 0;
        while self.log_w(hi) < t {
            hi = 2.0 * hi + 1.0;
            guard += 1;
            if guard > 2000 || !hi.is_finite() {
                return Err(ContactError::BeyondSaturation {
                    displacement,
                    w_sat: self.w_sat,
                });
            }
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.log_w(mid) < t {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok(self.p_sat * (0.5 * (lo + hi)).exp())
    }
}

/// `ln w_hat` of eq. 15 at `ln p_hat`, for `ln C1 = a`, `ln C2 = b`.
fn log_w15(a: f64, b: f64, n: f64, lp: f64) -> f64 {
    -log_sum_exp(&[0.0, -n * (a + 4.0 / 7.0 * lp), -n * (b + 0.25 * lp)]) / n
}

fn saturation(
    name: &'static str,
    given: Option<f64>,
    last: Option<f64>,
) -> Result<f64, ContactError> {
    positive_finite(
        name,
        given.or(last).unwrap_or(f64::NAN),
        "saturation value must be positive and finite (given, or the last level's)",
    )
}
