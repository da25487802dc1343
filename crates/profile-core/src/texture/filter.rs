//! Second-order Butterworth sections applied forward and backward (zero phase), with the
//! conventions of `scipy.signal.filtfilt` / `sosfiltfilt` for one section: odd extension of
//! `pad` samples at each end and steady-state initial conditions (`lfilter_zi`) scaled by the
//! first sample of each pass.

use crate::{ProfileError, Result};

/// Kind of Butterworth filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Low-pass.
    Low,
    /// High-pass.
    High,
}

/// One biquad: `b0, b1, b2` and `a1, a2` (with `a0 = 1`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    /// Numerator.
    pub b: [f64; 3],
    /// Denominator `a1, a2` (`a0 = 1`).
    pub a: [f64; 2],
}

/// The 2nd-order digital Butterworth filter of cut-off *wavelength* `cutoff` for samples at
/// `spacing` (same units), by the bilinear transform with pre-warping (as `scipy.signal.butter`):
/// with the normalised cut-off `W = 2 spacing / cutoff` (1 = Nyquist) and `K = tan(pi W / 2)`,
///
/// $$ H(z) = \frac{b_0 + b_1 z^{-1} + b_2 z^{-2}}{1 + a_1 z^{-1} + a_2 z^{-2}},\quad
///    a_1 = \frac{2(K^2-1)}{1+\sqrt2 K+K^2},\ a_2 = \frac{1-\sqrt2 K+K^2}{1+\sqrt2 K+K^2} $$
///
/// and `b = K^2 (1, 2, 1) / (1+√2K+K^2)` (low-pass) or `(1, -2, 1) / (1+√2K+K^2)` (high-pass).
pub fn butter2(kind: Kind, cutoff: f64, spacing: f64) -> Result<Biquad> {
    let w = 2.0 * spacing / cutoff;
    if !(w.is_finite() && w > 0.0 && w < 1.0) {
        return Err(ProfileError::InvalidParameter {
            name: "filter cut-off wavelength",
            value: cutoff,
            reason: "must be longer than two sample spacings (below the Nyquist frequency)",
        });
    }
    let k = (std::f64::consts::FRAC_PI_2 * w).tan();
    let s2 = std::f64::consts::SQRT_2;
    let norm = 1.0 / (1.0 + s2 * k + k * k);
    let a = [2.0 * (k * k - 1.0) * norm, (1.0 - s2 * k + k * k) * norm];
    let b = match kind {
        Kind::Low => {
            let b0 = k * k * norm;
            [b0, 2.0 * b0, b0]
        }
        Kind::High => [norm, -2.0 * norm, norm],
    };
    Ok(Biquad { b, a })
}

impl Biquad {
    /// Steady-state state of the transposed direct form II for a unit step input
    /// (`scipy.signal.lfilter_zi`): solves `(I - A^T) zi = b[1..] - a[1..] b0`.
    pub fn zi(&self) -> [f64; 2] {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        let (r0, r1) = (b1 - a1 * b0, b2 - a2 * b0);
        let z0 = (r0 + r1) / (1.0 + a1 + a2);
        [z0, r1 - a2 * z0]
    }

    /// Filters the samples of `x` in place, in the iterator's order (transposed direct form
    /// II), from state `z`.
    fn run<'a>(&self, x: impl Iterator<Item = &'a mut f64>, mut z: [f64; 2]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        for v in x {
            let xi = *v;
            let y = b0 * xi + z[0];
            z[0] = b1 * xi - a1 * y + z[1];
            z[1] = b2 * xi - a2 * y;
            *v = y;
        }
    }

    /// Zero-phase filtering: odd extension of `pad` samples at each end
    /// (`2 x[0] - x[pad..1]`, `2 x[n-1] - x[n-2..n-pad-1]`), a forward pass from the state
    /// `zi * ext[0]`, a backward pass from `zi * y[last]`, and the extension removed. Needs
    /// more than `pad` samples (scipy's rule).
    pub fn filtfilt(&self, x: &[f64], pad: usize) -> Result<Vec<f64>> {
        let n = x.len();
        if n <= pad || n < 2 {
            return Err(ProfileError::TooShort {
                samples: n,
                needed: pad.max(1) + 1,
            });
        }
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|i| 2.0 * x[0] - x[i]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
        let zi = self.zi();
        let x0 = ext[0];
        self.run(ext.iter_mut(), [zi[0] * x0, zi[1] * x0]);
        // The backward pass runs over the samples from the last (the reversed sequence).
        let y0 = ext[n + 2 * pad - 1];
        self.run(ext.iter_mut().rev(), [zi[0] * y0, zi[1] * y0]);
        ext.truncate(pad + n);
        ext.drain(..pad);
        Ok(ext)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_is_half_power_at_cutoff_and_unity_at_dc() {
        // |H(e^{iw})|^2 = 1/2 at the cut-off (Butterworth), 1 at DC (low-pass).
        let (cut, dx) = (2.4, 0.5);
        let f = butter2(Kind::Low, cut, dx).unwrap();
        let h = |omega: f64| {
            let z1 = num(-omega);
            let z2 = num(-2.0 * omega);
            let nn = add(
                add(scale(f.b[0], (1.0, 0.0)), scale(f.b[1], z1)),
                scale(f.b[2], z2),
            );
            let dd = add(add((1.0, 0.0), scale(f.a[0], z1)), scale(f.a[1], z2));
            (nn.0 * nn.0 + nn.1 * nn.1) / (dd.0 * dd.0 + dd.1 * dd.1)
        };
        fn num(p: f64) -> (f64, f64) {
            (p.cos(), p.sin())
        }
        fn add(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
            (a.0 + b.0, a.1 + b.1)
        }
        fn scale(s: f64, a: (f64, f64)) -> (f64, f64) {
            (s * a.0, s * a.1)
        }
        let wc = 2.0 * std::f64::consts::PI * dx / cut;
        assert!((h(wc) - 0.5).abs() < 1e-12);
        assert!((h(0.0) - 1.0).abs() < 1e-12);
        let hp = butter2(Kind::High, 174.2, 0.5).unwrap();
        assert!((hp.b.iter().sum::<f64>()).abs() < 1e-15); // zero gain at DC
    }

    #[test]
    fn filtfilt_is_the_pass_over_the_reversed_signal() {
        // scipy's steps written out: odd extension, forward pass, the sequence reversed, the
        // same forward recurrence again, reversed back; filtfilt gives them bit for bit.
        let recurrence = |f: &Biquad, x: &mut [f64], mut z: [f64; 2]| {
            for v in x.iter_mut() {
                let y = f.b[0] * *v + z[0];
                z[0] = f.b[1] * *v - f.a[0] * y + z[1];
                z[1] = f.b[2] * *v - f.a[1] * y;
                *v = y;
            }
        };
        let x: Vec<f64> = (0..3001)
            .map(|i| ((i * 7919) % 1013) as f64 * 1e-3 + (i as f64 * 0.37).sin())
            .collect();
        for (kind, cut) in [(Kind::Low, 2.4), (Kind::High, 174.2)] {
            let f = butter2(kind, cut, 0.5).unwrap();
            let (n, pad) = (x.len(), 9);
            let mut ext: Vec<f64> = (1..=pad).rev().map(|i| 2.0 * x[0] - x[i]).collect();
            ext.extend_from_slice(&x);
            ext.extend((1..=pad).map(|i| 2.0 * x[n - 1] - x[n - 1 - i]));
            let zi = f.zi();
            let x0 = ext[0];
            recurrence(&f, &mut ext, [zi[0] * x0, zi[1] * x0]);
            ext.reverse();
            let y0 = ext[0];
            recurrence(&f, &mut ext, [zi[0] * y0, zi[1] * y0]);
            ext.reverse();
            let got = f.filtfilt(&x, pad).unwrap();
            assert_eq!(got.len(), n);
            for (a, b) in got.iter().zip(&ext[pad..pad + n]) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }

    #[test]
    fn filtfilt_keeps_a_constant_and_the_interior_of_a_line() {
        // Steady-state initial conditions: a constant passes with no start-up transient.
        // Zero phase: the forward lag of a ramp is undone by the backward pass, so a line
        // is kept away from the ends (the ends keep a transient of the extension).
        let f = butter2(Kind::Low, 2.4, 0.5).unwrap();
        let c = vec![3.0; 50];
        for v in f.filtfilt(&c, 9).unwrap() {
            assert!((v - 3.0).abs() < 1e-13, "{v}");
        }
        let x: Vec<f64> = (0..200).map(|i| 3.0 + 0.01 * i as f64).collect();
        let y = f.filtfilt(&x, 9).unwrap();
        for (a, b) in x.iter().zip(&y).skip(20).take(160) {
            assert!((a - b).abs() < 1e-12, "{a} {b}");
        }
        assert!(f.filtfilt(&x[..9], 9).is_err());
    }
}
