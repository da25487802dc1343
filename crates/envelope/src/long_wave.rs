use serde::{Deserialize, Serialize};

use crate::Decomposition;

/// The long- and short-wavelength parts of a profile (eq. 21): `w_L` is a natural cubic spline
/// through the registered peaks of the level whose mean peak spacing is nearest the contact
/// length `Ls`; `w_NL = w_N - w_L`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LongWave {
    /// The level whose peaks carry the spline.
    pub level: usize,
    /// Mean peak spacing of that level, `R dx / peaks` (m).
    pub mean_spacing: f64,
    /// Long-wavelength profile `w_L` at every sample (m).
    pub w_l: Vec<f64>,
    /// Short-wavelength profile `w_NL = w_N - w_L` (m).
    pub w_nl: Vec<f64>,
}

/// Splits the analysed profile of `d` into long and short wavelengths for contact length
/// `contact_length` (m). Beyond the first and last spline knot `w_L` is held flat, as the
/// envelopes are.
pub fn long_wave(d: &Decomposition, contact_length: f64) -> LongWave {
    let length = d.samples as f64 * d.dx;
    let level = d
        .levels
        .iter()
        .min_by(|a, b| {
            let sa = (length / a.peaks as f64 - contact_length).abs();
            let sb = (length / b.peaks as f64 - contact_length).abs();
            sa.total_cmp(&sb)
        })
        .map(|l| l.n)
        .unwrap_or(0);
    let peaks = d.peaks(level);
    let xs: Vec<f64> = peaks.iter().map(|&r| r as f64).collect();
    let ys: Vec<f64> = peaks.iter().map(|&r| d.z[r]).collect();
    let w_l = natural_cubic_spline(&xs, &ys, d.samples);
    let w_nl = d.z.iter().zip(&w_l).map(|(z, l)| z - l).collect();
    LongWave {
        level,
        mean_spacing: length / peaks.len() as f64,
        w_l,
        w_nl,
    }
}

/// Evaluates at `x = 0, 1, .., n-1` the natural cubic spline through `(xs, ys)` (`xs` strictly
/// increasing), held flat beyond the end knots. One knot gives a constant, two a line.
pub fn natural_cubic_spline(xs: &[f64], ys: &[f64], n: usize) -> Vec<f64> {
    let k = xs.len();
    if k == 0 {
        return vec![0.0; n];
    }
    if k == 1 {
        return vec![ys[0]; n];
    }
    // Second derivatives m_i from the tridiagonal system (Thomas algorithm), m_0 = m_{k-1} = 0.
    let mut m = vec![0.0; k];
    if k > 2 {
        let h: Vec<f64> = xs.windows(2).map(|w| w[1] - w[0]).collect();
        let inner = k - 2;
        let mut diag = vec![0.0; inner];
        let mut rhs = vec![0.0; inner];
        for i in 0..inner {
            diag[i] = 2.0 * (h[i] + h[i + 1]);
            rhs[i] = 6.0 * ((ys[i + 2] - ys[i + 1]) / h[i + 1] - (ys[i + 1] - ys[i]) / h[i]);
        }
        // forward sweep: sub- and super-diagonal of row i are h[i] and h[i+1]
        for i in 1..inner {
            let w = h[i] / diag[i - 1];
            diag[i] -= w * h[i];
            rhs[i] -= w * rhs[i - 1];
        }
        m[inner] = rhs[inner - 1] / diag[inner - 1];
        for i in (0..inner - 1).rev() {
            m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i];
        }
    }
    let mut out = Vec::with_capacity(n);
    let mut seg = 0usize;
    for r in 0..n {
        let x = r as f64;
        if x <= xs[0] {
            out.push(ys[0]);
            continue;
        }
        if x >= xs[k - 1] {
            out.push(ys[k - 1]);
            continue;
        }
        while xs[seg + 1] < x {
            seg += 1;
        }
        let (x0, x1) = (xs[seg], xs[seg + 1]);
        let h = x1 - x0;
        let a = (x1 - x) / h;
        let b = (x - x0) / h;
        out.push(
            a * ys[seg]
                + b * ys[seg + 1]
                + ((a * a * a - a) * m[seg] + (b * b * b - b) * m[seg + 1]) * h * h / 6.0,
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_knots_and_a_cubic_free_line() {
        let xs = [0.0, 3.0, 7.0, 10.0];
        let ys = [1.0, 4.0, 8.0, 11.0]; // a line: the natural spline is the line
        let s = natural_cubic_spline(&xs, &ys, 11);
        for (r, v) in s.iter().enumerate() {
            assert!((v - (1.0 + r as f64)).abs() < 1e-12, "{r}: {v}");
        }
    }

    #[test]
    fn spline_interpolates_knots() {
        let xs = [0.0, 2.0, 5.0, 6.0, 9.0];
        let ys = [0.0, 1.0, -1.0, 0.5, 2.0];
        let s = natural_cubic_spline(&xs, &ys, 10);
        for (x, y) in xs.iter().zip(&ys) {
            assert!((s[*x as usize] - y).abs() < 1e-12);
        }
    }
}
