//! Cleaning of measured profiles: trend removal, resampling by bin averaging and dropout
//! filling (`docs/method.md`, section 1).
//!
//! - [`remove_trend`]: the least-squares line `z = a + b r` is subtracted.
//! - [`resample_bins`]: samples at sorted positions `x_k` are averaged into bins of width
//!   `dx` centred on the grid `x_0 + m dx`; NaN samples are ignored and a bin that holds no
//!   valid sample is a NaN dropout.
//! - [`fill_dropouts`]: each run of NaN samples is replaced by the straight line between its
//!   valid neighbours (a run at an end takes the nearest valid value). The length of a gap is
//!   its number of missing samples times `dx`. A gap longer than
//!   [`DropoutPolicy::max_gap`] or a dropout fraction above
//!   [`DropoutPolicy::max_fraction`] is refused with an error that says where and how much.

use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::{ProfileError, Result};

/// Removes the least-squares straight line from `z` (uniform spacing assumed), in place.
///
/// With fewer than two samples the mean is removed instead (a single sample becomes 0).
pub fn remove_trend(z: &mut [f64]) {
    let n = z.len();
    if n == 0 {
        return;
    }
    if n == 1 {
        z[0] = 0.0;
        return;
    }
    // Centred abscissa r - (n-1)/2 makes the normal equations diagonal.
    let nf = n as f64;
    let xm = (nf - 1.0) / 2.0;
    let mean = z.iter().sum::<f64>() / nf;
    let mut sxz = 0.0;
    let mut sxx = 0.0;
    for (r, &v) in z.iter().enumerate() {
        let x = r as f64 - xm;
        sxz += x * (v - mean);
        sxx += x * x;
    }
    let slope = sxz / sxx;
    for (r, v) in z.iter_mut().enumerate() {
        *v -= mean + slope * (r as f64 - xm);
    }
}

/// Limits on the dropouts that [`fill_dropouts`] may fill (`docs/method.md`, section 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DropoutPolicy {
    /// Longest gap that may be filled by interpolation (m); default 0.01 m (about one stone).
    pub max_gap: f64,
    /// Largest fraction of dropout samples (0..1); default 0.2.
    pub max_fraction: f64,
}

impl Default for DropoutPolicy {
    fn default() -> Self {
        Self {
            max_gap: 0.01,
            max_fraction: 0.2,
        }
    }
}

impl DropoutPolicy {
    fn validate(&self) -> Result<()> {
        if !(self.max_gap.is_finite() && self.max_gap >= 0.0) {
            return Err(ProfileError::InvalidParameter {
                name: "max_gap",
                value: self.max_gap,
                reason: "the longest fillable gap must be finite and non-negative",
            });
        }
        if !(0.0..=1.0).contains(&self.max_fraction) {
            return Err(ProfileError::InvalidParameter {
                name: "max_fraction",
                value: self.max_fraction,
                reason: "the dropout fraction limit must lie in [0, 1]",
            });
        }
        Ok(())
    }
}

/// What [`fill_dropouts`] found and did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DropoutReport {
    /// Fraction of the samples that were dropouts (0..1).
    pub fraction: f64,
    /// Longest gap filled (m): missing samples times `dx`; 0 without dropouts.
    pub longest_gap: f64,
    /// Number of samples filled.
    pub filled: usize,
}

/// Fills NaN dropouts of a uniformly spaced profile in place by linear interpolation between
/// the valid neighbours; a gap at an end takes the nearest valid value.
///
/// Refused (the heights are left untouched): a gap longer than `policy.max_gap`
/// ([`ProfileError::GapTooLong`], with the gap's start `x = r dx` from the first sample and
/// its length), a dropout fraction above `policy.max_fraction`
/// ([`ProfileError::TooManyDropouts`]), infinite heights ([`ProfileError::NonFinite`]) and a
/// profile without any valid sample.
///
/// ```
/// use profile_core::clean::{fill_dropouts, DropoutPolicy};
/// let mut z = vec![0.0, f64::NAN, f64::NAN, 3.0];
/// let rep = fill_dropouts(&mut z, 1e-3, &DropoutPolicy { max_fraction: 0.5, ..Default::default() }).unwrap();
/// assert_eq!(z, vec![0.0, 1.0, 2.0, 3.0]);
/// assert_eq!(rep.filled, 2);
/// ```
pub fn fill_dropouts(z: &mut [f64], dx: f64, policy: &DropoutPolicy) -> Result<DropoutReport> {
    positive_finite("dx", dx, "sample spacing must be positive and finite")?;
    policy.validate()?;
    if let Some(index) = z.iter().position(|v| v.is_infinite()) {
        return Err(ProfileError::NonFinite { index });
    }
    let n = z.len();
    let missing = z.iter().filter(|v| v.is_nan()).count();
    if missing == 0 {
        return Ok(DropoutReport {
            fraction: 0.0,
            longest_gap: 0.0,
            filled: 0,
        });
    }
    let fraction = missing as f64 / n as f64;
    if missing == n {
        return Err(ProfileError::TooManyDropouts {
            fraction,
            limit: policy.max_fraction,
        });
    }
    // Runs of NaN: (first index, length).
    let mut runs = Vec::new();
    let mut r = 0;
    while r < n {
        if z[r].is_nan() {
            let start = r;
            while r < n && z[r].is_nan() {
                r += 1;
            }
            runs.push((start, r - start));
        } else {
            r += 1;
        }
    }
    let mut longest = 0usize;
    for &(start, len) in &runs {
        let length = len as f64 * dx;
        if length > policy.max_gap * (1.0 + 1e-9) {
            return Err(ProfileError::GapTooLong {
                start: start as f64 * dx,
                length,
                limit: policy.max_gap,
            });
        }
        longest = longest.max(len);
    }
    if fraction > policy.max_fraction {
        return Err(ProfileError::TooManyDropouts {
            fraction,
            limit: policy.max_fraction,
        });
    }
    for (start, len) in runs {
        let end = start + len; // first valid sample after the gap, or n
        match (start.checked_sub(1), end < n) {
            (Some(a), true) => {
                let (za, zb) = (z[a], z[end]);
                let span = (end - a) as f64;
                for r in start..end {
                    z[r] = za + (zb - za) * (r - a) as f64 / span;
                }
            }
            (Some(a), false) => {
                let za = z[a];
                z[start..end].fill(za);
            }
            (None, true) => {
                let zb = z[end];
                z[start..end].fill(zb);
            }
            (None, false) => unreachable!("a profile with valid samples has a bounded gap"),
        }
    }
    Ok(DropoutReport {
        fraction,
        longest_gap: longest as f64 * dx,
        filled: missing,
    })
}

/// Averages samples at sorted positions `x` (m) into bins of width `dx` centred on the grid
/// `x[0] + m dx`, `m = 0..=round((x_last - x_0)/dx)`. NaN heights are ignored; a bin without
/// a valid sample is NaN (a dropout for [`fill_dropouts`]). Returns the bin centres and the
/// bin means. Cost one pass, memory linear in the number of bins.
///
/// Refused: mismatched lengths, fewer than two samples, non-finite or decreasing positions,
/// a non-positive `dx`.
///
/// ```
/// use profile_core::clean::resample_bins;
/// let (xc, z) = resample_bins(&[0.0, 0.4, 1.1, 3.0], &[1.0, 3.0, 5.0, 7.0], 1.0).unwrap();
/// assert_eq!(xc, vec![0.0, 1.0, 2.0, 3.0]);
/// assert_eq!(z[0], 2.0); // 0.0 and 0.4 fall in the bin [-0.5, 0.5)
/// assert!(z[2].is_nan()); // empty bin
/// ```
pub fn resample_bins(x: &[f64], z: &[f64], dx: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    if x.len() != z.len() {
        return Err(ProfileError::Invalid(format!(
            "resampling: {} positions but {} heights",
            x.len(),
            z.len()
        )));
    }
    if x.len() < 2 {
        return Err(ProfileError::TooShort {
            samples: x.len(),
            needed: 2,
        });
    }
    positive_finite("dx", dx, "resampling spacing must be positive and finite")?;
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(ProfileError::NonFinite { index });
    }
    if let Some(k) = x.windows(2).position(|w| w[1] < w[0]) {
        return Err(ProfileError::Invalid(format!(
            "resampling: positions decrease at sample {}: {} m after {} m",
            k + 1,
            x[k + 1],
            x[k]
        )));
    }
    let x0 = x[0];
    // Sized from the data before anything is allocated: a wild position asks for as many bins
    // as its distance from the first one (a sum, a count and a centre each).
    let span = ((x[x.len() - 1] - x0) / dx).round() + 1.0;
    let bins = crate::limits::check_budget(
        &format!(
            "resampling {} m of positions at dx = {} m",
            crate::limits::Num(x[x.len() - 1] - x0),
            crate::limits::Num(dx)
        ),
        span,
        20,
        "check the position column (a wild x value) or resample to a coarser --dx",
    )?;
    let mut sum = vec![0.0; bins];
    let mut count = vec![0u32; bins];
    for (&xi, &zi) in x.iter().zip(z) {
        if zi.is_nan() {
            continue;
        }
        let m = (((xi - x0) / dx).round() as usize).min(bins - 1);
        sum[m] += zi;
        count[m] += 1;
    }
    let centres = (0..bins).map(|m| x0 + m as f64 * dx).collect();
    let means = sum
        .iter()
        .zip(&count)
        .map(|(&s, &c)| if c == 0 { f64::NAN } else { s / c as f64 })
        .collect();
    Ok((centres, means))
}

/// The sampling interval of sorted positions `x`: the mean step `(x_last - x_0)/(k - 1)` when
/// every sample lies within a quarter step of that uniform grid (uniform data with rounded
/// positions, such as the CAPTIF files), else the median step. `None` for fewer than two
/// samples or no positive step.
pub fn sampling_interval(x: &[f64]) -> Option<f64> {
    let k = x.len();
    if k < 2 {
        return None;
    }
    let mean = (x[k - 1] - x[0]) / (k - 1) as f64;
    if !(mean.is_finite() && mean > 0.0) {
        return None;
    }
    let on_grid = x
        .iter()
        .enumerate()
        .all(|(i, &xi)| (xi - x[0] - i as f64 * mean).abs() <= 0.25 * mean);
    if on_grid {
        return Some(mean);
    }
    let mut steps: Vec<f64> = x
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|s| *s > 0.0)
        .collect();
    if steps.is_empty() {
        return None;
    }
    steps.sort_by(f64::total_cmp);
    Some(steps[steps.len() / 2])
}
/// The profile coarsened to at least `dx` by the maximum over bins of `floor(dx / p.dx)`
/// samples (the peak tips, which make the contacts, are kept; a last partial bin is
/// dropped); the profile itself when it is already as coarse.
pub fn coarsen_max(p: &crate::Profile, dx: f64) -> crate::Profile {
    let f = (dx / p.dx * (1.0 + 1e-9)).floor();
    if f.is_nan() || f <= 1.0 {
        return p.clone();
    }
    let f = f as usize;
    let z =
        p.z.chunks_exact(f)
            .map(|c| c.iter().copied().fold(f64::NEG_INFINITY, f64::max))
            .collect();
    crate::Profile {
        dx: p.dx * f as f64,
        z,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn fills_interior_linearly_and_ends_flat() {
        let nan = f64::NAN;
        let mut z = vec![nan, 1.0, nan, nan, nan, 5.0, nan];
        let pol = DropoutPolicy {
            max_gap: 1.0,
            max_fraction: 1.0,
        };
        let rep = fill_dropouts(&mut z, 0.1, &pol).unwrap();
        assert_eq!(z, vec![1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 5.0]);
        assert_eq!(rep.filled, 5);
        assert!((rep.fraction - 5.0 / 7.0).abs() < 1e-15);
        assert!((rep.longest_gap - 0.3).abs() < 1e-12);
    }

    #[test]
    fn refuses_long_gap_and_too_many() {
        let nan = f64::NAN;
        let mut z = vec![0.0; 100];
        for v in &mut z[40..52] {
            *v = nan;
        }
        // 12 samples at 1 mm: 12 mm > 10 mm, starting at x = 40 mm.
        match fill_dropouts(&mut z, 1e-3, &DropoutPolicy::default()) {
            Err(ProfileError::GapTooLong {
                start,
                length,
                limit,
            }) => {
                assert!((start - 0.040).abs() < 1e-12);
                assert!((length - 0.012).abs() < 1e-12);
                assert_eq!(limit, 0.01);
            }
            other => panic!("expected GapTooLong, got {other:?}"),
        }
        assert!(z[45].is_nan(), "untouched on error");
        // 25 isolated dropouts out of 100: fraction 0.25 > 0.2.
        let mut z: Vec<f64> = (0..100)
            .map(|r| if r % 4 == 0 { nan } else { 1.0 })
            .collect();
        match fill_dropouts(&mut z, 1e-3, &DropoutPolicy::default()) {
            Err(ProfileError::TooManyDropouts { fraction, .. }) => assert_eq!(fraction, 0.25),
            other => panic!("expected TooManyDropouts, got {other:?}"),
        }
        let mut z = vec![nan; 3];
        assert!(fill_dropouts(&mut z, 1e-3, &DropoutPolicy::default()).is_err());
    }

    #[test]
    fn bins_average_and_mark_empty() {
        // Binary fractions, so that every ratio x/dx is exact.
        let x = [0.0, 0.125, 0.25, 0.4375, 0.5, 1.125];
        let z = [1.0, f64::NAN, 3.0, 5.0, 7.0, 9.0];
        let (xc, zb) = resample_bins(&x, &z, 0.25).unwrap();
        // 1.125 / 0.25 = 4.5 rounds to bin 5: six bins centred 0, 0.25, ..., 1.25.
        assert_eq!(xc, vec![0.0, 0.25, 0.5, 0.75, 1.0, 1.25]);
        assert_eq!(zb[0], 1.0); // 0.125 is NaN, ignored
        assert_eq!(zb[1], 3.0);
        assert_eq!(zb[2], 6.0); // 0.4375 and 0.5
        assert!(zb[3].is_nan() && zb[4].is_nan());
        assert_eq!(zb[5], 9.0);
        assert!(resample_bins(&[0.0, 1.0, 0.5], &[0.0; 3], 0.1).is_err());
    }

    #[test]
    fn interval_of_rounded_uniform_grid_is_the_mean_step() {
        // 0.0375 mm grid rounded to 1 um, as in the CAPTIF files.
        let x: Vec<f64> = (0..1000)
            .map(|k| (k as f64 * 37.5).round() / 1000.0)
            .collect();
        let dx = sampling_interval(&x).unwrap();
        assert!((dx - 0.0375).abs() < 1e-6);
        let (_, z) = resample_bins(&x, &vec![1.0; 1000], dx).unwrap();
        assert_eq!(z.len(), 1000);
        assert!(z.iter().all(|v| *v == 1.0));
        // A missing row makes the data non-uniform: median step, one empty bin.
        let x = [0.0, 1.0, 2.0, 4.0, 5.0, 6.0];
        assert_eq!(sampling_interval(&x), Some(1.0));
    }

    use super::*;

    #[test]
    fn coarsen_max_keeps_the_tips_of_whole_bins() {
        let p = crate::Profile {
            dx: 1e-4,
            z: vec![1.0, 3.0, 2.0, -1.0, 5.0, 0.0, 7.0],
        };
        // 2.5e-4 m holds two samples: bins [1, 3], [2, -1], [5, 0]; the partial [7] dropped
        let c = coarsen_max(&p, 2.5e-4);
        assert_eq!(c.z, vec![3.0, 2.0, 5.0]);
        assert!((c.dx - 2e-4).abs() < 1e-18);
        // a spacing finer than the profile's leaves it as it is
        assert_eq!(coarsen_max(&p, 0.5e-4), p);
        assert_eq!(coarsen_max(&p, f64::NAN), p);
    }

    #[test]
    fn removes_an_exact_line() {
        let mut z: Vec<f64> = (0..101).map(|r| 0.3 + 2e-4 * r as f64).collect();
        remove_trend(&mut z);
        assert!(z.iter().all(|v| v.abs() < 1e-12));
    }

    #[test]
    fn keeps_a_zero_mean_symmetric_signal() {
        // cos is orthogonal to the line on a symmetric grid: unchanged.
        let n = 201;
        let z0: Vec<f64> = (0..n)
            .map(|r| (2.0 * std::f64::consts::PI * (r as f64 - 100.0) / 50.0).cos())
            .collect();
        let mean = z0.iter().sum::<f64>() / n as f64;
        let mut z = z0.clone();
        remove_trend(&mut z);
        for (a, b) in z.iter().zip(&z0) {
            assert!((a - (b - mean)).abs() < 1e-12);
        }
    }
}
