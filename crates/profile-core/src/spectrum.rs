//! One-third-octave band spectra of sampled signals (time or space).
//!
//! The bands are the base-10 one-third-octave bands (IEC 61260-1, ISO 13473-4): centre
//! frequencies and edges
//!
//! $$ f_{c,k} = 10^{k/10}, \qquad f_{l,k} = f_{c,k}\ 10^{-1/20}, \qquad f_{u,k} = f_{c,k}\ 10^{1/20} $$
//!
//! in units of `1 / sample_interval` (Hz for a time signal in seconds, cycles/m for a road
//! profile sampled in metres; the centre *wavelength* of a spatial band is `1 / f_c`, so the
//! texture band of nominal 500 mm has `k = 3`, the 2 mm band `k = 27`).
//!
//! ## Estimator
//!
//! The mean is removed, the record of `N` samples is multiplied by a window `w_n` and
//! transformed (rustfft's scalar planner: one spectrum of a survey-length record takes
//! milliseconds either way, and the SIMD planner would compile its AVX and SSE kernels into
//! this crate, tripling its release build time), and the one-sided periodogram
//!
//! $$ P_m = \frac{c_m\ |X_m|^2}{N^2\ \overline{w^2}}, \qquad X_m = \sum_n w_n x_n e^{-2\pi i m n/N},
//!    \quad c_m = 2 \ (0 < m < N/2),\ c_{N/2} = 1 $$
//!
//! gives the mean square per frequency bin `f_m = m / (N \Delta)`. The factor
//! `1 / mean(w^2)` is the window's *power* correction: for a broadband signal (and for a sine
//! whose leakage stays inside one band) the band sums are unbiased estimates of the mean
//! square. With the rectangular window (`mean(w^2) = 1`) Parseval's theorem holds exactly:
//! the bins `0 < m <= N/2` sum to the variance of the record. The default window is the
//! periodic Hann window `w_n = sin^2(pi n / N)` (`mean(w^2) = 3/8`), which keeps leakage of
//! a strong band out of its neighbours.
//!
//! A band's mean square $\langle x^2 \rangle_k$ is the sum of `P_m` over the bins with `f_l <=
//! f_m < f_u`, and its level is
//!
//! $$ L_k = 10 \log_{10}\left( \frac{\langle x^2 \rangle_k}{x_{\mathrm{ref}}^2} \right)\ \mathrm{dB}. $$
//!
//! ## Which bands are returned
//!
//! Only the bands fully resolved by the record: lower edge at or above the lowest resolved
//! frequency `1 / (N Δ)`, upper edge at or below the Nyquist frequency `1 / (2 Δ)`, and a band
//! width `f_u - f_l` of at least one bin `1 / (N Δ)` (so every returned band holds at least
//! one bin and no band is estimated from a fraction of a bin). For a profile of length `L`
//! the longest wavelength returned is therefore about `L / 4.3`.
//!
//! Memory is linear in `N` (one complex buffer). The plan of a record length (the FFT's
//! twiddle factors, Rader's inner transforms for a length with a large prime factor, and the
//! window's weights) is kept per thread for the last four lengths up to `2^20` samples, so
//! that a survey analysed window by window, all windows of one length, builds it once; a
//! kept plan is the one a fresh planner builds, so the spectrum is the same either way.

use std::cell::RefCell;
use std::sync::Arc;

use rustfft::{Fft, FftPlannerScalar, num_complex::Complex};
use serde::{Deserialize, Serialize};

use crate::error::{POSITIVE_FINITE, positive_finite};
use crate::{ProfileError, Result};

/// Floor of a band level (dB): a band without power (a flat profile, a constant force) is
/// at this level instead of minus infinity, so every level is a finite number.
pub const MIN_LEVEL_DB: f64 = -300.0;

/// One one-third-octave band of a spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Exact centre frequency `10^(k/10)` (units of `1 / sample_interval`).
    pub centre: f64,
    /// Lower band edge `centre * 10^(-1/20)`.
    pub lower: f64,
    /// Upper band edge `centre * 10^(1/20)`.
    pub upper: f64,
    /// Band level `10 log10(mean_square / reference^2)` (dB), at least [`MIN_LEVEL_DB`].
    pub level_db: f64,
    /// Mean square of the signal in the band (signal units squared).
    pub mean_square: f64,
}

impl Band {
    /// Centre wavelength `1 / centre` (units of `sample_interval`, metres for a profile).
    pub fn wavelength(&self) -> f64 {
        1.0 / self.centre
    }
}

/// Data window applied before the FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Window {
    /// Periodic Hann window `sin^2(pi n / N)`, power correction `1 / (3/8)` (the default).
    #[default]
    Hann,
    /// No window (rectangular); Parseval holds exactly.
    Rectangular,
}

/// Ratio of a band's upper edge to its centre, `10^(1/20)`.
pub fn half_band_ratio() -> f64 {
    10f64.powf(0.05)
}

/// One-third-octave band levels of `signal` sampled every `sample_interval`, re
/// `reference` (Hann window). See the module documentation for the estimator and for which
/// bands are returned.
///
/// Never panics: a signal that cannot be analysed (fewer than 4 samples, a non-finite
/// sample, a non-positive or non-finite interval or reference) gives an empty list; use
/// [`try_third_octave`] to get the reason as an error.
pub fn third_octave(signal: &[f64], sample_interval: f64, reference: f64) -> Vec<Band> {
    try_third_octave(signal, sample_interval, reference, Window::Hann).unwrap_or_default()
}

/// [`third_octave`] with a choice of window and a typed error for input it cannot analyse.
pub fn try_third_octave(
    signal: &[f64],
    sample_interval: f64,
    reference: f64,
    window: Window,
) -> Result<Vec<Band>> {
    positive_finite("sample_interval", sample_interval, POSITIVE_FINITE)?;
    positive_finite(
        "reference",
        reference,
        "the reference level must be positive and finite",
    )?;
    let n = signal.len();
    if n < 4 {
        return Err(ProfileError::TooShort {
            samples: n,
            needed: 4,
        });
    }
    if let Some(index) = signal.iter().position(|v| !v.is_finite()) {
        return Err(ProfileError::NonFinite { index });
    }
    let bins = periodogram(signal, window);
    let df = 1.0 / (n as f64 * sample_interval);
    let nyquist = 0.5 / sample_interval;
    let r = half_band_ratio();
    // Band indices k with lower edge >= df, upper edge <= nyquist and width >= df.
    let k_min = (10.0 * df.log10()).floor() as i64 - 1;
    let k_max = (10.0 * nyquist.log10()).ceil() as i64 + 1;
    let mut bands = Vec::new();
    for k in k_min..=k_max {
        let centre = 10f64.powf(k as f64 / 10.0);
        let lower = centre / r;
        let upper = centre * r;
        // Relative slack of 1e-12 so that a band edge equal to Nyquist or df by construction
        // is not lost to rounding.
        let eps = 1e-12;
        if lower < df * (1.0 - eps) || upper > nyquist * (1.0 + eps) || upper - lower < df {
            continue;
        }
        // Bins m with lower <= m df < upper.
        let m_lo = ((lower / df) * (1.0 - eps)).ceil().max(1.0) as usize;
        let m_hi_f = upper / df;
        let mut ms = 0.0;
        let mut m = m_lo;
        while m < bins.len() && (m as f64) < m_hi_f {
            ms += bins[m];
            m += 1;
        }
        bands.push(Band {
            centre,
            lower,
            upper,
            level_db: (10.0 * (ms / (reference * reference)).log10()).max(MIN_LEVEL_DB),
            mean_square: ms,
        });
    }
    Ok(bands)
}

/// One-sided periodogram `P_m`, `m = 0..=N/2` (mean square per bin, window power-corrected;
/// `P_0 = 0` since the mean is removed). Input must be finite and at least 2 samples long.
pub fn periodogram(signal: &[f64], window: Window) -> Vec<f64> {
    let n = signal.len();
    if n == 0 {
        return Vec::new();
    }
    let mean = signal.iter().sum::<f64>() / n as f64;
    let plan = plan(n, window);
    let mut buf: Vec<Complex<f64>> = signal
        .iter()
        .zip(plan.weights.iter())
        .map(|(&v, &w)| Complex::new((v - mean) * w, 0.0))
        .collect();
    plan.fft.process(&mut buf);
    let norm = 1.0 / ((n as f64) * (n as f64) * plan.w2);
    let half = n / 2;
    (0..=half)
        .map(|m| {
            if m == 0 {
                0.0
            } else {
                let c = if n % 2 == 0 && m == half { 1.0 } else { 2.0 };
                c * buf[m].norm_sqr() * norm
            }
        })
        .collect()
}

/// The transform of one record length (the weights' length) and its window: the FFT plan,
/// the weights `w_n` and `mean(w^2)`.
struct Plan {
    window: Window,
    fft: Arc<dyn Fft<f64>>,
    weights: Vec<f64>,
    w2: f64,
}

/// Longest record whose plan is kept for the next record of its length (samples).
const CACHED_LENGTH: usize = 1 << 20;
/// Plans kept per thread.
const CACHED_PLANS: usize = 4;

thread_local! {
    /// The plans of the last few record lengths up to [`CACHED_LENGTH`] this thread
    /// transformed: a survey analysed window by window transforms records of one length, and
    /// building the plan (its twiddle factors, Rader's inner transforms for a length with a
    /// large prime factor) and the window's sines every window was about 8 % of a streamed
    /// `texture` run's CPU (`docs/limits.md`, "Long surveys").
    static PLANS: RefCell<Vec<Arc<Plan>>> = const { RefCell::new(Vec::new()) };
}

/// The plan for `n` samples and `window`, from this thread's cache or built as before
/// (a fresh scalar planner, so that a cached plan is the one a fresh call would build and the
/// spectrum is the same either way).
fn plan(n: usize, window: Window) -> Arc<Plan> {
    let build = || {
        let weights: Vec<f64> = (0..n)
            .map(|i| match window {
                Window::Hann => {
                    let s = (std::f64::consts::PI * i as f64 / n as f64).sin();
                    s * s
                }
                Window::Rectangular => 1.0,
            })
            .collect();
        let w2 = weights.iter().map(|w| w * w).sum::<f64>() / n as f64;
        Arc::new(Plan {
            window,
            fft: FftPlannerScalar::new().plan_fft_forward(n),
            weights,
            w2,
        })
    };
    if n > CACHED_LENGTH {
        return build();
    }
    PLANS.with_borrow_mut(|plans| {
        if let Some(p) = plans
            .iter()
            .find(|p| p.weights.len() == n && p.window == window)
        {
            return p.clone();
        }
        let p = build();
        if plans.len() == CACHED_PLANS {
            plans.remove(0);
        }
        plans.push(p.clone());
        p
    })
}

/// A spatial band expressed by its wavelength, as ISO 13473-4 reports texture spectra.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WavelengthBand {
    /// Centre wavelength `1 / f_c` (m); the nominal ISO value is this rounded (e.g. 0.5012 m
    /// for the nominal 500 mm band).
    pub wavelength: f64,
    /// Band level (dB re the reference used).
    pub level_db: f64,
}

/// One-third-octave texture spectrum of a profile sampled at `dx` (m), as centre
/// wavelengths: the bands of [`third_octave`] whose centre wavelength lies in
/// `[min_wavelength, max_wavelength]` (nominal band values are accepted: 2 mm and 500 mm
/// include the bands 1.995 mm and 501.2 mm), longest wavelength first (ISO 13473-4 order).
/// Level re `reference` (ISO 13473-4 uses 1e-6 m).
pub fn third_octave_wavelengths(
    z: &[f64],
    dx: f64,
    reference: f64,
    min_wavelength: f64,
    max_wavelength: f64,
) -> Vec<WavelengthBand> {
    // Nominal values differ from exact centres by under 1.3 %; the band ratio is 26 %.
    let slack = 1.02;
    let mut out: Vec<WavelengthBand> = third_octave(z, dx, reference)
        .into_iter()
        .filter(|b| {
            let wl = b.wavelength();
            wl >= min_wavelength / slack && wl <= max_wavelength * slack
        })
        .map(|b| WavelengthBand {
            wavelength: b.wavelength(),
            level_db: b.level_db,
        })
        .collect();
    out.sort_by(|a, b| b.wavelength.total_cmp(&a.wavelength));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn sine(n: usize, dt: f64, f: f64, a: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| a * (2.0 * std::f64::consts::PI * f * i as f64 * dt + phase).sin())
            .collect()
    }

    fn band_of(bands: &[Band], f: f64) -> &Band {
        bands
            .iter()
            .find(|b| b.lower <= f && f < b.upper)
            .expect("band present")
    }

    #[test]
    fn sine_mean_square_in_its_band() {
        // 1000 Hz band (k = 30), sampled at 10 kHz for 1 s; a sine off the bin grid
        // (1003.3 Hz) with amplitude 0.7: mean square A^2/2 = 0.245. The Hann window's
        // leakage outside +-3 bins is below 1e-3 of the power, so 0.5 % tolerance is ample
        // and still fails if the window's power correction (8/3) were missing.
        let (n, dt, a) = (10_000, 1e-4, 0.7);
        let x = sine(n, dt, 1003.3, a, 0.3);
        let bands = third_octave(&x, dt, 1.0);
        let b = band_of(&bands, 1003.3);
        assert!((b.centre - 1000.0).abs() < 1e-9);
        let expect = a * a / 2.0;
        assert!(
            (b.mean_square - expect).abs() < 5e-3 * expect,
            "{} vs {expect}",
            b.mean_square
        );
        assert!((b.level_db - 10.0 * expect.log10()).abs() < 0.03);
        // Neighbouring bands get almost nothing (< -40 dB relative).
        let below = band_of(&bands, 850.0);
        assert!(below.mean_square < 1e-4 * expect);
    }

    #[test]
    fn parseval_rectangular_window_exact() {
        // Rectangular window: the periodogram bins sum to the variance exactly.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let x: Vec<f64> = (0..4097).map(|_| rng.random::<f64>() - 0.3).collect();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64;
        let p = periodogram(&x, Window::Rectangular);
        let total: f64 = p.iter().sum();
        assert!((total - var).abs() < 1e-12 * var * 4097.0);
    }

    #[test]
    fn parseval_bands_sum_to_variance_of_covered_content() {
        // Sines on bin frequencies, each inside a returned band: the band mean squares add up
        // to the signal variance sum(A^2/2), both windows.
        let (n, dt) = (8192usize, 1e-3);
        let df = 1.0 / (n as f64 * dt);
        let comps = [(400.0, 1.0), (1300.0, 0.5), (2600.0, 0.25)]; // bin numbers, amplitudes
        let mut x = vec![0.0; n];
        for (m, a) in comps {
            for (xi, s) in x.iter_mut().zip(sine(n, dt, m * df, a, 1.1)) {
                *xi += s;
            }
        }
        let var = comps.iter().map(|(_, a)| a * a / 2.0).sum::<f64>();
        for w in [Window::Hann, Window::Rectangular] {
            let bands = try_third_octave(&x, dt, 1.0, w).unwrap();
            let sum: f64 = bands.iter().map(|b| b.mean_square).sum();
            assert!((sum - var).abs() < 1e-9 * var, "{w:?}: {sum} vs {var}");
        }
    }

    #[test]
    fn only_resolved_bands() {
        let (n, dx) = (2000usize, 0.5e-3); // 1 m profile at 0.5 mm
        let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let bands = third_octave(&x, dx, 1e-6);
        let df = 1.0 / (n as f64 * dx);
        for b in &bands {
            assert!(b.lower >= df * (1.0 - 1e-12));
            assert!(b.upper <= 1.0 / (2.0 * dx) * (1.0 + 1e-12));
            assert!(b.upper - b.lower >= df);
        }
        // Nyquist 1000 c/m: highest band k = 29 (upper 891 c/m); k = 30 has upper 1122.
        assert!((bands.last().unwrap().centre - 10f64.powf(2.9)).abs() < 1e-6);
        // Lowest: width 0.2316 f_c >= 1 c/m -> f_c >= 4.32 -> k = 7 (5.01 c/m).
        assert!((bands[0].centre - 10f64.powf(0.7)).abs() < 1e-9);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        assert!(third_octave(&[1.0, 2.0], 1.0, 1.0).is_empty());
        assert!(matches!(
            try_third_octave(&[0.0, 1.0, f64::NAN, 2.0], 1.0, 1.0, Window::Hann),
            Err(ProfileError::NonFinite { index: 2 })
        ));
        assert!(matches!(
            try_third_octave(&[0.0; 8], 0.0, 1.0, Window::Hann),
            Err(ProfileError::InvalidParameter {
                name: "sample_interval",
                ..
            })
        ));
        assert!(matches!(
            try_third_octave(&[0.0; 8], 1.0, -1.0, Window::Hann),
            Err(ProfileError::InvalidParameter {
                name: "reference",
                ..
            })
        ));
    }

    #[test]
    fn wavelength_bands_range_and_order() {
        let dx = 0.5e-3;
        let x = sine(8000, dx, 1.0 / 0.01, 1e-3, 0.0); // 10 mm wavelength, 4 m
        let wb = third_octave_wavelengths(&x, dx, 1e-6, 2e-3, 0.5);
        assert!(wb.first().unwrap().wavelength <= 0.5 * 1.02);
        assert!(wb.last().unwrap().wavelength >= 2e-3 / 1.02);
        assert!(wb.windows(2).all(|p| p[0].wavelength > p[1].wavelength));
        // The 10 mm band holds A^2/2 = 5e-7 m^2 -> 10 log10(5e-7 / 1e-12) = 56.99 dB.
        let b = wb
            .iter()
            .find(|b| (b.wavelength - 0.01).abs() < 1e-4)
            .unwrap();
        assert!((b.level_db - 56.99).abs() < 0.05, "{}", b.level_db);
    }
}
