//! Synthetic surfaces with a seed.
//!
//! ## Particulate surface
//! A surface dressing of graded stones in a binder plane `z = 0`. Each stone is an oblate
//! spheroid of horizontal diameter `d`, drawn uniformly in `[d_min, d_max]`, and vertical
//! thickness `t`, with a fraction `s` ([`ParticulateParams::sink`]) of `t` sunk below the
//! binder. The exposed cap has height `h = a_r d` ([`ParticulateParams::aspect`]), so
//! `t = a_r d / (1 - s)`. Over its footprint the cap height at distance `rho` from its
//! centre is
//!
//! $$ z(\rho) = \frac t2 \left[(1 - 2s) + \sqrt{1 - \frac{4\rho^2}{d^2}}\right] > 0 ,
//!    \qquad \rho \le \rho_0 = d \sqrt{s(1-s)} , $$
//!
//! so the largest height of a stone is `h` at its centre and its footprint on the binder a
//! disc of radius `rho_0`. Centres are uniform over the surface; stones are placed one by one
//! until the fraction of grid cells with `z > 0` (the coverage) reaches
//! [`ParticulateParams::coverage`]; overlapping caps take the maximum. The random numbers come
//! from `ChaCha8Rng::seed_from_u64(seed)`: the same parameters give the same surface.
//!
//! Cost: each stone rasterises its footprint once, `O(stones * (rho_0/dx)^2)`, about `ln(1/(1-c))`
//! times the grid size for coverage `c`. The default surface (4000 x 600 cells) takes about
//! 75 ms (`cargo bench -p profile-core --bench strips`, group `particulate_default_4000x600`).
//!
//! ## Weierstrass-Mandelbrot-type profile (eq. 4)
//! The envelope of the paper is modelled on (eq. 4)
//!
//! $$ w(x) = \sum_{n=0}^{N-1} \tilde w_n,\quad \tilde w_n = W_n \left[\sin(k_n x + \phi_n) + 1\right],
//!    \quad W_n = \eta^n H_0,\quad k_n = \gamma^n k_0 , $$
//!
//! with random phases `phi_n` uniform in `[0, 2 pi)` drawn from the seed. Components are
//! sine waves offset by their amplitude, so each is non-negative.

use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{POSITIVE_FINITE, positive_finite};
use crate::{Profile, ProfileError, Result, Surface};

/// Parameters of [`particulate_surface`] (module doc); lengths in metres.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticulateParams {
    /// Length along travel (m); default 1.0.
    pub length: f64,
    /// Width across travel (m); default 0.15.
    pub width: f64,
    /// Spacing along travel (m); default 0.25e-3.
    pub dx: f64,
    /// Spacing across travel (m); default 0.25e-3.
    pub dy: f64,
    /// Smallest stone diameter (m); default 4e-3.
    pub d_min: f64,
    /// Largest stone diameter (m); default 10e-3 (a 10 mm surface dressing).
    pub d_max: f64,
    /// Fraction of the area covered by stones (0..1); default 0.65.
    pub coverage: f64,
    /// Fraction of each stone's thickness sunk in the binder (0..1); default 0.35.
    pub sink: f64,
    /// Exposed cap height over diameter; default 0.5 (caps up to 5 mm high).
    pub aspect: f64,
    /// Seed of the `ChaCha8Rng`; default 1.
    pub seed: u64,
}

impl Default for ParticulateParams {
    fn default() -> Self {
        Self {
            length: 1.0,
            width: 0.15,
            dx: 0.25e-3,
            dy: 0.25e-3,
            d_min: 4e-3,
            d_max: 10e-3,
            coverage: 0.65,
            sink: 0.35,
            aspect: 0.5,
            seed: DEFAULT_SEED,
        }
    }
}

/// Seed of the embedded default surface.
pub const DEFAULT_SEED: u64 = 1;

impl ParticulateParams {
    /// Checks the parameters (positive lengths, `d_min <= d_max`, fractions in range, at
    /// least two cells each way).
    pub fn validate(&self) -> Result<()> {
        for (n, v) in [
            ("length", self.length),
            ("width", self.width),
            ("dx", self.dx),
            ("dy", self.dy),
            ("d_min", self.d_min),
            ("d_max", self.d_max),
            ("aspect", self.aspect),
        ] {
            positive_finite(n, v, POSITIVE_FINITE)?;
        }
        if self.d_max < self.d_min {
            return Err(ProfileError::InvalidParameter {
                name: "d_max",
                value: self.d_max,
                reason: "the largest diameter must not be below d_min",
            });
        }
        if !(self.coverage > 0.0 && self.coverage <= 0.99) {
            return Err(ProfileError::InvalidParameter {
                name: "coverage",
                value: self.coverage,
                reason: "the coverage must lie in (0, 0.99]",
            });
        }
        if !(self.sink > 0.0 && self.sink < 1.0) {
            return Err(ProfileError::InvalidParameter {
                name: "sink",
                value: self.sink,
                reason: "the sunk fraction must lie in (0, 1)",
            });
        }
        let (nx, ny) = self.grid();
        if nx < 2 || ny < 2 {
            return Err(ProfileError::Invalid(format!(
                "particulate surface of {nx} x {ny} cells: at least 2 x 2 needed"
            )));
        }
        if nx.saturating_mul(ny) > 200_000_000 {
            return Err(ProfileError::Invalid(format!(
                "particulate surface of {nx} x {ny} cells is too large"
            )));
        }
        Ok(())
    }

    fn grid(&self) -> (usize, usize) {
        (
            (self.length / self.dx).round() as usize,
            (self.width / self.dy).round() as usize,
        )
    }
}

/// A particulate surface of graded stones (module doc).
pub fn particulate_surface(p: &ParticulateParams) -> Result<Surface> {
    p.validate()?;
    let (nx, ny) = p.grid();
    let mut z = Array2::<f64>::zeros((ny, nx));
    let total = nx * ny;
    let target = (p.coverage * total as f64).ceil() as usize;
    let mut covered = 0usize;
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    // Expected stones for the coverage, with a generous cap against parameters that cannot
    // reach it (a footprint smaller than a cell).
    let mean_d2 = (p.d_min * p.d_min + p.d_min * p.d_max + p.d_max * p.d_max) / 3.0;
    let footprint = std::f64::consts::PI * mean_d2 * p.sink * (1.0 - p.sink);
    let expected = (1.0 / (1.0 - p.coverage)).ln() * p.length * p.width / footprint;
    let max_stones = (expected * 20.0).ceil() as usize + 1000;
    let (lx, ly) = (nx as f64 * p.dx, ny as f64 * p.dy);
    let mut stones = 0usize;
    while covered < target {
        if stones >= max_stones {
            return Err(ProfileError::Invalid(format!(
                "particulate surface: coverage {:.3} not reached after {stones} stones (got {:.3}); stones too small for the grid?",
                p.coverage,
                covered as f64 / total as f64
            )));
        }
        stones += 1;
        let d = p.d_min + (p.d_max - p.d_min) * rng.random::<f64>();
        let cx = lx * rng.random::<f64>();
        let cy = ly * rng.random::<f64>();
        let t = p.aspect * d / (1.0 - p.sink);
        let offset = 1.0 - 2.0 * p.sink;
        let rho0 = d * (p.sink * (1.0 - p.sink)).sqrt();
        // Cells whose centres (i dx, j dy) lie within rho0 of the centre.
        let i0 = ((cx - rho0) / p.dx).ceil().max(0.0) as usize;
        let i1 = (((cx + rho0) / p.dx).floor().max(-1.0) + 1.0) as usize;
        let j0 = ((cy - rho0) / p.dy).ceil().max(0.0) as usize;
        let j1 = (((cy + rho0) / p.dy).floor().max(-1.0) + 1.0) as usize;
        let inv_r2 = 4.0 / (d * d);
        for j in j0..j1.min(ny) {
            let ry = j as f64 * p.dy - cy;
            for i in i0..i1.min(nx) {
                let rx = i as f64 * p.dx - cx;
                let q = 1.0 - (rx * rx + ry * ry) * inv_r2;
                if q <= 0.0 {
                    continue;
                }
                let h = 0.5 * t * (offset + q.sqrt());
                if h <= 0.0 {
                    continue;
                }
                let cell = &mut z[[j, i]];
                if *cell <= 0.0 {
                    covered += 1;
                }
                if h > *cell {
                    *cell = h;
                }
            }
        }
    }
    Surface::new(p.dx, p.dy, z)
}

/// The embedded default surface: [`ParticulateParams::default`] (seed [`DEFAULT_SEED`]).
pub fn default_surface() -> Surface {
    default_surface_with_seed(DEFAULT_SEED)
}

/// The default particulate surface with another seed.
pub fn default_surface_with_seed(seed: u64) -> Surface {
    particulate_surface(&ParticulateParams {
        seed,
        ..ParticulateParams::default()
    })
    .expect("the default particulate parameters are valid")
}

/// Parameters of [`weierstrass_mandelbrot`] (eq. 4; module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WmParams {
    /// Amplitude of the first component `H_0` (m); default 1e-3.
    pub h0: f64,
    /// Amplitude ratio `eta` between components (> 0); default 0.5.
    pub eta: f64,
    /// Wavenumber ratio `gamma` (> 1); default 2.
    pub gamma: f64,
    /// Wavenumber of the first component `k_0` (rad/m); default `2 pi / 0.2`.
    pub k0: f64,
    /// Number of components `N`; default 10.
    pub levels: usize,
    /// Profile length (m); default 1.0.
    pub length: f64,
    /// Sample spacing (m); default 1e-4.
    pub dx: f64,
    /// Seed of the phases; default 1.
    pub seed: u64,
}

impl Default for WmParams {
    fn default() -> Self {
        Self {
            h0: 1e-3,
            eta: 0.5,
            gamma: 2.0,
            k0: 2.0 * std::f64::consts::PI / 0.2,
            levels: 10,
            length: 1.0,
            dx: 1e-4,
            seed: 1,
        }
    }
}

/// The Weierstrass-Mandelbrot-type profile of eq. 4 (module doc). Refuses a finest component
/// at or above the Nyquist wavenumber `pi / dx`.
pub fn weierstrass_mandelbrot(p: &WmParams) -> Result<Profile> {
    for (n, v) in [
        ("h0", p.h0),
        ("eta", p.eta),
        ("k0", p.k0),
        ("length", p.length),
        ("dx", p.dx),
    ] {
        positive_finite(n, v, POSITIVE_FINITE)?;
    }
    if !(p.gamma.is_finite() && p.gamma > 1.0) {
        return Err(ProfileError::InvalidParameter {
            name: "gamma",
            value: p.gamma,
            reason: "the wavenumber ratio must exceed 1",
        });
    }
    if p.levels == 0 {
        return Err(ProfileError::InvalidParameter {
            name: "levels",
            value: 0.0,
            reason: "at least one component",
        });
    }
    let k_max = p.k0 * p.gamma.powi(p.levels as i32 - 1);
    if !k_max.is_finite() || k_max * p.dx >= std::f64::consts::PI {
        return Err(ProfileError::InvalidParameter {
            name: "levels",
            value: p.levels as f64,
            reason: "the finest component is at or above the Nyquist wavenumber pi/dx",
        });
    }
    let samples = (p.length / p.dx).round() as usize;
    if samples < 2 {
        return Err(ProfileError::TooShort { samples, needed: 2 });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(p.seed);
    let comps: Vec<(f64, f64, f64)> = (0..p.levels)
        .map(|n| {
            let phase = 2.0 * std::f64::consts::PI * rng.random::<f64>();
            (
                p.h0 * p.eta.powi(n as i32),
                p.k0 * p.gamma.powi(n as i32),
                phase,
            )
        })
        .collect();
    let z = (0..samples)
        .map(|r| {
            let x = r as f64 * p.dx;
            comps
                .iter()
                .map(|&(w, k, ph)| w * ((k * x + ph).sin() + 1.0))
                .sum()
        })
        .collect();
    Profile::new(p.dx, z)
}

/// The phases `phi_n` that [`weierstrass_mandelbrot`] draws for `seed` and `levels`.
pub fn wm_phases(seed: u64, levels: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..levels)
        .map(|_| 2.0 * std::f64::consts::PI * rng.random::<f64>())
        .collect()
}
