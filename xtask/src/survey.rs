//! `cargo xtask survey --samples N --out FILE [--dx M] [--seed S]`: a seeded particulate road
//! survey written as CSV (`x_mm,z_mm`), streaming, in bounded memory, to measure the streamed
//! `tyre-contact envelope` and `texture` runs on surveys longer than memory (`docs/limits.md`,
//! section "Long surveys").
//!
//! The profile is the centre line of a surface dressing like
//! [`tyre_contact::profile_core::synth::particulate_surface`]'s: stones of diameter `d`
//! uniform in `[d_min, d_max]`, exposed cap `h = a_r d`, a fraction `s` of the thickness
//! `t = a_r d / (1 - s)` sunk in the binder plane, footprint radius `rho_0 = d sqrt(s(1-s))`,
//! and cap height at distance `rho` from the centre
//!
//! $$ z(\rho) = \frac t2 \left[(1 - 2s) + \sqrt{1 - \frac{4\rho^2}{d^2}}\right] ,
//!    \qquad \rho \le \rho_0 . $$
//!
//! Stone centres follow one another along the line at exponential spacings (a Poisson
//! process), each offset across the line uniformly within its footprint, so that the line
//! crosses a chord of it; overlapping caps take the maximum. The rate is set so that the
//! expected covered fraction of the line, `1 - exp(-lambda E[chord])` with
//! `E[chord] = pi E[rho_0] / 2`, is the coverage. The binder carries a uniform roughness of
//! `+-binder` (default 0.05 mm). Everything comes from `ChaCha8Rng::seed_from_u64(seed)`: the
//! same arguments write the same file.
//!
//! Memory: a window of samples as long as the largest footprint plus one block of output,
//! whatever the sample count.

use std::collections::VecDeque;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Parameters of the survey (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct SurveyParams {
    /// Samples to write.
    pub samples: u64,
    /// Spacing (m).
    pub dx: f64,
    /// Seed of the `ChaCha8Rng`.
    pub seed: u64,
    /// Stone diameters (m).
    pub d_min: f64,
    /// Largest stone diameter (m).
    pub d_max: f64,
    /// Covered fraction of the line.
    pub coverage: f64,
    /// Sunk fraction of a stone's thickness.
    pub sink: f64,
    /// Exposed cap height over diameter.
    pub aspect: f64,
    /// Half-range of the uniform binder roughness (m).
    pub binder: f64,
}

impl Default for SurveyParams {
    fn default() -> Self {
        let p = tyre_contact::profile_core::synth::ParticulateParams::default();
        Self {
            samples: 10_000_000,
            dx: 1e-4,
            seed: 1,
            d_min: p.d_min,
            d_max: p.d_max,
            coverage: p.coverage,
            sink: p.sink,
            aspect: p.aspect,
            binder: 5e-5,
        }
    }
}

impl SurveyParams {
    fn check(&self) -> anyhow::Result<()> {
        let pos = |name: &str, v: f64| {
            anyhow::ensure!(
                v.is_finite() && v > 0.0,
                "survey --{name} = {v}: must be positive and finite"
            );
            Ok(())
        };
        pos("dx", self.dx)?;
        pos("d-min", self.d_min)?;
        pos("d-max", self.d_max)?;
        anyhow::ensure!(
            self.d_min <= self.d_max,
            "survey: d_min {} m exceeds d_max {} m",
            self.d_min,
            self.d_max
        );
        anyhow::ensure!(
            self.coverage > 0.0 && self.coverage < 1.0,
            "survey: coverage {} must lie in (0, 1)",
            self.coverage
        );
        anyhow::ensure!(
            self.sink > 0.0 && self.sink < 1.0,
            "survey: sink {} must lie in (0, 1)",
            self.sink
        );
        anyhow::ensure!(
            self.samples >= 2,
            "survey --samples {}: at least 2",
            self.samples
        );
        anyhow::ensure!(
            self.binder.is_finite() && self.binder >= 0.0,
            "survey --binder {}: must be non-negative and finite",
            self.binder
        );
        Ok(())
    }
}

/// The survey heights, sample after sample, handed to `sink` in blocks (m).
pub fn generate(
    p: &SurveyParams,
    mut sink: impl FnMut(u64, &[f64]) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    p.check()?;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let s = p.sink;
    let root = (s * (1.0 - s)).sqrt();
    let mean_rho0 = 0.5 * (p.d_min + p.d_max) * root;
    // 1 - exp(-lambda pi E[rho_0] / 2) = coverage
    let lambda = -(1.0 - p.coverage).ln() / (std::f64::consts::FRAC_PI_2 * mean_rho0);
    let reach = (p.d_max * root / p.dx).ceil() as u64 + 1;
    // window[k] is sample `base + k`
    let mut window: VecDeque<f64> = VecDeque::new();
    let mut base = 0u64;
    let mut next_centre = rng.random::<f64>().max(f64::MIN_POSITIVE).ln() / -lambda;
    const BLOCK: usize = 1 << 16;
    let mut block = Vec::with_capacity(BLOCK);
    let mut written = 0u64;
    while written < p.samples {
        // Stones whose footprint may reach the first open sample are all placed: those with
        // centres up to `base + reach` samples.
        while next_centre <= (base + reach) as f64 * p.dx {
            let d = rng.random_range(p.d_min..=p.d_max);
            let rho0 = d * root;
            let y = rng.random_range(-rho0..=rho0);
            let t = p.aspect * d / (1.0 - s);
            let half = (rho0 * rho0 - y * y).max(0.0).sqrt();
            let lo = ((next_centre - half) / p.dx).ceil().max(0.0) as u64;
            let hi = ((next_centre + half) / p.dx).floor().max(0.0) as u64;
            for r in lo.max(base)..=hi {
                let k = (r - base) as usize;
                while window.len() <= k {
                    window.push_back(p.binder * (2.0 * rng.random::<f64>() - 1.0));
                }
                let dxr = r as f64 * p.dx - next_centre;
                let rho2 = dxr * dxr + y * y;
                let z = 0.5 * t * ((1.0 - 2.0 * s) + (1.0 - 4.0 * rho2 / (d * d)).max(0.0).sqrt());
                if z > window[k] {
                    window[k] = z;
                }
            }
            next_centre += rng.random::<f64>().max(f64::MIN_POSITIVE).ln() / -lambda;
        }
        // The first sample is final: no stone still to come reaches it.
        let v = match window.pop_front() {
            Some(v) => v,
            None => p.binder * (2.0 * rng.random::<f64>() - 1.0),
        };
        base += 1;
        block.push(v);
        written += 1;
        if block.len() == BLOCK || written == p.samples {
            sink(written - block.len() as u64, &block)?;
            block.clear();
        }
    }
    Ok(())
}

/// Writes the survey to `out` as `x_mm,z_mm` lines, both in mm with four decimals (0.1 µm),
/// formatted from integers so that a position is an exact decimal.
pub fn write(p: &SurveyParams, out: &Path) -> anyhow::Result<()> {
    let t = Instant::now();
    let file = std::fs::File::create(out)
        .map_err(|e| anyhow::anyhow!("survey --out {}: {e}", out.display()))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    writeln!(w, "x_mm,z_mm")?;
    let dx_units = p.dx * 1e7; // spacing in units of 1e-4 mm
    let mut line = Vec::with_capacity(64);
    generate(p, |start, block| {
        for (k, &z) in block.iter().enumerate() {
            line.clear();
            let x = ((start + k as u64) as f64 * dx_units).round() as u64;
            fixed4(&mut line, x as i64);
            line.push(b',');
            fixed4(&mut line, (z * 1e7).round() as i64);
            line.push(b'\n');
            w.write_all(&line)?;
        }
        Ok(())
    })?;
    w.flush()?;
    let bytes = std::fs::metadata(out)?.len();
    eprintln!(
        "survey: {} samples at dx = {} mm, {:.1} MB in {} ({:.1} s)",
        p.samples,
        p.dx * 1e3,
        bytes as f64 / 1e6,
        out.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}

/// `v / 10^4` as a decimal with four digits after the point.
fn fixed4(out: &mut Vec<u8>, v: i64) {
    if v < 0 {
        out.push(b'-');
    }
    let u = v.unsigned_abs();
    let (int, frac) = (u / 10_000, u % 10_000);
    let mut digits = [0u8; 20];
    let mut n = 0;
    let mut i = int;
    loop {
        digits[n] = b'0' + (i % 10) as u8;
        n += 1;
        i /= 10;
        if i == 0 {
            break;
        }
    }
    out.extend(digits[..n].iter().rev());
    out.push(b'.');
    for d in [1000, 100, 10, 1] {
        out.push(b'0' + ((frac / d) % 10) as u8);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_point_text() {
        let text = |v| {
            let mut o = Vec::new();
            fixed4(&mut o, v);
            String::from_utf8(o).unwrap()
        };
        assert_eq!(text(0), "0.0000");
        assert_eq!(text(12_345), "1.2345");
        assert_eq!(text(-7), "-0.0007");
        assert_eq!(text(100_000_000_000), "10000000.0000");
    }

    /// The line's covered fraction is the coverage asked for (within the sampling error of
    /// some 14 000 stones), the highest cap is below `h_max = a_r d_max`, and the same seed
    /// gives the same heights, block boundaries or not.
    #[test]
    fn coverage_height_and_seed() {
        let p = SurveyParams {
            samples: 2_000_000,
            binder: 0.0,
            ..SurveyParams::default()
        };
        let mut z = Vec::new();
        generate(&p, |start, b| {
            assert_eq!(start as usize, z.len());
            z.extend_from_slice(b);
            Ok(())
        })
        .unwrap();
        assert_eq!(z.len(), 2_000_000);
        let covered = z.iter().filter(|&&v| v > 0.0).count() as f64 / z.len() as f64;
        assert!((covered - p.coverage).abs() < 0.02, "covered {covered}");
        let hmax = z.iter().copied().fold(0.0, f64::max);
        assert!(hmax <= p.aspect * p.d_max * (1.0 + 1e-12) && hmax > 0.8 * p.aspect * p.d_max);
        let mut again = Vec::new();
        generate(
            &SurveyParams {
                samples: 1000,
                ..p.clone()
            },
            |_, b| {
                again.extend_from_slice(b);
                Ok(())
            },
        )
        .unwrap();
        assert_eq!(again[..], z[..1000]);
    }
}
