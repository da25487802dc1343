//! The static belt solution in the contact patch (eq. 16-19, figure 11).
//!
//! ## Equation
//!
//! A unit width of belt under tension `N`, rolling steadily at speed `c_r`, on sidewalls of
//! stiffness per area `K_w`, pressed onto the road through the tread in series with the road's
//! static contact stiffness (eq. 16-18):
//!
//! $$ N^\prime w^{\prime\prime} - \bigl(K_w + K_t(x)\bigr) w = -K_t(x)\ w_{s0}(x), \qquad
//!    N^\prime = N\Bigl(1 - \frac{c_r^2}{c^2}\Bigr),\quad c^2 = \frac{N}{M}, $$
//!
//! $$ K_t = \frac{K_{tr} K_{s0}}{K_{tr} + K_{s0}} \ \text{in contact},\quad 0 \ \text{outside},
//!    \qquad w_{s0}(x) = \delta - \frac{x^2}{2a}, $$
//!
//! with `w -> 0` far from the patch. The pressure is `p_s = K_t (w_s0 - w)`. `c_r >= c` has no
//! steady decaying solution and is refused ([`FdError::SpeedAtOrAboveWaveSpeed`]).
//!
//! ## Contact patch
//!
//! [`PatchModel::Contact`] (default): the patch is where `w_s0 - w > 0`, found by iterating
//! the active set to a fixed point (a semi-smooth Newton iteration for the equation
//! `N' w'' - K_w w + K_t max(0, w_s0 - w) = 0`; the matrix is a symmetric M-matrix, so the
//! iteration settles in a few steps). The pressure is never negative and falls to zero at the
//! edges, which are located by linear interpolation of `w_s0 - w` between nodes.
//!
//! [`PatchModel::Fixed`] (the paper's variant): contact exactly on `|x| <= L_s/2` with
//! `w_s0 = L_s^2/(8a) (1 - (2x/L_s)^2)`, i.e. `delta = L_s^2/(8a)`; the pressure may be
//! negative near the edges. `K_t` at a node is weighted by the share of its cell inside the
//! patch, so a node on the patch edge carries `K_t/2` and the scheme stays second order.
//!
//! ## Discretisation
//!
//! Central differences on a uniform grid `x_i = i h`, `|i| <= M`, with `w = 0` at `|i| = M`;
//! the tridiagonal system is symmetric positive definite and is solved with faer's sparse
//! Cholesky factorisation (the symbolic factorisation is computed once per grid and reused by
//! every active-set iteration and every load step). The domain half-length is
//! `X = l_max + k / g_0`, `l_max = sqrt(2 a delta)` the geometric half-contact (the patch lies
//! inside it because `w >= 0`), `g_0 = sqrt(K_w / N')` the decay rate of the free belt and
//! `k = 20` decay lengths by default: the truncation changes `w` by about `e^{-k} = 2e-9` of
//! its peak.
//!
//! ## Load case
//!
//! [`LoadCase::Approach`] fixes `delta`; [`LoadCase::Load`] finds `delta` so that the wheel
//! load `F = b * integral(p dx)` (trapezoidal rule) matches to 1e-7 relative: `F(delta)` is
//! continuous and increasing, bracketed by doubling from a Winkler estimate and refined by the
//! Illinois variant of regula falsi. For the fixed patch the load case sets `L_s`
//! (`L_s = sqrt(8 a delta)`).
//!
//! ## Road
//!
//! The static envelope `w_s(x)` is the texture penetration at `p_s(x)` from the road's law
//! ([`RoadLaw::static_envelope`], eq. 15 or the computed table), `K_s = p_s / w_s` (eq. 19)
//! and `K_d = K_d(w_s)` (eq. 13); all three are zero where `p_s <= 0`.

use contact_mech::TyreParams;
use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};
use serde::{Deserialize, Serialize};

use crate::error::{FdError, POSITIVE_FINITE, Result, positive_finite};
use crate::road_law::RoadLaw;

/// How the load is set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadCase {
    /// Approach `delta` (m) of the undeformed tyre circle into the road.
    Approach(f64),
    /// Wheel load `F` (N); `delta` is found so that `b * integral(p dx) = F`.
    Load(f64),
}

/// Which contact patch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PatchModel {
    /// The patch is where the pressure is positive (active set; default).
    Contact,
    /// The paper's fixed patch `|x| <= L_s/2`, `w_s0 = L_s^2/(8a) (1 - (2x/L_s)^2)`.
    Fixed,
}

/// Finite-difference grid of the static solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// Node spacing `h` (m). Default 2.5e-4 (400 nodes over a 0.1 m patch).
    pub spacing: f64,
    /// Decay lengths `k` of the free belt kept beyond the geometric patch. Default 20.
    pub decay_lengths: f64,
}

impl Default for Grid {
    fn default() -> Self {
        Self {
            spacing: 2.5e-4,
            decay_lengths: 20.0,
        }
    }
}

/// Parameters of [`solve_static`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticParams {
    /// Tyre (tension `N`, mass `M`, sidewall `K_w`, width `b`, radius `a`, tread `E/h`).
    pub tyre: TyreParams,
    /// Rolling speed `c_r` (m/s). Default 50 km/h = 13.89 m/s (an estimate: the paper gives
    /// no speed).
    pub speed: f64,
    /// Static contact stiffness of the road `K_s0` (N/m^3). Default 4.25e8 (the paper's);
    /// in the command it is the secant stiffness of the road's curve at 2e5 Pa.
    pub static_contact_stiffness: f64,
    /// Load case. Default 2500 N (the paper's).
    pub load: LoadCase,
    /// Contact patch model. Default [`PatchModel::Contact`].
    pub patch: PatchModel,
    /// Grid.
    pub grid: Grid,
    /// Cap on the active-set iterations. Default 200.
    pub max_iterations: usize,
}

impl Default for StaticParams {
    fn default() -> Self {
        Self {
            tyre: TyreParams::default(),
            speed: 50.0 / 3.6,
            static_contact_stiffness: crate::paper::STATIC_CONTACT_STIFFNESS,
            load: LoadCase::Load(crate::paper::LOAD),
            patch: PatchModel::Contact,
            grid: Grid::default(),
            max_iterations: 200,
        }
    }
}

impl StaticParams {
    /// Effective tension `N' = N (1 - c_r^2/c^2)` (N/m); refuses `c_r >= c`.
    pub fn effective_tension(&self) -> Result<f64> {
        let c = self.tyre.wave_speed();
        if !(self.speed.is_finite() && self.speed >= 0.0) {
            return Err(FdError::InvalidParameter {
                name: "speed",
                value: self.speed,
                reason: "must be non-negative and finite",
            });
        }
        if self.speed >= c {
            return Err(FdError::SpeedAtOrAboveWaveSpeed {
                speed: self.speed,
                wave_speed: c,
            });
        }
        Ok(self.tyre.tension * (1.0 - (self.speed / c).powi(2)))
    }

    /// Tread in series with the road: `K_t = K_tr K_s0 / (K_tr + K_s0)` (N/m^3).
    pub fn contact_stiffness(&self) -> f64 {
        let ktr = self.tyre.tread_stiffness();
        let ks = self.static_contact_stiffness;
        ktr * ks / (ktr + ks)
    }

    /// Checks every parameter the static solution uses.
    pub fn validate(&self) -> Result<()> {
        self.tyre.validate()?;
        positive_finite("tension", self.tyre.tension, POSITIVE_FINITE)?;
        positive_finite(
            "sidewall_stiffness",
            self.tyre.sidewall_stiffness,
            POSITIVE_FINITE,
        )?;
        positive_finite(
            "static_contact_stiffness",
            self.static_contact_stiffness,
            POSITIVE_FINITE,
        )?;
        crate::limits::check_grid_spacing(self.grid.spacing)?;
        positive_finite(
            "grid.decay_lengths",
            self.grid.decay_lengths,
            POSITIVE_FINITE,
        )?;
        let (name, value) = match self.load {
            LoadCase::Approach(d) => ("approach", d),
            LoadCase::Load(f) => ("load", f),
        };
        positive_finite(name, value, POSITIVE_FINITE)?;
        if let LoadCase::Approach(d) = self.load {
            if d >= self.tyre.radius / 8.0 {
                return Err(FdError::InvalidParameter {
                    name: "approach",
                    value: d,
                    reason: "must be below radius/8 (the small-displacement model)",
                });
            }
        }
        self.effective_tension()?;
        Ok(())
    }
}

/// The static belt solution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticSolution {
    /// Node positions `x` (m), the patch centre at 0.
    pub x: Vec<f64>,
    /// Belt displacement `w(x)` (m, positive into the tyre).
    pub w: Vec<f64>,
    /// Input displacement `w_s0(x)` (m).
    pub input: Vec<f64>,
    /// Static pressure `p_s(x)` (Pa).
    pub pressure: Vec<f64>,
    /// Static envelope `w_s(x)` (m): texture penetration at `p_s`.
    pub static_envelope: Vec<f64>,
    /// Static stiffness `K_s = p_s / w_s` (N/m^3), eq. 19.
    pub k_static: Vec<f64>,
    /// Dynamic stiffness `K_d(w_s)` (N/m^3), eq. 13.
    pub k_dynamic: Vec<f64>,
    /// Wheel load `b * integral(p dx)` (N).
    pub load: f64,
    /// Contact length (m).
    pub contact_length: f64,
    /// Leading and trailing patch edges (m).
    pub edges: (f64, f64),
    /// Approach `delta` (m).
    pub approach: f64,
    /// Peak pressure (Pa).
    pub peak_pressure: f64,
    /// Mean pressure `load / (b * contact_length)` (Pa).
    pub mean_pressure: f64,
    /// Active-set iterations of the final solve.
    pub iterations: usize,
    /// Load-search steps (0 for a given approach).
    pub load_iterations: usize,
    /// Effective tension `N'` (N/m).
    pub effective_tension: f64,
    /// Tread-road contact stiffness `K_t` (N/m^3).
    pub contact_stiffness: f64,
    /// Node spacing (m).
    pub spacing: f64,
}

impl StaticSolution {
    /// The patch on the road's spacing: nodes `x_j = j dx` strictly inside the contact
    /// (`edges.0 < x_j < edges.1`) where the static pressure is positive, with the static
    /// envelope `w_s` and pressure `p_s` linearly interpolated. The belt grid of the short-wavelength force evaluation (eq. 22): outside
    /// these nodes the penetration is zero. Returns `(x, w_s, p_s)`.
    pub fn sample_patch(&self, dx: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (mut xs, mut ws, mut ps) = (Vec::new(), Vec::new(), Vec::new());
        if !(dx.is_finite() && dx > 0.0) || self.contact_length <= 0.0 {
            return (xs, ws, ps);
        }
        let first = (self.edges.0 / dx).floor() as i64 + 1;
        let last = (self.edges.1 / dx).ceil() as i64 - 1;
        for k in first..=last {
            let x = k as f64 * dx;
            let p = interpolate_uniform(&self.x, &self.pressure, x);
            // a node in contact: the static pressure is positive (the static envelope may be
            // negative where a road law's first contact stands above its reference)
            if p > 0.0 {
                xs.push(x);
                ws.push(interpolate_uniform(&self.x, &self.static_envelope, x));
                ps.push(p);
            }
        }
        (xs, ws, ps)
    }
}

/// Linear interpolation of `ys` on the uniform ascending grid `xs` (spacing
/// `(x_last - x_0) / (n - 1)`): exact at the nodes, the end nodes included, and zero strictly
/// outside `[x_0, x_last]` or on a grid of fewer than two nodes. The static patch and the
/// belt dynamics read their grids with it.
pub(crate) fn interpolate_uniform(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len().min(ys.len());
    if n < 2 || !(x >= xs[0] && x <= xs[n - 1]) {
        return 0.0;
    }
    let h = (xs[n - 1] - xs[0]) / (n - 1) as f64;
    let t = (x - xs[0]) / h;
    let i = (t.floor().max(0.0) as usize).min(n - 2);
    let f = t - i as f64;
    ys[i] * (1.0 - f) + ys[i + 1] * f
}

/// The belt system on one grid: node positions and the symbolic factorisation.
struct Belt {
    h: f64,
    x: Vec<f64>,
    n_prime: f64,
    k_w: f64,
    k_t: f64,
    symbolic: SymbolicLlt<usize>,
}

impl Belt {
    fn new(params: &StaticParams, half_length: f64) -> Result<Self> {
        let h = params.grid.spacing;
        let n_prime = params.effective_tension()?;
        let m = crate::limits::check_count(
            "static belt nodes",
            2.0 * (half_length / h).ceil() + 1.0,
            crate::limits::MAX_BELT_NODES,
            "use a coarser --grid-spacing",
        )? / 2;
        if m < 2 {
            return Err(FdError::InvalidParameter {
                name: "grid.spacing",
                value: h,
                reason: "coarser than the domain",
            });
        }
        let x: Vec<f64> = (0..=2 * m).map(|i| (i as f64 - m as f64) * h).collect();
        let belt = Self {
            h,
            x,
            n_prime,
            k_w: params.tyre.sidewall_stiffness,
            k_t: params.contact_stiffness(),
            symbolic: SymbolicLlt::try_new(
                Self::matrix(2 * m - 1, 1.0, 1.0, &vec![0.0; 2 * m - 1])?.symbolic(),
                Side::Lower,
            )
            .map_err(|e| FdError::Solver(format!("{e:?}")))?,
        };
        Ok(belt)
    }

    /// Lower triangle of the SPD matrix `-N' D2 + K_w + kt_i` on the interior unknowns.
    fn matrix(n: usize, off: f64, diag: f64, kt: &[f64]) -> Result<SparseColMat<usize, f64>> {
        let mut t = Vec::with_capacity(2 * n);
        for i in 0..n {
            t.push(Triplet::new(i, i, diag + kt[i]));
            if i + 1 < n {
                t.push(Triplet::new(i + 1, i, -off));
            }
        }
        SparseColMat::try_new_from_triplets(n, n, &t).map_err(|e| FdError::Solver(format!("{e:?}")))
    }

    /// Solves with coefficient `kt_i` (N/m^3) at each node; `w = 0` on the two boundary nodes.
    fn solve(&self, kt: &[f64], w_s0: &[f64]) -> Result<Vec<f64>> {
        let n = self.x.len() - 2;
        let off = self.n_prime / (self.h * self.h);
        let a = Self::matrix(n, off, 2.0 * off + self.k_w, &kt[1..=n])?;
        let llt = Llt::try_new_with_symbolic(self.symbolic.clone(), a.as_ref(), Side::Lower)
            .map_err(|e| FdError::Solver(format!("{e:?}")))?;
        let rhs = faer::Col::<f64>::from_fn(n, |i| kt[i + 1] * w_s0[i + 1]);
        let sol = llt.solve(&rhs);
        let mut w = vec![0.0; n + 2];
        for i in 0..n {
            w[i + 1] = sol[i];
        }
        Ok(w)
    }
}

/// One solve at a given approach: belt, input, coefficient, iterations.
struct Solved {
    w: Vec<f64>,
    w_s0: Vec<f64>,
    weight: Vec<f64>,
    iterations: usize,
}

fn solve_at(params: &StaticParams, belt: &Belt, delta: f64) -> Result<Solved> {
    let a = params.tyre.radius;
    let w_s0: Vec<f64> = belt.x.iter().map(|x| delta - x * x / (2.0 * a)).collect();
    match params.patch {
        PatchModel::Fixed => {
            let l = (2.0 * a * delta).sqrt();
            let h = belt.h;
            let weight: Vec<f64> = belt
                .x
                .iter()
                .map(|&x| {
                    let lo = (x - 0.5 * h).max(-l);
                    let hi = (x + 0.5 * h).min(l);
                    ((hi - lo) / h).clamp(0.0, 1.0)
                })
                .collect();
            let kt: Vec<f64> = weight.iter().map(|f| f * belt.k_t).collect();
            let w = belt.solve(&kt, &w_s0)?;
            Ok(Solved {
                w,
                w_s0,
                weight,
                iterations: 1,
            })
        }
        PatchModel::Contact => {
            let mut active: Vec<bool> = w_s0.iter().map(|&g| g > 0.0).collect();
            for it in 1..=params.max_iterations {
                let kt: Vec<f64> = active
                    .iter()
                    .map(|&on| if on { belt.k_t } else { 0.0 })
                    .collect();
                let w = belt.solve(&kt, &w_s0)?;
                let mut changed = 0;
                for i in 0..w.len() {
                    let on = w_s0[i] - w[i] > 0.0;
                    if on != active[i] {
                        changed += 1;
                        active[i] = on;
                    }
                }
                if changed == 0 {
                    let weight = active.iter().map(|&on| f64::from(u8::from(on))).collect();
                    return Ok(Solved {
                        w,
                        w_s0,
                        weight,
                        iterations: it,
                    });
                }
                if it == params.max_iterations {
                    return Err(FdError::ActiveSetNotConverged {
                        iterations: it,
                        changed,
                    });
                }
            }
            Err(FdError::ActiveSetNotConverged {
                iterations: 0,
                changed: 0,
            })
        }
    }
}

/// Load `b * integral(p dx)` of a solve (trapezoidal rule; for the fixed patch, the edge
/// nodes carry half weight, the one-sided trapezoid of the patch).
fn load_of(params: &StaticParams, belt: &Belt, s: &Solved) -> f64 {
    let sum: f64 = (0..s.w.len())
        .map(|i| s.weight[i] * belt.k_t * (s.w_s0[i] - s.w[i]))
        .sum();
    params.tyre.width * belt.h * sum
}

fn half_length(params: &StaticParams, delta: f64) -> Result<f64> {
    let n_prime = params.effective_tension()?;
    let g0 = (params.tyre.sidewall_stiffness / n_prime).sqrt();
    Ok((2.0 * params.tyre.radius * delta).sqrt() + params.grid.decay_lengths / g0)
}

/// Solves the static belt problem (eq. 16-18) and evaluates the road's static envelope and
/// stiffnesses in the patch (eq. 19, 13).
///
/// ```
/// use tyre_fd::road_law::LinearRoadLaw;
/// use tyre_fd::static_patch::{solve_static, StaticParams};
/// let law = LinearRoadLaw { static_stiffness: 4.25e8, dynamic_stiffness: 1.5e9 };
/// let s = solve_static(&StaticParams::default(), &law).unwrap();
/// assert!((s.load - 2500.0).abs() < 2500.0 * 1e-6);
/// assert!(s.contact_length > 0.08 && s.contact_length < 0.13);
/// ```
pub fn solve_static(params: &StaticParams, law: &dyn RoadLaw) -> Result<StaticSolution> {
    params.validate()?;
    let (delta, belt, solved, load_iterations) = match params.load {
        LoadCase::Approach(delta) => {
            let belt = Belt::new(params, half_length(params, delta)?)?;
            let s = solve_at(params, &belt, delta)?;
            (delta, belt, s, 0)
        }
        LoadCase::Load(target) => find_approach(params, target)?,
    };
    Ok(finish(params, law, delta, &belt, solved, load_iterations))
}

/// Brackets and refines `delta` for the wheel load `target`.
fn find_approach(params: &StaticParams, target: f64) -> Result<(f64, Belt, Solved, usize)> {
    let a = params.tyre.radius;
    let delta_max = a / 8.0;
    // Winkler estimate with K_t over the whole geometric patch: F ~ b K_t (4/3) delta l,
    // l = sqrt(2 a delta); the belt spreads the load, so the estimate is low: start at half.
    let kt = params.contact_stiffness();
    let b = params.tyre.width;
    let est = (target * 3.0 / (4.0 * b * kt * (2.0 * a).sqrt())).powf(2.0 / 3.0);
    let mut hi = (0.5 * est).clamp(1e-9, delta_max);
    // Each approach gets its own grid (the domain grows with delta); the truncation at
    // e^{-k} keeps F(delta) continuous far below the tolerance.
    let eval = |delta: f64| -> Result<(f64, Belt, Solved)> {
        let belt = Belt::new(params, half_length(params, delta)?)?;
        let s = solve_at(params, &belt, delta)?;
        Ok((load_of(params, &belt, &s), belt, s))
    };
    let mut lo = 0.0;
    let mut f_lo = -target;
    let mut steps = 0;
    let (mut f_hi, _, _) = eval(hi)?;
    f_hi -= target;
    while f_hi < 0.0 {
        steps += 1;
        lo = hi;
        f_lo = f_hi;
        if hi >= delta_max {
            return Err(FdError::LoadOutOfRange {
                load: target,
                approach: hi,
                reached: f_hi + target,
                reason: "approach limited to radius/8",
            });
        }
        hi = (2.0 * hi).min(delta_max);
        f_hi = eval(hi)?.0 - target;
    }
    // Illinois regula falsi on the continuous increasing F(delta) - target.
    let tol = 1e-7 * target;
    let mut side = 0i8;
    for _ in 0..200 {
        steps += 1;
        let mut d = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        if !(d > lo && d < hi) {
            d = 0.5 * (lo + hi);
        }
        let (f, belt, s) = eval(d)?;
        let f = f - target;
        if f.abs() <= tol || (hi - lo) <= 1e-15 * hi {
            return Ok((d, belt, s, steps));
        }
        if f < 0.0 {
            lo = d;
            f_lo = f;
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            hi = d;
            f_hi = f;
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    let (f, _, _) = eval(0.5 * (lo + hi))?;
    Err(FdError::LoadOutOfRange {
        load: target,
        approach: 0.5 * (lo + hi),
        reached: f,
        reason: "load search did not converge",
    })
}

fn finish(
    params: &StaticParams,
    law: &dyn RoadLaw,
    delta: f64,
    belt: &Belt,
    s: Solved,
    load_iterations: usize,
) -> StaticSolution {
    let n = belt.x.len();
    let pressure: Vec<f64> = (0..n)
        .map(|i| {
            if s.weight[i] > 0.0 {
                belt.k_t * (s.w_s0[i] - s.w[i])
            } else {
                0.0
            }
        })
        .collect();
    let static_envelope: Vec<f64> = pressure
        .iter()
        .map(|&p| if p > 0.0 { law.static_envelope(p) } else { 0.0 })
        .collect();
    let k_static = pressure
        .iter()
        .zip(&static_envelope)
        .map(|(&p, &ws)| if p > 0.0 && ws > 0.0 { p / ws } else { 0.0 })
        .collect();
    let k_dynamic = pressure
        .iter()
        .zip(&static_envelope)
        .map(|(&p, &ws)| {
            if p > 0.0 {
                law.dynamic_stiffness(ws)
            } else {
                0.0
            }
        })
        .collect();
    let edges = match params.patch {
        PatchModel::Fixed => {
            let l = (2.0 * params.tyre.radius * delta).sqrt();
            (-l, l)
        }
        PatchModel::Contact => contact_edges(&belt.x, &s.w_s0, &s.w),
    };
    let contact_length = edges.1 - edges.0;
    let load = load_of(params, belt, &s);
    let peak_pressure = pressure.iter().copied().fold(0.0, f64::max);
    let mean_pressure = if contact_length > 0.0 {
        load / (params.tyre.width * contact_length)
    } else {
        0.0
    };
    StaticSolution {
        x: belt.x.clone(),
        w: s.w,
        input: s.w_s0,
        pressure,
        static_envelope,
        k_static,
        k_dynamic,
        load,
        contact_length,
        edges,
        approach: delta,
        peak_pressure,
        mean_pressure,
        iterations: s.iterations,
        load_iterations,
        effective_tension: belt.n_prime,
        contact_stiffness: belt.k_t,
        spacing: belt.h,
    }
}

/// Patch edges: zeros of the gap `w_s0 - w`, linearly interpolated next to the first and last
/// node in contact.
fn contact_edges(x: &[f64], w_s0: &[f64], w: &[f64]) -> (f64, f64) {
    let g = |i: usize| w_s0[i] - w[i];
    let n = x.len();
    let Some(first) = (0..n).find(|&i| g(i) > 0.0) else {
        return (0.0, 0.0);
    };
    let last = (0..n).rev().find(|&i| g(i) > 0.0).unwrap_or(first);
    let left = if first == 0 {
        x[0]
    } else {
        let (g0, g1) = (g(first - 1), g(first));
        x[first - 1] + (x[first] - x[first - 1]) * (-g0) / (g1 - g0)
    };
    let right = if last + 1 >= n {
        x[n - 1]
    } else {
        let (g0, g1) = (g(last), g(last + 1));
        x[last] + (x[last + 1] - x[last]) * g0 / (g0 - g1)
    };
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_interpolation_edge_rule() {
        let xs = [0.0, 0.5, 1.0, 1.5];
        let ys = [2.0, 4.0, 0.0, 6.0];
        assert_eq!(interpolate_uniform(&xs, &ys, 0.0), 2.0);
        assert_eq!(interpolate_uniform(&xs, &ys, 1.5), 6.0);
        assert!((interpolate_uniform(&xs, &ys, 0.25) - 3.0).abs() < 1e-15);
        assert!((interpolate_uniform(&xs, &ys, 1.25) - 3.0).abs() < 1e-15);
        for x in [-1e-12, 1.5 + 1e-12, f64::NAN] {
            assert_eq!(interpolate_uniform(&xs, &ys, x), 0.0, "{x}");
        }
        assert_eq!(interpolate_uniform(&xs[..1], &ys[..1], 0.0), 0.0);
    }
}
