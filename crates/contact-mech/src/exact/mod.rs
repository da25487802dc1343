//! # Exact elastic contact of the tread on a rough road (the yardstick of the model)
//!
//! Frictionless normal contact of a flat elastic half-space (the tread rubber, plane-strain
//! modulus `E* = E / (1 - nu^2)`) with a rigid rough surface given on a grid, solved by a
//! boundary-element method on an FFT grid (Stanley & Kato 1997) with the constrained
//! conjugate gradient of Polonsky & Keer (1999) at a given mean pressure (load control).
//!
//! ## Geometry and the approach
//! The road heights are `h(x, y)` with highest point `h_max`. The rubber comes from above;
//! its undeformed surface is flat. The **approach** `delta` is the rigid-body displacement
//! of the rubber towards the road measured from first contact: at `delta = 0` the flat
//! rubber touches the highest point of the road. Under the contact pressure `p(x, y)` the
//! rubber surface moves back by the elastic displacement `u(x, y)`, so the gap is
//!
//! $$ g(x, y) = h_{max} - \delta + u(x, y) - h(x, y) , $$
//!
//! and the contact conditions are `p >= 0`, `g >= 0`, `p g = 0`, with the mean pressure over
//! the grid prescribed.
//!
//! - [`Boundary::Periodic`]: the grid is one period of a doubly periodic road. The
//!   displacement of a half-space under a uniform pressure is unbounded, so (as everywhere
//!   in periodic contact) `u` is measured from its mean plane: the `q = 0` term of the
//!   kernel is zero and `u` has zero mean. Then `delta` is the displacement of the **mean
//!   plane** of the deformed rubber surface from first contact, and
//!   `delta = h_max - mean(h) - mean(g)` holds exactly. This is the quantity the envelope
//!   model calls the mean displacement `wbar` (eq. 11): the belt's mean position measured
//!   from the highest peak.
//! - [`Boundary::Isolated`]: the pressure acts only on the grid of an isolated body (a
//!   Hertz indenter); `u` is the true half-space displacement, zero far away, and `delta`
//!   the displacement of the remote rubber (Hertz: `delta = a^2 / R`).
//!
//! ## Boussinesq kernel
//! In Fourier space, with `q` the wavenumber vector, the periodic kernel is
//!
//! $$ \hat u(\mathbf q) = \frac{2 \hat p(\mathbf q)}{E^\ast |\mathbf q|}, \qquad \hat u(0) = 0 , $$
//!
//! applied to the grid samples by real-to-complex FFTs (`realfft`). For an isolated body the
//! grid is zero padded to twice its size each way (Hockney) and the kernel is the real-space
//! displacement of a cell of uniform unit pressure (Love 1929):
//!
//! $$ G(x, y) = \frac{1}{\pi E^\ast} \Big[ F(x+a, y+b) - F(x+a, y-b) - F(x-a, y+b) + F(x-a, y-b) \Big],
//!    \qquad F(X, Y) = X \ln(Y + r) + Y \ln(X + r), \quad r = \sqrt{X^2 + Y^2}, $$
//!
//! with `a = dx / 2`, `b = dy / 2`; the convolution with the padded grid is then the exact
//! linear (non-periodic) convolution over the domain.
//!
//! ## Constrained conjugate gradient (Polonsky & Keer 1999)
//! With `K` the convolution, `I_c = {p > 0}` and `n_c = |I_c|`, each iteration computes
//!
//! $$ g = K p - h, \quad g \leftarrow g - \overline{g}_{I_c}, \quad G = \sum_{I_c} g^2, \quad
//!    t = g + \beta \frac{G}{G_{old}} t \ \text{on}\ I_c\ (0\ \text{elsewhere}), $$
//!
//! $$ r = K t, \quad r \leftarrow r - \overline{r}_{I_c}, \quad
//!    \tau = \frac{\sum_{I_c} g t}{\sum_{I_c} r t}, \quad p \leftarrow \max(p - \tau t, 0), $$
//!
//! then on `I_ol = {p = 0, g < 0}` (cells that penetrate without pressure) `p = -tau g`,
//! `beta = 0` if `I_ol` is not empty (the conjugate directions restart) and 1 otherwise, and
//! finally `p` is scaled to the prescribed mean. On convergence `g` is the gap and
//! `delta = h_max + mean_{I_c}(K p - h)`. The **residual** is the root mean square, over the
//! `n_c` contact cells, of the gap in contact and the penetration outside, relative to the
//! peak-to-valley height of the grid:
//!
//! $$ \varepsilon = \frac{1}{h_{max} - h_{min}} \sqrt{\frac{\sum_{I_c} g^2 + \sum_{p = 0, g < 0} g^2}{n_c}} ; $$
//!
//! the solver stops when `epsilon <= tolerance` (default `1e-8`) and returns
//! [`ContactError::NotConverged`] after [`ExactParams::max_iterations`].
//!
//! ## Full contact
//! On a periodic grid the full-contact solution is `p = pbar + L h` with `L` the inverse of
//! the kernel (`E* |q| / 2` in Fourier space); it is admissible while `p >= 0`, so the grid
//! has a full-contact limit `p_fc = max(-L h)` ([`ExactSolver::full_contact_pressure`]); a
//! mean pressure above it is refused ([`ContactError::AboveFullContact`]). An isolated body
//! has no such limit (the flat-punch pressure of the whole grid is positive).
//!
//! ## Determinism
//! Rows and columns of the FFTs and every element-wise pass are independent tasks; sums are
//! formed per row and added in row order. [`ExactParams::parallel`] chooses rayon or the
//! serial loop; both give the same bits (tested).
//!
//! ## Speed
//! `cargo bench -p contact-mech --bench exact_contact -- --warm-up-time 1 --measurement-time 3`
//! (seeded 512 x 512 particulate surface at 0.2 mm, 102.4 mm square; release; criterion mean
//! and its 95 % interval), on the project's 2-core machine, idle (load average 1.8):
//!
//! | case | rayon (2 threads) |
//! | --- | --- |
//! | one load, 2e5 Pa from a uniform start | 0.53 s (0.49-0.57) |
//! | the 7-pressure curve 1e4..2e6 Pa, warm-started | 3.83 s (3.54-4.13) |
//!
//! The 7-pressure curve is under the 6 s aimed at. With other builds loading the same machine
//! (load average 12-15) the figures were 2.34 s and 20.6 s, and the serial one-load case
//! 8.29 s (7.95-8.63).

mod compare;
mod fft;
mod islands;

pub use compare::{
    ComparePoint, Comparison, VariantComparison, compare, compare_variants, model_curve,
};

use ndarray::Array2;
use profile_core::{Parallelism, Surface};
use serde::{Deserialize, Serialize};

use crate::error::positive_finite;
use crate::{ContactError, TyreParams};
use fft::{Convolver, for_each_chunk, row_sums};

/// Smallest grid side accepted.
pub const MIN_SIDE: usize = 2;
/// Largest transform grid (cells, including the zero padding of [`Boundary::Isolated`]).
pub const MAX_CELLS: usize = 1 << 24;

/// Boundary condition of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Boundary {
    /// One period of a doubly periodic surface (the natural case for a patch of road).
    #[default]
    Periodic,
    /// An isolated body: the pressure acts on the grid only, zero padding (Hockney).
    Isolated,
}

/// Parameters of the exact solver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExactParams {
    /// Plane-strain modulus of the rubber E* = E / (1 - nu^2) (Pa); default that of
    /// [`TyreParams::default`] (4e7 Pa).
    pub e_star: f64,
    /// Relative residual at which the iteration stops (module doc); default 1e-8.
    pub tolerance: f64,
    /// Iterations before [`ContactError::NotConverged`]; default 10000.
    pub max_iterations: usize,
    /// Periodic (default) or isolated grid.
    pub boundary: Boundary,
    /// FFT rows/columns and element-wise passes on rayon's pool (default) or serially; the
    /// results are identical. Serialised as the boolean `parallel` (true: rayon).
    pub parallel: Parallelism,
    /// Keep the pressure and gap fields in [`ExactPoint::field`]; default false.
    pub keep_field: bool,
}

impl Default for ExactParams {
    fn default() -> Self {
        Self {
            e_star: TyreParams::default().e_star(),
            tolerance: 1e-8,
            max_iterations: 10_000,
            boundary: Boundary::Periodic,
            parallel: Parallelism::Rayon,
            keep_field: false,
        }
    }
}

impl ExactParams {
    /// Checks `e_star > 0`, `0 < tolerance < 1` and `max_iterations >= 1`.
    pub fn validate(&self) -> Result<(), ContactError> {
        positive_finite(
            "e_star",
            self.e_star,
            "the plane-strain modulus must be positive and finite",
        )?;
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(ContactError::InvalidArgument {
                name: "tolerance",
                value: self.tolerance,
                reason: "the relative tolerance must lie in (0, 1)",
            });
        }
        if self.max_iterations == 0 {
            return Err(ContactError::InvalidArgument {
                name: "max_iterations",
                value: 0.0,
                reason: "at least one iteration is needed",
            });
        }
        Ok(())
    }
}

/// Pressure and gap on the grid (`ny` rows by `nx` columns, as [`Surface::z`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExactField {
    /// Contact pressure (Pa), zero outside contact.
    pub pressure: Array2<f64>,
    /// Gap `g` (m), zero in contact to within the residual.
    pub gap: Array2<f64>,
}

/// The solution at one mean pressure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExactPoint {
    /// Mean pressure over the grid (Pa), as asked.
    pub pressure: f64,
    /// Approach `delta` (m) from first contact (module doc).
    pub approach: f64,
    /// Mean gap over the grid (m).
    pub mean_gap: f64,
    /// Fraction of the grid cells in contact (`p > 0`).
    pub contact_fraction: f64,
    /// Number of 4-connected contact islands (periodic edges join on a periodic grid).
    pub islands: usize,
    /// Largest contact pressure (Pa).
    pub max_pressure: f64,
    /// Conjugate-gradient iterations.
    pub iterations: usize,
    /// Final relative residual (module doc).
    pub residual: f64,
    /// The fields, when [`ExactParams::keep_field`] is set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<ExactField>,
}

/// Solutions at several mean pressures, each started from the previous one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExactCurve {
    /// One point per pressure, in the order asked.
    pub points: Vec<ExactPoint>,
    /// Grid columns (along `x`).
    pub nx: usize,
    /// Grid rows (along `y`).
    pub ny: usize,
    /// Spacing along `x` (m).
    pub dx: f64,
    /// Spacing along `y` (m).
    pub dy: f64,
    /// Plane-strain modulus used (Pa).
    pub e_star: f64,
    /// Boundary condition used.
    pub boundary: Boundary,
    /// Full-contact limit of a periodic grid (Pa); `None` for an isolated body.
    pub full_contact_pressure: Option<f64>,
}

/// The exact contact solver on one grid: plans, kernel and working arrays, reused by every
/// load.
pub struct ExactSolver {
    params: ExactParams,
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    h: Vec<f64>,
    h_max: f64,
    peak_to_valley: f64,
    full_contact: Option<f64>,
    conv: Convolver,
    p: Vec<f64>,
    w: Vec<f64>,
    g: Vec<f64>,
    t: Vec<f64>,
    r: Vec<f64>,
}

impl std::fmt::Debug for ExactSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExactSolver")
            .field("nx", &self.nx)
            .field("ny", &self.ny)
            .field("dx", &self.dx)
            .field("dy", &self.dy)
            .field("params", &self.params)
            .field("full_contact_pressure", &self.full_contact)
            .finish_non_exhaustive()
    }
}

impl ExactSolver {
    /// A solver on the heights of a surface.
    pub fn new(surface: &Surface, params: ExactParams) -> Result<Self, ContactError> {
        let (nx, ny) = (surface.nx(), surface.ny());
        check_grid(nx, ny, params.boundary)?;
        let heights: Vec<f64> = surface.z.iter().copied().collect();
        Self::from_grid(&heights, nx, ny, surface.dx, surface.dy, params)
    }

    /// A solver on `ny` rows of `nx` heights (row-major, metres) at spacings `dx`, `dy`.
    pub fn from_grid(
        heights: &[f64],
        nx: usize,
        ny: usize,
        dx: f64,
        dy: f64,
        params: ExactParams,
    ) -> Result<Self, ContactError> {
        params.validate()?;
        for (name, v) in [("dx", dx), ("dy", dy)] {
            positive_finite(name, v, "the grid spacing must be positive and finite")?;
        }
        check_grid(nx, ny, params.boundary)?;
        if heights.len() != nx * ny {
            return Err(ContactError::GridShape {
                len: heights.len(),
                nx,
                ny,
            });
        }
        if let Some(k) = heights.iter().position(|v| !v.is_finite()) {
            return Err(ContactError::NonFiniteHeight {
                row: k / nx,
                column: k % nx,
                value: heights[k],
            });
        }
        let h_max = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let h_min = heights.iter().copied().fold(f64::INFINITY, f64::min);
        if h_max <= h_min {
            return Err(ContactError::FlatSurface { height: h_max });
        }
        let e_star = params.e_star;
        let conv = match params.boundary {
            Boundary::Periodic => {
                let mut conv = Convolver::new(nx, ny, nx, ny, params.parallel);
                let spectrum = periodic_spectrum(nx, ny, dx, dy);
                conv.set_kernel_spectrum(|kx, ky| {
                    let q = spectrum(kx, ky);
                    if q > 0.0 { 2.0 / (e_star * q) } else { 0.0 }
                });
                conv
            }
            Boundary::Isolated => {
                let (mx, my) = (2 * nx, 2 * ny);
                let mut conv = Convolver::new(mx, my, nx, ny, params.parallel);
                let mut g = vec![0.0; mx * my];
                let (a, b) = (0.5 * dx, 0.5 * dy);
                for j in 0..my {
                    let y = wrap(j, my) as f64 * dy;
                    for i in 0..mx {
                        let x = wrap(i, mx) as f64 * dx;
                        g[j * mx + i] = love(x, y, a, b) / (std::f64::consts::PI * e_star);
                    }
                }
                conv.set_kernel_real(&g);
                conv
            }
        };
        let full_contact = match params.boundary {
            Boundary::Periodic => Some(full_contact_limit(heights, nx, ny, dx, dy, &params)),
            Boundary::Isolated => None,
        };
        let n = nx * ny;
        Ok(Self {
            params,
            nx,
            ny,
            dx,
            dy,
            h: heights.to_vec(),
            h_max,
            peak_to_valley: h_max - h_min,
            full_contact,
            conv,
            p: vec![0.0; n],
            w: vec![0.0; n],
            g: vec![0.0; n],
            t: vec![0.0; n],
            r: vec![0.0; n],
        })
    }

    /// Grid `(nx, ny)`.
    pub fn grid(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// The parameters.
    pub fn params(&self) -> &ExactParams {
        &self.params
    }

    /// Transform grid `(nx, ny)`: the grid, or twice it each way for [`Boundary::Isolated`].
    pub fn transform_grid(&self) -> (usize, usize) {
        self.conv.grid()
    }

    /// Full-contact limit of a periodic grid (Pa, module doc); `None` when isolated.
    pub fn full_contact_pressure(&self) -> Option<f64> {
        self.full_contact
    }

    /// The solution at mean pressure `pressure` (Pa), started from a uniform pressure.
    pub fn solve(&mut self, pressure: f64) -> Result<ExactPoint, ContactError> {
        self.check_pressure(pressure)?;
        self.p.fill(pressure);
        self.iterate(pressure)
    }

    /// Solutions at each pressure in turn; each load starts from the previous solution
    /// scaled to the new mean pressure. Every pressure is checked before the first solve.
    pub fn curve(&mut self, pressures: &[f64]) -> Result<ExactCurve, ContactError> {
        for &p in pressures {
            self.check_pressure(p)?;
        }
        let mut points = Vec::with_capacity(pressures.len());
        for (k, &p) in pressures.iter().enumerate() {
            if k == 0 {
                self.p.fill(p);
            }
            // `iterate` scales the previous solution to the new mean.
            points.push(self.iterate(p)?);
        }
        Ok(ExactCurve {
            points,
            nx: self.nx,
            ny: self.ny,
            dx: self.dx,
            dy: self.dy,
            e_star: self.params.e_star,
            boundary: self.params.boundary,
            full_contact_pressure: self.full_contact,
        })
    }

    fn check_pressure(&self, pressure: f64) -> Result<(), ContactError> {
        if !(pressure.is_finite() && pressure > 0.0) {
            return Err(ContactError::NonPositivePressure { pressure });
        }
        if let Some(limit) = self.full_contact
            && pressure > limit
        {
            return Err(ContactError::AboveFullContact { pressure, limit });
        }
        Ok(())
    }

    /// The constrained conjugate gradient from the current `self.p` (module doc).
    fn iterate(&mut self, pressure: f64) -> Result<ExactPoint, ContactError> {
        let (nx, ny) = (self.nx, self.ny);
        let par = self.params.parallel;
        let target = pressure * (nx * ny) as f64;
        scale_to(par, &mut self.p, nx, target);
        let mut conjugate = false;
        let mut g_old = 1.0;
        let mut iterations = 0;
        loop {
            self.conv.apply(&self.p, &mut self.w);
            let (p, w, h) = (&self.p, &self.w, &self.h);
            let [nc, sum_g] = row_sums(par, ny, |j| {
                let mut s = [0.0; 2];
                for k in j * nx..(j + 1) * nx {
                    if p[k] > 0.0 {
                        s[0] += 1.0;
                        s[1] += w[k] - h[k];
                    }
                }
                s
            });
            let g_bar = sum_g / nc;
            let [big_g, violation] = map_rows(par, &mut self.g, nx, |j, g| {
                let mut s = [0.0; 2];
                for (i, gk) in g.iter_mut().enumerate() {
                    let k = j * nx + i;
                    *gk = w[k] - h[k] - g_bar;
                    if p[k] > 0.0 {
                        s[0] += *gk * *gk;
                    } else if *gk < 0.0 {
                        s[1] += *gk * *gk;
                    }
                }
                s
            });
            let residual = ((big_g + violation) / nc).sqrt() / self.peak_to_valley;
            if residual <= self.params.tolerance {
                return Ok(self.point(pressure, g_bar, nc, iterations, residual));
            }
            if iterations >= self.params.max_iterations || !residual.is_finite() {
                return Err(ContactError::NotConverged {
                    pressure,
                    iterations,
                    residual,
                    tolerance: self.params.tolerance,
                });
            }
            iterations += 1;
            // Search direction on the contact set.
            let beta = if conjugate { big_g / g_old } else { 0.0 };
            g_old = big_g;
            let g = &self.g;
            map_rows(par, &mut self.t, nx, |j, t| {
                for (i, tk) in t.iter_mut().enumerate() {
                    let k = j * nx + i;
                    *tk = if p[k] > 0.0 { g[k] + beta * *tk } else { 0.0 };
                }
                [0.0; 0]
            });
            self.conv.apply(&self.t, &mut self.r);
            let (t, r) = (&self.t, &self.r);
            let [sum_r] = row_sums(par, ny, |j| {
                let mut s = 0.0;
                for k in j * nx..(j + 1) * nx {
                    if p[k] > 0.0 {
                        s += r[k];
                    }
                }
                [s]
            });
            let r_bar = sum_r / nc;
            let [gt, rt] = row_sums(par, ny, |j| {
                let mut s = [0.0; 2];
                for k in j * nx..(j + 1) * nx {
                    if p[k] > 0.0 {
                        s[0] += g[k] * t[k];
                        s[1] += (r[k] - r_bar) * t[k];
                    }
                }
                s
            });
            let tau = gt / rt;
            if !(tau.is_finite() && tau > 0.0) {
                return Err(ContactError::NotConverged {
                    pressure,
                    iterations,
                    residual,
                    tolerance: self.params.tolerance,
                });
            }
            // Step, projection on p >= 0, and pressure on the penetrating cells.
            let [overlap] = map_rows(par, &mut self.p, nx, |j, p| {
                let mut s = 0.0;
                for (i, pk) in p.iter_mut().enumerate() {
                    let k = j * nx + i;
                    if *pk > 0.0 {
                        *pk = (*pk - tau * t[k]).max(0.0);
                    } else if g[k] < 0.0 {
                        *pk = -tau * g[k];
                        s += 1.0;
                    }
                }
                [s]
            });
            conjugate = overlap == 0.0;
            scale_to(par, &mut self.p, nx, target);
        }
    }

    fn point(
        &self,
        pressure: f64,
        g_bar: f64,
        nc: f64,
        iterations: usize,
        residual: f64,
    ) -> ExactPoint {
        let (nx, ny) = (self.nx, self.ny);
        let n = (nx * ny) as f64;
        let par = self.params.parallel;
        let g = &self.g;
        let [sum_gap] = row_sums(par, ny, |j| [g[j * nx..(j + 1) * nx].iter().sum()]);
        let max_pressure = self.p.iter().copied().fold(0.0, f64::max);
        let mask: Vec<bool> = self.p.iter().map(|&v| v > 0.0).collect();
        let islands =
            islands::count_islands(&mask, nx, ny, self.params.boundary == Boundary::Periodic);
        let field = self.params.keep_field.then(|| ExactField {
            pressure: Array2::from_shape_vec((ny, nx), self.p.clone())
                .expect("the field has ny * nx cells"),
            gap: Array2::from_shape_vec((ny, nx), self.g.clone())
                .expect("the field has ny * nx cells"),
        });
        ExactPoint {
            pressure,
            approach: self.h_max + g_bar,
            mean_gap: sum_gap / n,
            contact_fraction: nc / n,
            islands,
            max_pressure,
            iterations,
            residual,
            field,
        }
    }
}

/// Refuses grids below [`MIN_SIDE`] or with a transform grid above [`MAX_CELLS`] (checked
/// before anything is allocated).
fn check_grid(nx: usize, ny: usize, boundary: Boundary) -> Result<(), ContactError> {
    if nx < MIN_SIDE || ny < MIN_SIDE {
        return Err(ContactError::GridTooSmall {
            nx,
            ny,
            min: MIN_SIDE,
        });
    }
    let pad = match boundary {
        Boundary::Periodic => 1,
        Boundary::Isolated => 4,
    };
    let cells = nx.checked_mul(ny).and_then(|c| c.checked_mul(pad));
    match cells {
        Some(c) if c <= MAX_CELLS => Ok(()),
        _ => Err(ContactError::GridTooLarge {
            nx,
            ny,
            cells: cells.unwrap_or(usize::MAX),
            max_cells: MAX_CELLS,
        }),
    }
}

/// `|q|` (1/m) of the periodic grid at spectrum index `(kx, ky)`, `kx` in `0..=nx/2`.
fn periodic_spectrum(nx: usize, ny: usize, dx: f64, dy: f64) -> impl Fn(usize, usize) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let (lx, ly) = (nx as f64 * dx, ny as f64 * dy);
    move |kx, ky| {
        let qx = two_pi * kx as f64 / lx;
        let qy = two_pi * wrap(ky, ny) as f64 / ly;
        qx.hypot(qy)
    }
}

/// Signed offset of index `k` on a periodic grid of `n`: `k` below `n/2`, `k - n` above
/// (the Nyquist index `n/2` of an even grid stays positive).
fn wrap(k: usize, n: usize) -> i64 {
    if 2 * k <= n {
        k as i64
    } else {
        k as i64 - n as i64
    }
}

/// `pi E*` times the displacement at `(x, y)` from a unit pressure on the cell
/// `[-a, a] x [-b, b]` (Love 1929; module doc).
fn love(x: f64, y: f64, a: f64, b: f64) -> f64 {
    f_love(x + a, y + b) - f_love(x + a, y - b) - f_love(x - a, y + b) + f_love(x - a, y - b)
}

/// `F(X, Y) = X ln(Y + r) + Y ln(X + r)`, with `s + r` formed without cancellation for
/// negative `s` and the `0 ln 0` terms as their limit 0.
fn f_love(x: f64, y: f64) -> f64 {
    let r = x.hypot(y);
    let ln_plus = |s: f64, other: f64| {
        if s >= 0.0 {
            (s + r).ln()
        } else {
            (other * other / (r - s)).ln()
        }
    };
    let mut v = 0.0;
    if x != 0.0 {
        v += x * ln_plus(y, x);
    }
    if y != 0.0 {
        v += y * ln_plus(x, y);
    }
    v
}

/// `max(-L h)` with `L` of spectrum `E* |q| / 2` (module doc).
fn full_contact_limit(
    heights: &[f64],
    nx: usize,
    ny: usize,
    dx: f64,
    dy: f64,
    params: &ExactParams,
) -> f64 {
    let mut conv = Convolver::new(nx, ny, nx, ny, params.parallel);
    let spectrum = periodic_spectrum(nx, ny, dx, dy);
    let e_star = params.e_star;
    conv.set_kernel_spectrum(|kx, ky| 0.5 * e_star * spectrum(kx, ky));
    let mut lh = vec![0.0; nx * ny];
    conv.apply(heights, &mut lh);
    lh.iter().map(|v| -v).fold(f64::NEG_INFINITY, f64::max)
}

/// Applies `f(row, values)` to each row of `data` and adds the per-row results in order.
fn map_rows<const K: usize>(
    par: Parallelism,
    data: &mut [f64],
    nx: usize,
    f: impl Fn(usize, &mut [f64]) -> [f64; K] + Sync + Send,
) -> [f64; K] {
    let ny = data.len() / nx;
    let mut partial = vec![[0.0; K]; ny];
    {
        let cells: Vec<(&mut [f64], &mut [f64; K])> =
            data.chunks_mut(nx).zip(partial.iter_mut()).collect();
        if par.is_rayon() {
            use rayon::prelude::*;
            cells
                .into_par_iter()
                .enumerate()
                .for_each(|(j, (row, out))| *out = f(j, row));
        } else {
            for (j, (row, out)) in cells.into_iter().enumerate() {
                *out = f(j, row);
            }
        }
    }
    let mut total = [0.0; K];
    for p in &partial {
        for k in 0..K {
            total[k] += p[k];
        }
    }
    total
}

/// Scales `p` so that its sum is `target`.
fn scale_to(par: Parallelism, p: &mut [f64], nx: usize, target: f64) {
    let ny = p.len() / nx;
    let [sum] = row_sums(par, ny, |j| [p[j * nx..(j + 1) * nx].iter().sum()]);
    let s = target / sum;
    for_each_chunk(
        par,
        p,
        nx,
        || (),
        |_, _, row| {
            for v in row {
                *v *= s;
            }
        },
    );
}

/// The centred window of `lx` by `ly` metres of a surface (rounded to whole cells, at least
/// [`MIN_SIDE`] each way); refuses a window larger than the surface.
pub fn centred_window(surface: &Surface, lx: f64, ly: f64) -> Result<Surface, ContactError> {
    let (nx, ny) = (surface.nx(), surface.ny());
    let cells = |name: &'static str, len: f64, d: f64, n: usize| {
        positive_finite(name, len, "the window must be positive and finite (m)")?;
        let m = (len / d).round();
        if m > n as f64 {
            return Err(ContactError::InvalidArgument {
                name,
                value: len,
                reason: "the window is larger than the surface",
            });
        }
        Ok((m as usize).max(MIN_SIDE).min(n))
    };
    let mx = cells("window lx", lx, surface.dx, nx)?;
    let my = cells("window ly", ly, surface.dy, ny)?;
    let (i0, j0) = ((nx - mx) / 2, (ny - my) / 2);
    let z = Array2::from_shape_fn((my, mx), |(j, i)| surface.z[[j0 + j, i0 + i]]);
    Ok(Surface {
        dx: surface.dx,
        dy: surface.dy,
        z,
    })
}
