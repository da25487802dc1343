//! # ISO 13473-1 mean profile depth (MPD) and the texture spectrum
//!
//! The chain of ISO 13473-1:2019 for a measured profile `z(x)` (dropouts as `NaN`), each step
//! a field of [`MpdParams`]. The arithmetic is done in millimetres, the standard's unit; the
//! inputs and the [`MpdResult`] are in metres.
//!
//! 1. **Reference plates** (stationary laser profilometers, [`PlateParams`]): after carrying
//!    the last valid height over dropouts, heights above `threshold` are plate. The analysed
//!    range starts at the position of the last plate/non-plate change in the first half of
//!    the samples plus `margin`, and ends before the first change in the second half minus
//!    `margin`; positions are then measured from the start.
//! 2. **Dropouts**: flagged, then filled by linear interpolation in `x`; runs at either end
//!    take the nearest valid value. A segment whose raw samples are more than
//!    [`MpdParams::dropout_limit`] dropouts is invalid.
//! 3. **Resampling** to [`MpdParams::resample_spacing`] `Δ` by bin averaging: sample `x`
//!    joins group `g = ceil(x / Δ)` (a sample at `x = 0` joins group 1), the group's height
//!    is the mean of its samples and its position `g Δ`. Data already sampled at `Δ` or
//!    coarser are used as they are (at their own spacing, at most
//!    [`MpdParams::max_spacing`]).
//! 4. **Spikes**: with the threshold `α \bar{Δ}` (mean resampled spacing), wherever
//!    `|z_{i+1} - z_i| >= α \bar{Δ}` both samples are spikes; they are set to dropouts and
//!    filled as in step 2. A segment with more than [`MpdParams::spike_limit`] spikes is
//!    invalid.
//! 5. **High-pass** (continuous profiles, [`SlopeSuppression::HighPass`]): 2nd-order
//!    Butterworth of cut-off wavelength 174.2 mm, zero phase.
//! 6. **Low-pass**: 2nd-order Butterworth, cut-off wavelength 2.4 mm, applied forward and
//!    backward with odd extension and steady-state initial conditions (scipy's `filtfilt`
//!    conventions, see [`filter`]).
//! 7. **Segments** `(k L, (k+1) L]` with `L` = [`MpdParams::segment_length`] (the first one
//!    closed at 0); bins holding fewer than [`MpdParams::min_segment_fill`] of the nominal
//!    `L / Δ` samples are not segments (the trailing partial one). Per segment (spot
//!    measurements, [`SlopeSuppression::LineFit`]) the least-squares line is removed. With
//!    `m` samples split at `h = floor(m/2)`, the mean segment depth is
//!
//! $$ \mathrm{MSD} = \tfrac12\left(\max_{i \lt h} z_i + \max_{i\ge h} z_i\right) - \frac1m\sum_i z_i $$
//!
//! 8. MPD is the mean of the valid segments' MSD, the estimated texture depth
//!
//! $$ \mathrm{ETD} = 0.2\ \mathrm{mm} + 0.8\ \mathrm{MPD}, $$
//!
//!    and `msd_std` the *sample* standard deviation (divisor `n - 1`) of the valid MSD.
//!
//! The texture spectrum ([`MpdResult::third_octave`]) is the one-third-octave band spectrum
//! (ISO 13473-4 style, [`crate::spectrum`]) of the resampled, dropout- and spike-corrected
//! profile with its least-squares line removed, before the filters, in bands of centre
//! wavelength 2 mm to 500 mm where the record resolves them, level re 1e-6 m.
//!
//! ## Presets
//! [`MpdParams::iso`] (the default) follows ISO 13473-1:2019: `α = 3`, high-pass slope
//! suppression for continuous profiles, no rounding. [`MpdParams::captif`] reproduces the
//! open implementation of the CAPTIF Road Research Centre (captif-slp) for its stationary
//! laser profilometer: plates on, `α = 6`, per-segment line fit, group means and corrected
//! heights rounded to 1e-6 mm, input snapped to the 1e-3 mm of the `.dat` files. On
//! `20211011_aylesbury_dec_station_0.dat` it gives the published MPD 3.2777511 mm (test
//! `texture::captif_published_mpd`).

pub mod filter;

use serde::{Deserialize, Serialize};

use crate::error::{POSITIVE_FINITE, positive_finite};
use crate::spectrum::{self, WavelengthBand};
use crate::{Profile, ProfileError, Result};

/// Reference-plate detection of stationary laser profilometers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlateParams {
    /// Heights above this are plate (m). CAPTIF: 0.030.
    pub threshold: f64,
    /// Distance kept clear of each plate edge (m). CAPTIF: 0.002.
    pub margin: f64,
}

impl Default for PlateParams {
    fn default() -> Self {
        Self {
            threshold: 0.030,
            margin: 0.002,
        }
    }
}

/// How the profile's slope (unevenness) is suppressed before MSD.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlopeSuppression {
    /// Least-squares line removed per segment (spot measurements).
    LineFit,
    /// 2nd-order Butterworth high-pass on the whole profile (continuous profiles), cut-off
    /// wavelength in metres (ISO 13473-1:2019: 0.1742 m).
    HighPass {
        /// Cut-off wavelength (m).
        cutoff: f64,
    },
}

/// Parameters of the MPD chain (module documentation); lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MpdParams {
    /// Reference-plate detection and trimming; `None` analyses the whole profile.
    pub plates: Option<PlateParams>,
    /// Largest fraction of dropouts among a segment's raw samples (0.10).
    pub dropout_limit: f64,
    /// Resampling spacing `Δ` (m), 0.5 mm.
    pub resample_spacing: f64,
    /// Coarsest input spacing accepted (m), 1 mm.
    pub max_spacing: f64,
    /// Spike threshold factor `α` (threshold `α Δ`): 3 in the standard, 6 in CAPTIF's
    /// processing.
    pub spike_alpha: f64,
    /// Largest fraction of spikes among a segment's resampled samples (0.05).
    pub spike_limit: f64,
    /// Low-pass cut-off wavelength (m), 2.4 mm; `None` for no low-pass.
    pub low_pass: Option<f64>,
    /// Odd-extension length of the zero-phase filters (samples): 9, scipy's default
    /// `3 (2 n_sections + 1)` for one 2nd-order section.
    pub filter_pad: usize,
    /// Slope suppression.
    pub slope: SlopeSuppression,
    /// Segment length `L` (m), 100 mm.
    pub segment_length: f64,
    /// Least fraction of the nominal `L / Δ` samples a bin must hold to be a segment (0.9).
    pub min_segment_fill: f64,
    /// MSD from two half-segment peaks (true, the standard) or one peak (false).
    pub divide_segment: bool,
    /// Decimals of a millimetre to which group means, the spike threshold and line-corrected
    /// heights are rounded (ties to even); `None` for no rounding. CAPTIF: 6.
    pub round_decimals_mm: Option<i32>,
    /// Decimals of a millimetre to which input positions and heights are snapped first
    /// (recovers the exact numbers of a text file after its conversion to metres); `None`
    /// leaves them. CAPTIF: 3, the resolution of its `.dat` files.
    pub input_decimals_mm: Option<i32>,
}

impl Default for MpdParams {
    fn default() -> Self {
        Self::iso()
    }
}

impl MpdParams {
    /// ISO 13473-1:2019 for continuous profiles: no plates, dropout limit 10 %, 0.5 mm bin
    /// averaging, `α = 3`, spike limit 5 %, 2.4 mm low-pass, 174.2 mm high-pass, 100 mm
    /// segments (90 % fill), two half-segment peaks, no rounding.
    pub fn iso() -> Self {
        Self {
            plates: None,
            dropout_limit: 0.10,
            resample_spacing: 0.5e-3,
            max_spacing: 1e-3,
            spike_alpha: 3.0,
            spike_limit: 0.05,
            low_pass: Some(2.4e-3),
            filter_pad: 9,
            slope: SlopeSuppression::HighPass { cutoff: 0.1742 },
            segment_length: 0.1,
            min_segment_fill: 0.9,
            divide_segment: true,
            round_decimals_mm: None,
            input_decimals_mm: None,
        }
    }

    /// The conventions of CAPTIF's open implementation (captif-slp) for its stationary laser
    /// profilometer: [`MpdParams::iso`] with plates (30 mm, 2 mm), `α = 6`, per-segment line
    /// fit, rounding to 1e-6 mm and input snapped to 1e-3 mm.
    pub fn captif() -> Self {
        Self {
            plates: Some(PlateParams::default()),
            spike_alpha: 6.0,
            slope: SlopeSuppression::LineFit,
            round_decimals_mm: Some(6),
            input_decimals_mm: Some(3),
            ..Self::iso()
        }
    }

    fn check(&self) -> Result<()> {
        let pos = |name: &'static str, v: f64| positive_finite(name, v, POSITIVE_FINITE);
        let frac = |name: &'static str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(ProfileError::InvalidParameter {
                    name,
                    value: v,
                    reason: "must be a fraction in [0, 1]",
                })
            }
        };
        pos("resample_spacing", self.resample_spacing)?;
        pos("max_spacing", self.max_spacing)?;
        pos("spike_alpha", self.spike_alpha)?;
        pos("segment_length", self.segment_length)?;
        // Plausible lengths before any count is derived from them.
        use crate::limits::{MAX_ANALYSIS_LENGTH, check_range, check_spacing};
        check_spacing("resample_spacing", self.resample_spacing)?;
        check_spacing("max_spacing", self.max_spacing)?;
        check_range(
            "segment_length",
            self.segment_length,
            4.0 * self.resample_spacing,
            MAX_ANALYSIS_LENGTH,
            "m",
        )?;
        for (name, c) in [
            ("low_pass", self.low_pass),
            (
                "high_pass",
                match self.slope {
                    SlopeSuppression::HighPass { cutoff } => Some(cutoff),
                    _ => None,
                },
            ),
        ] {
            if let Some(c) = c {
                check_range(
                    name,
                    c,
                    crate::limits::MIN_SPACING,
                    MAX_ANALYSIS_LENGTH,
                    "m",
                )?;
            }
        }
        frac("dropout_limit", self.dropout_limit)?;
        frac("spike_limit", self.spike_limit)?;
        frac("min_segment_fill", self.min_segment_fill)?;
        if let Some(c) = self.low_pass {
            pos("low_pass", c)?;
        }
        if let SlopeSuppression::HighPass { cutoff } = self.slope {
            pos("high_pass", cutoff)?;
        }
        if let Some(p) = self.plates {
            if !p.threshold.is_finite() {
                return Err(ProfileError::InvalidParameter {
                    name: "plate threshold",
                    value: p.threshold,
                    reason: "must be finite",
                });
            }
            pos("plate margin", p.margin + f64::MIN_POSITIVE)?;
        }
        for (name, d) in [
            ("round_decimals_mm", self.round_decimals_mm),
            ("input_decimals_mm", self.input_decimals_mm),
        ] {
            if d.is_some_and(|d| !(0..=12).contains(&d)) {
                return Err(ProfileError::InvalidParameter {
                    name,
                    value: d.unwrap_or(0) as f64,
                    reason: "must be 0 to 12 decimals",
                });
            }
        }
        Ok(())
    }
}

/// One segment's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentMsd {
    /// Segment number `k`: the segment covers `(k L, (k+1) L]` of the analysed range.
    pub index: usize,
    /// Start `k L` of the segment (m), from the start of the analysed range.
    pub start: f64,
    /// Mean segment depth (m).
    pub msd: f64,
    /// Whether the segment counts towards MPD.
    pub valid: bool,
    /// Why it does not (dropouts or spikes over their limits).
    pub reason: Option<String>,
}

/// Result of [`mean_profile_depth`]; SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MpdResult {
    /// Mean profile depth (m): mean MSD of the valid segments.
    pub mpd: f64,
    /// Estimated texture depth `0.2 mm + 0.8 MPD` (m).
    pub etd: f64,
    /// Sample standard deviation (divisor `n - 1`) of the valid segments' MSD (m); 0 with a
    /// single valid segment.
    pub msd_std: f64,
    /// Number of valid segments.
    pub valid_segments: usize,
    /// Number of segments (bins with at least the minimum fill).
    pub total_segments: usize,
    /// Every segment.
    pub segments: Vec<SegmentMsd>,
    /// One-third-octave texture spectrum, longest wavelength first (m, dB re 1e-6 m).
    pub third_octave: Vec<WavelengthBand>,
    /// Analysed range in the input's coordinates (m): after plate trimming.
    #[serde(skip)]
    pub range: (f64, f64),
    /// Spacing of the resampled profile (m).
    #[serde(skip)]
    pub spacing: f64,
}

/// Rounds to `d` decimals with ties to even (numpy's `round`).
fn round_dec(v: f64, d: Option<i32>) -> f64 {
    match d {
        Some(d) => {
            let s = 10f64.powi(d);
            (v * s).round_ties_even() / s
        }
        None => v,
    }
}

/// Metres to millimetres; with `decimals`, snapped to that many decimals of a millimetre so
/// that `0.037e-3 m` gives exactly the double nearest to `0.037`.
fn to_mm(v: f64, decimals: Option<i32>) -> f64 {
    match decimals {
        Some(d) => {
            let s = 10f64.powi(d);
            (v * 1e3 * s).round() / s
        }
        None => v * 1e3,
    }
}

/// A parameter in millimetres, snapped to 1e-9 mm (parameters are decimal numbers).
fn par_mm(v: f64) -> f64 {
    (v * 1e12).round() / 1e9
}

/// Fills `NaN` in `z` in place: end runs take the nearest valid value, interior runs are
/// interpolated linearly in `x`. Needs one valid value.
fn fill_dropouts(x: &[f64], z: &mut [f64]) -> Result<()> {
    // Nothing to fill (the common case), found by a pass without branches.
    if !z.is_empty() && !z.iter().fold(false, |any, v| any | v.is_nan()) {
        return Ok(());
    }
    let n = z.len();
    let Some(first) = z.iter().position(|v| !v.is_nan()) else {
        return Err(ProfileError::Invalid(
            "every sample of the analysed range is a dropout".into(),
        ));
    };
    let last = (0..n).rev().find(|&i| !z[i].is_nan()).unwrap_or(first);
    let (zf, zl) = (z[first], z[last]);
    z[..first].iter_mut().for_each(|v| *v = zf);
    z[last + 1..].iter_mut().for_each(|v| *v = zl);
    let mut prev = first;
    for i in first + 1..=last {
        if z[i].is_nan() {
            continue;
        }
        if i > prev + 1 {
            let (x0, x1, y0, y1) = (x[prev], x[i], z[prev], z[i]);
            let slope = (y1 - y0) / (x1 - x0);
            for j in prev + 1..i {
                z[j] = if x1 > x0 {
                    slope * (x[j] - x0) + y0
                } else {
                    y0
                };
            }
        }
        prev = i;
    }
    Ok(())
}

/// Removes the least-squares line `z ~ p0 x + p1` from `z` in place.
fn remove_line(x: &[f64], z: &mut [f64], round: Option<i32>) {
    let n = x.len() as f64;
    if x.len() < 2 {
        return;
    }
    let mx = x.iter().sum::<f64>() / n;
    let mz = z.iter().sum::<f64>() / n;
    let (mut sxx, mut sxz) = (0.0, 0.0);
    for (a, b) in x.iter().zip(z.iter()) {
        sxx += (a - mx) * (a - mx);
        sxz += (a - mx) * (b - mz);
    }
    let p0 = if sxx > 0.0 { sxz / sxx } else { 0.0 };
    let p1 = mz - p0 * mx;
    for (a, b) in x.iter().zip(z.iter_mut()) {
        *b = round_dec(*b - (a * p0 + p1), round);
    }
}

/// MPD of a measured profile: positions `x` (m, non-decreasing) and heights `z` (m, `NaN` =
/// dropout), e.g. a [`crate::read::captif::RawProfile`] untrimmed. See the module
/// documentation for the chain.
///
/// Errors: mismatched or too short input, non-finite or decreasing positions, input spacing
/// coarser than [`MpdParams::max_spacing`], bad parameters, and no valid segment.
pub fn mean_profile_depth(x: &[f64], z: &[f64], params: &MpdParams) -> Result<MpdResult> {
    params.check()?;
    if x.len() != z.len() {
        return Err(ProfileError::Invalid(format!(
            "{} positions but {} heights",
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
    if let Some(index) = x.iter().position(|v| !v.is_finite()) {
        return Err(ProfileError::NonFinite { index });
    }
    if let Some(index) = z.iter().position(|v| v.is_infinite()) {
        return Err(ProfileError::NonFinite { index });
    }
    if let Some(i) = (1..x.len()).find(|&i| x[i] < x[i - 1]) {
        return Err(ProfileError::Invalid(format!(
            "positions decrease at sample {i}: {} m after {} m",
            x[i],
            x[i - 1]
        )));
    }
    let dec_in = params.input_decimals_mm;
    let xs: Vec<f64> = x.iter().map(|&v| to_mm(v, dec_in)).collect();
    let zs: Vec<f64> = z
        .iter()
        .map(|&v| if v.is_nan() { v } else { to_mm(v, dec_in) })
        .collect();
    mpd_mm(xs, zs, params)
}

/// The chain on positions and heights in millimetres: one function a step of the module
/// documentation.
fn mpd_mm(xs: Vec<f64>, zs: Vec<f64>, params: &MpdParams) -> Result<MpdResult> {
    // 1. Plates.
    let (xs, mut zs, origin) = match params.plates {
        Some(p) => remove_plates(xs, zs, p)?,
        None => (xs, zs, 0.0),
    };
    let n = xs.len();
    let range = ((xs[0] + origin) * 1e-3, (xs[n - 1] + origin) * 1e-3);
    let seg_mm = par_mm(params.segment_length);
    if xs[n - 1] - xs[0] < params.min_segment_fill * seg_mm - par_mm(params.resample_spacing) {
        return Err(ProfileError::Invalid(format!(
            "the analysed profile is {:.3} mm long, shorter than {:.0} % of one {seg_mm} mm segment",
            xs[n - 1] - xs[0],
            100.0 * params.min_segment_fill
        )));
    }
    // 2. Dropouts.
    let dropout: Vec<bool> = zs.iter().map(|v| v.is_nan()).collect();
    fill_dropouts(&xs, &mut zs)?;
    // 3. Resampling.
    let (rx, mut rz, spacing) = resample(&xs, &zs, params)?;
    // 4. Spikes.
    let spike = suppress_spikes(&rx, &mut rz, params)?;
    // Spectrum of the corrected profile (metres), line removed.
    let third_octave = {
        let mut zm: Vec<f64> = rz.iter().map(|v| v * 1e-3).collect();
        remove_line(&rx, &mut zm, None);
        spectrum::third_octave_wavelengths(&zm, spacing * 1e-3, 1e-6, 2e-3, 0.5)
    };
    // 5-6. Filters.
    let rz = filter_profile(rz, spacing, params)?;
    // 7. Segments.
    let segments = segment_msd(&xs, &dropout, &rx, &rz, &spike, spacing, params)?;
    summarise_segments(segments, third_octave, range, spacing * 1e-3)
}

/// Step 1: the profile between the reference plates (heights above `threshold`), `margin`
/// inside them, its positions from the first plate's edge; and that edge (mm).
fn remove_plates(xs: Vec<f64>, zs: Vec<f64>, p: PlateParams) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let thr = par_mm(p.threshold);
    let margin = par_mm(p.margin);
    let n = zs.len();
    let mut carried = f64::NAN;
    let plate: Vec<bool> = zs
        .iter()
        .map(|&v| {
            if !v.is_nan() {
                carried = v;
            }
            carried > thr
        })
        .collect();
    let mid = n.div_ceil(2);
    let change = |i: usize| i > 0 && plate[i] != plate[i - 1];
    let start = (0..mid).rev().find(|&i| change(i)).map(|i| xs[i] + margin);
    let end = (mid..n).find(|&i| change(i)).map(|i| xs[i] - margin);
    let mut keep: Vec<bool> = vec![true; n];
    if let Some(e) = end {
        keep.iter_mut().zip(&xs).for_each(|(k, &xv)| *k &= xv < e);
    }
    if let Some(s) = start {
        keep.iter_mut().zip(&xs).for_each(|(k, &xv)| *k &= xv >= s);
    }
    let mut nx = Vec::new();
    let mut nz = Vec::new();
    for i in 0..n {
        if keep[i] {
            nx.push(xs[i] - start.unwrap_or(0.0));
            nz.push(zs[i]);
        }
    }
    if nx.len() < 2 {
        return Err(ProfileError::Invalid(
            "fewer than two samples between the reference plates".into(),
        ));
    }
    Ok((nx, nz, start.unwrap_or(0.0)))
}

/// Step 3: the profile resampled to `resample_spacing` by the mean of each bin when it is
/// finer; the positions, heights and spacing (mm).
fn resample(xs: &[f64], zs: &[f64], params: &MpdParams) -> Result<(Vec<f64>, Vec<f64>, f64)> {
    let round = params.round_decimals_mm;
    let n = xs.len();
    let target = par_mm(params.resample_spacing);
    let data_spacing = (xs[n - 1] - xs[0]) / (n - 1) as f64;
    if data_spacing > par_mm(params.max_spacing) * (1.0 + 1e-9) {
        return Err(ProfileError::InvalidParameter {
            name: "profile spacing",
            value: data_spacing * 1e-3,
            reason: "coarser than the largest spacing accepted for MPD (max_spacing)",
        });
    }
    let (rx, rz, spacing) = if data_spacing >= target * (1.0 - 1e-9) {
        (xs.to_vec(), zs.to_vec(), data_spacing)
    } else {
        let group = |x: f64| ceil_quotient(x, target);
        // The groups are distinct integers from the first to the last.
        let count = ((group(xs[n - 1]) - group(xs[0])).min(n as f64) as usize + 1).min(n);
        let mut rx = Vec::with_capacity(count);
        let mut rz = Vec::with_capacity(count);
        let mut i = 0;
        // the group of sample `i`, each sample's found once
        let mut next = group(xs[0]);
        while i < n {
            let mut g = next;
            if i == 0 && g == 0.0 {
                g = 1.0;
            }
            let mut j = i + 1;
            while j < n {
                next = group(xs[j]);
                if next != g {
                    break;
                }
                j += 1;
            }
            let mean = zs[i..j].iter().sum::<f64>() / (j - i) as f64;
            rx.push(g * target);
            rz.push(round_dec(mean, round));
            i = j;
        }
        (rx, rz, target)
    };
    let m = rx.len();
    if m < 3 {
        return Err(ProfileError::TooShort {
            samples: m,
            needed: 3,
        });
    }
    Ok((rx, rz, spacing))
}

/// `ceil(x / d)`, equal bit for bit to `f64::ceil`: a quotient `v` in
/// `(0, 2^52)` is rounded to the nearest integer `r` by adding and subtracting `2^52` (exact
/// there, where the doubles near `2^52` are the integers), and `ceil(v)` is `r + 1` when
/// `r < v`, else `r`; other quotients (zero, negative, integral above `2^52`, non-finite) go
/// through `f64::ceil`. No library call per sample on targets without a rounding instruction.
#[inline]
fn ceil_quotient(x: f64, d: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let v = x / d;
    if v > 0.0 && v < TWO_52 {
        let r = (v + TWO_52) - TWO_52;
        if r < v { r + 1.0 } else { r }
    } else {
        v.ceil()
    }
}

/// Step 4: samples next to a jump of at least `spike_alpha` times the mean step replaced by
/// interpolation; which samples were spikes.
fn suppress_spikes(rx: &[f64], rz: &mut [f64], params: &MpdParams) -> Result<Vec<bool>> {
    let round = params.round_decimals_mm;
    let m = rx.len();
    let mean_step = (rx[m - 1] - rx[0]) / (m - 1) as f64;
    let threshold = round_dec(params.spike_alpha * mean_step, round);
    let jump: Vec<bool> = (0..m - 1)
        .map(|i| (rz[i + 1] - rz[i]).abs() >= threshold)
        .collect();
    let spike: Vec<bool> = (0..m)
        .map(|i| (i > 0 && jump[i - 1]) || (i < m - 1 && jump[i]))
        .collect();
    if spike.iter().any(|&s| s) {
        for i in 0..m {
            if spike[i] {
                rz[i] = f64::NAN;
            }
        }
        fill_dropouts(rx, rz)?;
    }
    Ok(spike)
}

/// Steps 5-6: the high-pass slope suppression and the low-pass filter, when asked for.
fn filter_profile(mut rz: Vec<f64>, spacing: f64, params: &MpdParams) -> Result<Vec<f64>> {
    if let SlopeSuppression::HighPass { cutoff } = params.slope {
        let f = filter::butter2(filter::Kind::High, par_mm(cutoff), spacing)?;
        rz = f.filtfilt(&rz, params.filter_pad)?;
    }
    if let Some(c) = params.low_pass {
        let f = filter::butter2(filter::Kind::Low, par_mm(c), spacing)?;
        rz = f.filtfilt(&rz, params.filter_pad)?;
    }
    Ok(rz)
}

/// Step 7: the mean segment depth of each segment of `segment_length` (mm) with enough
/// samples, and whether its dropouts and spikes leave it valid.
fn segment_msd(
    xs: &[f64],
    dropout: &[bool],
    rx: &[f64],
    rz: &[f64],
    spike: &[bool],
    spacing: f64,
    params: &MpdParams,
) -> Result<Vec<SegmentMsd>> {
    let round = params.round_decimals_mm;
    let (n, m) = (xs.len(), rx.len());
    let seg = par_mm(params.segment_length);
    let xmax = xs[n - 1];
    let n_edges = ((xmax + seg) / seg).ceil().max(1.0) as usize;
    let nbins = n_edges.saturating_sub(1);
    let raw = segment_runs(xs, seg, nbins);
    let mut resampled = segment_runs(rx, seg, nbins).into_iter().peekable();
    let nominal = seg / spacing;
    let mut segments = Vec::new();
    for (k, raw_run) in raw {
        while resampled.next_if(|(j, _)| *j < k).is_some() {}
        let idx = match resampled.peek() {
            Some((j, run)) if *j == k => run.clone(),
            _ => 0..0,
        };
        if (idx.len() as f64 / nominal) < params.min_segment_fill {
            continue;
        }
        let raw_count = raw_run.len();
        let raw_drop = dropout[raw_run].iter().filter(|&&d| d).count();
        let line_fitted;
        let sz: &[f64] = if params.slope == SlopeSuppression::LineFit {
            let mut z = rz[idx.clone()].to_vec();
            remove_line(&rx[idx.clone()], &mut z, round);
            line_fitted = z;
            &line_fitted
        } else {
            &rz[idx.clone()]
        };
        let cnt = sz.len();
        let mean = sz.iter().sum::<f64>() / cnt as f64;
        let maxf = |s: &[f64]| s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let msd = if params.divide_segment && cnt >= 2 {
            let h = cnt / 2;
            (maxf(&sz[..h]) + maxf(&sz[h..])) / 2.0 - mean
        } else {
            maxf(sz) - mean
        };
        let drop_ratio = raw_drop as f64 / raw_count as f64;
        let spike_ratio = spike[idx].iter().filter(|&&s| s).count() as f64 / cnt as f64;
        let mut reasons = Vec::new();
        if drop_ratio > params.dropout_limit {
            reasons.push(format!(
                "dropouts {:.1} % > {:.1} %",
                100.0 * drop_ratio,
                100.0 * params.dropout_limit
            ));
        }
        if spike_ratio > params.spike_limit {
            reasons.push(format!(
                "spikes {:.1} % > {:.1} %",
                100.0 * spike_ratio,
                100.0 * params.spike_limit
            ));
        }
        segments.push(SegmentMsd {
            index: k,
            start: k as f64 * seg * 1e-3,
            msd: msd * 1e-3,
            valid: reasons.is_empty(),
            reason: (!reasons.is_empty()).then(|| reasons.join("; ")),
        });
    }
    if segments.is_empty() {
        return Err(ProfileError::TooShort {
            samples: m,
            needed: (nominal * params.min_segment_fill).ceil() as usize,
        });
    }
    Ok(segments)
}

/// The samples of each segment `(k L, (k+1) L]` (the first closed at 0) among the
/// non-decreasing positions `v` (mm): `(k, first..end)` for every segment `k < nbins` that
/// holds samples, in order of `k`. A position's segment is the least `k` with
/// `v <= (k+1) L`, the product `(k+1) L` rounded as computed, so that a position on an edge
/// belongs to the segment that ends there; negative positions belong to none. One search per
/// segment (galloping from its first sample), since the samples of a segment are
/// consecutive.
fn segment_runs(v: &[f64], seg: f64, nbins: usize) -> Vec<(usize, std::ops::Range<usize>)> {
    let segment_of = |v: f64| -> usize {
        let mut k = if v <= seg {
            0
        } else {
            ((v / seg).ceil() as usize).saturating_sub(1)
        };
        // Correct the quotient's rounding: k L < v <= (k+1) L.
        while k > 0 && v <= k as f64 * seg {
            k -= 1;
        }
        while v > (k + 1) as f64 * seg {
            k += 1;
        }
        k
    };
    let mut runs = Vec::new();
    let mut i = v.partition_point(|&x| x < 0.0);
    while i < v.len() {
        let k = segment_of(v[i]);
        if k >= nbins {
            break;
        }
        let end = (k + 1) as f64 * seg;
        // Galloping from i (v[i] <= end): the run's end is found among the next samples, not
        // by a search over the whole rest.
        let (mut lo, mut step) = (i, 1);
        let hi = loop {
            let h = lo + step;
            if h >= v.len() {
                break v.len();
            }
            if v[h] > end {
                break h;
            }
            lo = h;
            step *= 2;
        };
        let j = lo + 1 + v[lo + 1..hi].partition_point(|&x| x <= end);
        runs.push((k, i..j));
        i = j;
    }
    runs
}

/// MPD, ETD and the spread of the segments' MSD (step 8) from the segments of the chain, in
/// order; `range` and `spacing` (m) are passed through. Errors when no segment is valid.
pub fn summarise_segments(
    segments: Vec<SegmentMsd>,
    third_octave: Vec<WavelengthBand>,
    range: (f64, f64),
    spacing: f64,
) -> Result<MpdResult> {
    let valid: Vec<f64> = segments
        .iter()
        .filter(|s| s.valid)
        .map(|s| s.msd * 1e3)
        .collect();
    if valid.is_empty() {
        return Err(ProfileError::Invalid(format!(
            "no valid segment among {}: every one has too many dropouts or spikes",
            segments.len()
        )));
    }
    let nv = valid.len() as f64;
    let mpd = valid.iter().sum::<f64>() / nv;
    let msd_std = if valid.len() > 1 {
        (valid.iter().map(|v| (v - mpd).powi(2)).sum::<f64>() / (nv - 1.0)).sqrt()
    } else {
        0.0
    };
    Ok(MpdResult {
        mpd: mpd * 1e-3,
        etd: (0.2 + 0.8 * mpd) * 1e-3,
        msd_std: msd_std * 1e-3,
        valid_segments: valid.len(),
        total_segments: segments.len(),
        segments,
        third_octave,
        range,
        spacing,
    })
}

/// The chain on the samples `first..first + z.len()` of a longer uniformly sampled profile at
/// `dx` (m), with the positions `r dx` of [`mean_profile_depth_profile`], so that the
/// resampling groups and the segments (their index and start) are those of the whole
/// profile: a long survey analysed window by window. Away from the window's ends (a few
/// high-pass cut-off wavelengths) the segments' MSD are those of the whole profile up to
/// rounding; near them the filters' start-up differs.
pub fn mean_profile_depth_window(
    z: &[f64],
    dx: f64,
    first: usize,
    params: &MpdParams,
) -> Result<MpdResult> {
    params.check()?;
    let dx = par_mm(dx);
    let xs: Vec<f64> = (first..first + z.len()).map(|r| r as f64 * dx).collect();
    let zs: Vec<f64> = z
        .iter()
        .map(|&v| to_mm(v, params.input_decimals_mm))
        .collect();
    mpd_mm(xs, zs, params)
}

/// MPD of a uniformly sampled profile (positions `r dx`, no dropouts).
///
/// Positions are `r dx` computed in millimetres from `dx` snapped to 1e-9 mm, so that a
/// 0.5 mm profile has positions exactly on the 0.5 mm grid and the segment edges
/// `k 100 mm` fall between the same samples for every `k`.
pub fn mean_profile_depth_profile(profile: &Profile, params: &MpdParams) -> Result<MpdResult> {
    params.check()?;
    let dx = par_mm(profile.dx);
    let xs: Vec<f64> = (0..profile.len()).map(|r| r as f64 * dx).collect();
    let zs: Vec<f64> = profile
        .z
        .iter()
        .map(|&v| to_mm(v, params.input_decimals_mm))
        .collect();
    mpd_mm(xs, zs, params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dropout_fill_ends_and_interior() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let mut z = [f64::NAN, 1.0, f64::NAN, f64::NAN, 4.0, f64::NAN];
        fill_dropouts(&x, &mut z).unwrap();
        assert_eq!(z, [1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        let mut all = [f64::NAN; 3];
        assert!(fill_dropouts(&x[..3], &mut all).is_err());
    }

    #[test]
    fn ceil_quotient_is_ceil_bit_for_bit() {
        // Positions on 0.1 mm grids far along a survey, on and next to the 0.5 mm group
        // edges, halves (ties of the rounding by 2^52), zero of both signs, negatives,
        // quotients at and above 2^52 and non-finite ones.
        let two52 = 4_503_599_627_370_496.0f64;
        let mut xs: Vec<f64> = (0..20_000u64).map(|r| r as f64 * 0.1).collect();
        xs.extend((0..20_000u64).map(|r| (99_000_000 + r) as f64 * 0.1));
        for e in [0.5, 1.0, 1.25, 2.5, 1e6, 0.5 * two52, two52, 2.0 * two52] {
            xs.extend([e, e.next_up(), e.next_down(), -e, -e.next_up()]);
        }
        xs.extend([0.0, -0.0, 1e-300, -1e-300, f64::INFINITY, f64::NEG_INFINITY]);
        for d in [0.5, 0.1, 3.0] {
            for x in &xs {
                let g = ceil_quotient(*x, d);
                let want = (x / d).ceil();
                assert_eq!(g.to_bits(), want.to_bits(), "ceil({x} / {d})");
            }
        }
        assert!(ceil_quotient(f64::NAN, 0.5).is_nan());
    }

    #[test]
    fn segment_runs_are_the_segments_of_each_position() {
        // Against the position-by-position rule: the least k with v <= (k+1) L, the product
        // as computed; positions on the 100 mm edges and next to them, and negative ones.
        let seg = 100.0;
        let mut v: Vec<f64> = vec![-3.0, -0.0, 0.0];
        for r in 0..60_000u64 {
            let x = r as f64 * 0.1;
            v.extend([x.next_down(), x, x.next_up()]);
        }
        v.sort_by(f64::total_cmp);
        let nbins = 55;
        let by_position = |x: f64| -> Option<usize> {
            if x < 0.0 {
                return None;
            }
            let k = (0..).find(|&k| x <= (k + 1) as f64 * seg).unwrap();
            (k < nbins).then_some(k)
        };
        let want: Vec<Option<usize>> = v.iter().map(|&x| by_position(x)).collect();
        let mut got = vec![None; v.len()];
        let runs = segment_runs(&v, seg, nbins);
        assert_eq!(runs.len(), nbins);
        for (k, r) in runs {
            got[r].iter_mut().for_each(|g| *g = Some(k));
        }
        assert_eq!(got, want);
        // A sample exactly on an edge closes the segment that ends there.
        let edge = segment_runs(&[50.0, 100.0, 100.0f64.next_up(), 200.0], seg, 5);
        assert_eq!(edge, vec![(0, 0..2), (1, 2..4)]);
    }

    #[test]
    fn rounding_is_ties_to_even_and_snapping_recovers_decimals() {
        assert_eq!(round_dec(0.0000025, Some(6)), 0.000002);
        assert_eq!(to_mm(0.037 * 1e-3, Some(3)), 0.037);
        assert_eq!(to_mm(1912.1 * 1e-3, Some(3)), 1912.1);
        assert_eq!(par_mm(0.5e-3), 0.5);
        assert_eq!(par_mm(0.1742), 174.2);
    }
}
