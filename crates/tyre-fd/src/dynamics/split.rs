//! The moving-stiffness belt split at the patch: cosine modes outside it, strips inside it.
//!
//! The contact stiffness (the moving $(E^\ast /D)\ w_{r0}$ of eq. 23 or the fixed $K_d$)
//! acts only on the patch rows $p_0 \le i < p_1$. Outside them the effective matrix of
//! [`super::belt::Belt`] is the free belt's, which separates
//! ([`super::modal`]): in the cosine modes $\phi_m$ across it is $n_y$ independent
//! tridiagonal systems along x, with diagonal $a_i + \kappa\lambda_m$,
//! $a_i = \kappa(2c_x + K_w) + M(4/\Delta t^2 + 2(\alpha+\sigma_i)/\Delta t)$ and
//! off-diagonal $-c$, $c = \kappa N_x/\Delta x^2$, $\kappa = 1 + 2\beta/\Delta t$. The state
//! of the exterior rows is kept in modal coordinates, that of the patch rows in physical
//! ones.
//!
//! ## Eliminating the exterior
//!
//! Eliminating the left exterior rows $0 \dots p_0 - 1$ mode by mode from the left end (the
//! pivots $d_{im} = a_i + \kappa\lambda_m - c^2/d_{i-1,m}$ are fixed, computed once) leaves,
//! on the first patch row, the constant correction and the swept load
//!
//! $$ G_L = c^2\ \Phi^T \mathrm{diag}(1/d_{p_0-1,m})\ \Phi, \qquad
//!    g_{p_0} \mathrel{+}= c\ \Phi^T \bigl(\hat y_{p_0-1}/d_{p_0-1}\bigr), $$
//!
//! $\hat y_i = \hat r_i + c\ \hat y_{i-1}/d_{i-1}$ the forward recurrence of the exterior's
//! right-hand side; the right exterior likewise from the right end onto the last patch row.
//! The patch then solves its own block-tridiagonal system $S x_P = g$, $S$ its rows of the
//! effective matrix with $G_L$, $G_R$ taken off the end rows' diagonal blocks, and the
//! exterior follows by the back recurrence from the patch's end rows outwards,
//! $\hat x_{p_0-1} = (\hat y_{p_0-1} + c\ \Phi x_{p_0})/d_{p_0-1}$ and so on. Up to the
//! patch solve this is a direct solve of the whole belt.
//!
//! ## The patch by strips
//!
//! Along x a cell is coupled by $c = \kappa N_x/\Delta x^2$ (3.4e10 N/m^3 for the default
//! tyre on a 1 mm grid), across by $\kappa N_y/\Delta y^2$ (3.4e8 N/m^3 on 10 mm strips),
//! against a mass term $4M/\Delta t^2$ of 7.7e9 N/m^3 at the default step:
//! the strips are loosely coupled. $S = T - Y$ with $T$ the strips' own tridiagonal
//! systems along x (the diagonal of $S$, the contact stiffness included, and the $-c$
//! couplings) and $Y$ the couplings across (the neighbouring strips and the off-diagonal
//! part of $G_L$, $G_R$). $T$ is refactored exactly whenever the contact set changes
//! ($n_p n_y$ scalar pivots). The sweeps solve the even strips, then the odd ones, each from
//! its neighbours' latest values (red-black block Gauss-Seidel: a strip's neighbours across
//! are of the other colour, so each half-sweep is $n_y/2$ independent tridiagonal solves, run
//! side by side), started from Newmark's predictor of the new displacement,
//! $u + \Delta t\ v + (\Delta t^2/2)\ a$ (7 sweeps a step on the bench's case, against 7.7
//! from the last displacement). With
//!
//! $$ \theta = \frac{\max_k \sum_l |Y_{kl}|}{\min_k \bigl(T_{kk} - \sum_{l \ne k} |T_{kl}|\bigr)} $$
//!
//! ($\|T^{-1}\|_\infty \|Y\|_\infty$ bounded by rows; $T$ is a diagonally dominant M-matrix
//! whose margin is at least the mass and foundation terms) a sweep contracts the error by at
//! least $\theta$ in the max norm, Jacobi or Gauss-Seidel alike: 0.133 for the default tyre on
//! the bench's grid (0.083 from the neighbouring strips, the rest from the corners). Gauss-
//! Seidel over two colours contracts by about the square of the Jacobi rate in practice.
//! The sweeps stop when the bound on the remaining error,
//! $\theta/(1-\theta)\ \|x^{k+1} - x^k\|_\infty$, is below [`TOLERANCE`] times
//! $\|x^{k+1}\|_\infty$: the solve is then exact to round-off (equal to the sparse
//! Cholesky to 1e-13 over hundreds of steps with a contact set changing every step,
//! `tests/it/dynamics.rs`). With one cell across (the 1-D belt) $Y = 0$, $\theta = 0$ and
//! one sweep is the direct solve. [`super::BeltSolver::Auto`] takes this path when
//! $\theta \le$ [`AUTO_MAX_CONTRACTION`] and the block factor otherwise.
//!
//! ## In vector registers
//!
//! The step runs inside `pulp`'s runtime dispatch, compiled for AVX2 where the CPU has it,
//! and every pass runs over whole registers (`dynamics::lanes`): the belt's rows are held in
//! `n_y` rounded up to a multiple of four slots (the padding zero), so the exterior's
//! right-hand side is one pass over the registers of its rows, its forward and back
//! recurrences along x (with Newmark's update fused into the back one) one pass each, four
//! modes at a time; the patch solve holds its arrays colour by colour, each row of a colour
//! padded to a multiple of four with at least one zero slot, so that a strip's neighbours
//! across are the other colour's block read at two shifts (the padding standing in for a
//! missing neighbour) and each colour's two recurrences along x are one pass over its block.
//! Rust does not fuse or reorder floating-point operations, so the numbers are the same with
//! or without the vector extensions.

use super::belt::{BeltGrid, BeltPhysics};
use super::lanes::{self, Kernel, rhs_register};
use super::modal::{cosine_modes, mode_eigenvalues};
use crate::error::FdError;

/// Relative bound on the patch solve's remaining error (max norm) at which the sweeps stop.
pub const TOLERANCE: f64 = 1e-15;

/// The largest contraction bound per sweep with which [`super::BeltSolver::Auto`] takes the
/// split path (at most about 25 sweeps a step to [`TOLERANCE`]).
pub const AUTO_MAX_CONTRACTION: f64 = 0.25;

/// Most sweeps of a patch solve before it is reported as not converging.
const MAX_SWEEPS: usize = 200;

/// The belt split at the patch (see the module docs). Same physics, time step and Newmark
/// scheme as [`super::belt::Belt`], with the contact stiffness confined to the patch rows.
#[derive(Debug, Clone)]
pub struct SplitBelt {
    grid: BeltGrid,
    /// Patch rows `p0 .. p1`.
    p0: usize,
    p1: usize,
    /// `phi[m * ny + j]`, orthonormal.
    phi: Vec<f64>,
    mass: f64,
    beta: f64,
    dt: f64,
    /// Mass-proportional damping per x node, (alpha + sigma_i) M.
    damp: Vec<f64>,
    /// The diagonal of `beta K_0` that multiplies `y = 2 u / dt + v` in the right-hand
    /// side, per mode on the exterior rows (`sy` slots) and per strip on the patch rows; the
    /// mass-proportional `damp` is added row by row.
    bk_modal: Vec<f64>,
    bk_phys: Vec<f64>,
    /// Their sums with `damp` on the exterior rows, per node (`sy` slots a row).
    ydiag: Vec<f64>,
    /// `beta c_x`, `beta c_y`.
    bcx: f64,
    bcy: f64,
    /// Coupling of neighbouring rows, `c = kappa c_x`, and of neighbouring strips,
    /// `kappa c_y`.
    c: f64,
    cyk: f64,
    /// Exterior rows: the inverted pivots of the elimination from the nearer belt end, per
    /// node `i * sy + m` (zero on the patch rows).
    inv_e: Vec<f64>,
    /// Patch diagonal without the moving stiffness, `(i - p0) * ny + j`, with the diagonals
    /// of `G_L`, `G_R` taken off the end rows.
    base_p: Vec<f64>,
    /// The off-diagonal parts of `G_L`, `G_R` (`ny * ny`, zero diagonal; empty without that
    /// exterior).
    g_left: Vec<f64>,
    g_right: Vec<f64>,
    /// Fixed and moving stiffness on the patch rows.
    kc_fixed_p: Vec<f64>,
    kc_p: Vec<f64>,
    /// The physics (for the consistent acceleration of a new state).
    phys: BeltPhysics,
    /// The strips' tridiagonal LDL^T: inverted pivots and `c` times them (`slots` layout).
    inv_t: Vec<f64>,
    cinv_t: Vec<f64>,
    /// The strips' diagonal (`slots` layout, one on the padding slots), and one padded
    /// red-black row (even then odd colour) of one on the real slots and zero on the
    /// padding.
    diag_t: Vec<f64>,
    real: Vec<f64>,
    /// Contraction bound per sweep.
    theta: f64,
    /// The state, the right-hand side and the per-node coefficients are held in rows of
    /// `sy` slots, `ny` rounded up to a multiple of four (whole vector registers), the
    /// slots past `ny` zero: node `(i, j)` at `i * sy + j`.
    sy: usize,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    y: Vec<f64>,
    rhs: Vec<f64>,
    /// The patch rows' displacement, `(i - p0) * ny + j`.
    up: Vec<f64>,
    /// Zeros, as long as the longer of a row and a padded patch row (the missing neighbour
    /// of an end row).
    zeros: Vec<f64>,
    /// Slots of one colour's row in the patch solve: `ny / 2 + 1` (at least one zero
    /// padding slot) rounded up to a multiple of four.
    lanes: usize,
    /// Where node `(p0 + r, j)` sits in the patch solve's arrays: colour by colour (the
    /// even strips' rows, then the odd strips'), each row of a colour in `lanes` slots,
    /// `r * ny + j`.
    slots: Vec<usize>,
    /// One padded red-black row of the iterate (the corners' input).
    xrow: Vec<f64>,
    /// Scratch: the patch's right-hand side; the patch solve's right-hand side, iterate and
    /// forward sweep (`slots` layout); and four rows across.
    g: Vec<f64>,
    pg: Vec<f64>,
    px: Vec<f64>,
    w: Vec<f64>,
    rows: Vec<f64>,
    refactorizations: usize,
    sweeps: usize,
    /// The vector extensions the step runs with.
    arch: pulp::Arch,
}

/// `out[m] = sum_j phi[m][j] w[j]`.
#[inline(always)]
fn to_modes(phi: &[f64], w: &[f64], out: &mut [f64]) {
    let ny = w.len();
    for (o, p) in out.iter_mut().zip(phi.chunks_exact(ny)) {
        *o = p.iter().zip(w).map(|(a, b)| a * b).sum();
    }
}

/// `out[j] = sum_m phi[m][j] w_hat[m]`.
#[inline(always)]
fn to_phys(phi: &[f64], w_hat: &[f64], out: &mut [f64]) {
    let ny = w_hat.len();
    out.fill(0.0);
    for (&c, p) in w_hat.iter().zip(phi.chunks_exact(ny)) {
        for (o, &pj) in out.iter_mut().zip(p) {
            *o += c * pj;
        }
    }
}

/// Newmark's update of displacement `u`, velocity `v` and acceleration `a` to the new
/// displacement `x` (`cs` = 4/dt^2, 4/dt, 2/dt); whether `x` is finite.
#[inline(always)]
fn newmark(u: &mut [f64], v: &mut [f64], a: &mut [f64], x: &[f64], cs: (f64, f64, f64)) -> bool {
    let (c0, c1, c2) = cs;
    let mut finite = true;
    for (((u, v), a), &un) in u.iter_mut().zip(v.iter_mut()).zip(a.iter_mut()).zip(x) {
        let du = un - *u;
        let an = c0 * du - c1 * *v - *a;
        *v = c2 * du - *v;
        *a = an;
        *u = un;
        finite &= un.is_finite();
    }
    finite
}

/// One step of the split belt as a [`pulp::WithSimd`] operation, so that the whole step is
/// inlined into, and compiled for, the vector extensions the CPU has.
struct StepOp<'a> {
    belt: &'a mut SplitBelt,
    f_p: &'a [f64],
    kc: Option<&'a [f64]>,
}

impl pulp::WithSimd for StepOp<'_> {
    type Output = Result<(), FdError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        self.belt.step_inner(simd, self.f_p, self.kc)
    }
}

/// The patch rows `patch` of a belt of `nx x ny` nodes, and the fixed contact stiffness on
/// them only.
fn check_patch(
    kc_fixed: &[f64],
    (nx, ny): (usize, usize),
    patch: (usize, usize),
) -> Result<(), FdError> {
    let (p0, p1) = patch;
    if p0 >= p1 || p1 > nx {
        return Err(FdError::InvalidParameter {
            name: "patch rows",
            value: p1 as f64,
            reason: "the patch needs at least one row, inside the belt",
        });
    }
    if let Some(k) = kc_fixed
        .iter()
        .enumerate()
        .position(|(k, &s)| s != 0.0 && !(p0..p1).contains(&(k / ny)))
    {
        return Err(FdError::InvalidParameter {
            name: "k_dynamic",
            value: kc_fixed[k],
            reason: "the split belt needs the contact stiffness on the patch rows only",
        });
    }
    Ok(())
}

/// The inverse pivots of the free belt's modal recurrences, from the belt's ends towards the
/// patch (`i * ny + m`; zero on the patch rows): `diag(i, m)` the row's modal diagonal and
/// `c` the coupling along x.
fn exterior_pivots(
    (nx, ny): (usize, usize),
    (p0, p1): (usize, usize),
    c: f64,
    diag: impl Fn(usize, usize) -> f64,
) -> Result<Vec<f64>, FdError> {
    let mut inv_e = vec![0.0; nx * ny];
    let mut pivot_row = |i: usize, prev: Option<usize>| {
        for m in 0..ny {
            let d = diag(i, m);
            let p = match prev {
                Some(r) => d - c * c * inv_e[r * ny + m],
                None => d,
            };
            if !(p.is_finite() && p > 0.0) {
                return Err(FdError::Solver(format!(
                    "split belt: free belt not positive definite at x node {i}, mode {m}"
                )));
            }
            inv_e[i * ny + m] = 1.0 / p;
        }
        Ok(())
    };
    for i in 0..p0 {
        pivot_row(i, i.checked_sub(1))?;
    }
    for i in (p1..nx).rev() {
        pivot_row(i, (i + 1 < nx).then_some(i + 1))?;
    }
    Ok(inv_e)
}

/// `v` (rows of `ny`) in rows of `sy >= ny` slots, the slots past `ny` zero.
fn strided(v: &[f64], ny: usize, sy: usize) -> Vec<f64> {
    let mut out = vec![0.0; v.len() / ny * sy];
    for (o, r) in out.chunks_exact_mut(sy).zip(v.chunks_exact(ny)) {
        o[..ny].copy_from_slice(r);
    }
    out
}

/// The correction `c^2 Phi^T diag(inv) Phi` of a patch end row's block, in physical
/// coordinates (`j * ny + l`), from the inverse pivots `inv` of the exterior row beside it.
fn corner_correction(phi: &[f64], inv: &[f64], c: f64) -> Vec<f64> {
    let ny = inv.len();
    let mut g = vec![0.0; ny * ny];
    for j in 0..ny {
        for l in 0..ny {
            g[j * ny + l] = (0..ny)
                .map(|m| c * c * phi[m * ny + j] * inv[m] * phi[m * ny + l])
                .sum();
        }
    }
    g
}

/// The contraction bound of a sweep across the strips: the largest coupling across a row
/// (`across(j)` to the neighbouring strips, plus the corners' off-diagonal parts on the end
/// rows) over the least diagonal margin of the strips' systems (`base_p` less the coupling
/// `c` along x).
fn contraction_bound(
    base_p: &[f64],
    (g_left, g_right): (&[f64], &[f64]),
    (ny, c): (usize, f64),
    across: impl Fn(usize) -> f64,
) -> Result<f64, FdError> {
    let np = base_p.len() / ny;
    let mut worst_coupling = 0.0f64;
    let mut least_margin = f64::INFINITY;
    for r in 0..np {
        let along = (r > 0) as usize + (r + 1 < np) as usize;
        for j in 0..ny {
            let mut coupling = across(j);
            for (g, on) in [(g_left, r == 0), (g_right, r + 1 == np)] {
                if on && !g.is_empty() {
                    coupling += (0..ny)
                        .filter(|&l| l != j)
                        .map(|l| g[j * ny + l].abs())
                        .sum::<f64>();
                }
            }
            worst_coupling = worst_coupling.max(coupling);
            least_margin = least_margin.min(base_p[r * ny + j] - along as f64 * c);
        }
    }
    if !(least_margin.is_finite() && least_margin > 0.0) {
        return Err(FdError::Solver(format!(
            "split belt: the strips' systems are not diagonally dominant (margin {least_margin:e})"
        )));
    }
    Ok(worst_coupling / least_margin)
}

/// A corner correction's off-diagonal part in the padded red-black order `perm` of rows of
/// `width` slots (diagonal zeroed, zero on the padding; an absent corner stays empty).
fn red_black_off_diagonal(g: &mut Vec<f64>, perm: &[usize], width: usize) {
    if g.is_empty() {
        return;
    }
    let ny = perm.len();
    let mut p = vec![0.0; width * width];
    for j in 0..ny {
        for l in 0..ny {
            if l != j {
                p[perm[j] * width + perm[l]] = g[j * ny + l];
            }
        }
    }
    *g = p;
}

impl SplitBelt {
    /// Builds the split belt of `grid` and `phys` at time step `dt` with the patch rows
    /// `patch.0 .. patch.1` and the fixed contact stiffness `kc_fixed` (per node, N/m^3,
    /// `i * ny + j`; zero off the patch rows). The belt starts at rest.
    pub fn new(
        grid: BeltGrid,
        phys: &BeltPhysics,
        dt: f64,
        kc_fixed: &[f64],
        patch: (usize, usize),
    ) -> Result<Self, FdError> {
        super::belt::check_belt(&grid, phys, dt)?;
        let (nx, ny) = (grid.nx, grid.ny);
        super::belt::check_stiffness(kc_fixed, nx * ny)?;
        check_patch(kc_fixed, (nx, ny), patch)?;
        let (p0, p1) = patch;
        let phi = cosine_modes(ny);
        let lambda = mode_eigenvalues(&grid, phys);
        let mass = phys.mass_per_area;
        let kscale = 1.0 + 2.0 * phys.beta / dt;
        let cx = phys.tension_x / (grid.dx * grid.dx);
        let cy = phys.tension_y / (grid.dy * grid.dy);
        let kw = phys.sidewall_stiffness;
        let c = kscale * cx;
        let damp: Vec<f64> = (0..nx)
            .map(|i| (phys.alpha + phys.sponge.get(i).copied().unwrap_or(0.0)) * mass)
            .collect();
        let row_mass = |i: usize| mass * 4.0 / (dt * dt) + 2.0 * damp[i] / dt;
        let nbrs = |j: usize| ((j > 0) as usize + (j + 1 < ny) as usize) as f64;
        // The exterior pivots from either end.
        let diag = |i: usize, m: usize| kscale * (2.0 * cx + kw + lambda[m]) + row_mass(i);
        let inv_e = exterior_pivots((nx, ny), patch, c, diag)?;
        let corner = |row: usize| corner_correction(&phi, &inv_e[row * ny..(row + 1) * ny], c);
        let mut g_left = if p0 > 0 { corner(p0 - 1) } else { Vec::new() };
        let mut g_right = if p1 < nx { corner(p1) } else { Vec::new() };
        let np = p1 - p0;
        let mut base_p = vec![0.0; np * ny];
        for i in p0..p1 {
            for j in 0..ny {
                let k = (i - p0) * ny + j;
                base_p[k] =
                    kscale * (2.0 * cx + cy * nbrs(j) + kw) + row_mass(i) + kc_fixed[i * ny + j];
                if i == p0 && !g_left.is_empty() {
                    base_p[k] -= g_left[j * ny + j];
                }
                if i + 1 == p1 && !g_right.is_empty() {
                    base_p[k] -= g_right[j * ny + j];
                }
            }
        }
        let across = |j: usize| kscale * cy * nbrs(j);
        let theta = contraction_bound(
            &base_p,
            (g_left.as_slice(), g_right.as_slice()),
            (ny, c),
            across,
        )?;
        // The solve works in the padded red-black order (each colour in `lanes` slots, at
        // least one of them zero) and reads the corners' off-diagonal parts in it.
        let lanes = (ny.div_ceil(2) + 1).next_multiple_of(4);
        let width = 2 * lanes;
        let perm: Vec<usize> = (0..ny)
            .map(|j| if j % 2 == 0 { j / 2 } else { lanes + j / 2 })
            .collect();
        for g in [&mut g_left, &mut g_right] {
            red_black_off_diagonal(g, &perm, width);
        }
        let sy = ny.next_multiple_of(4);
        let n = nx * sy;
        let bk_modal: Vec<f64> = lambda
            .iter()
            .map(|l| phys.beta * (kw + l + 2.0 * cx))
            .collect();
        let bk_phys: Vec<f64> = (0..ny)
            .map(|j| phys.beta * (kw + 2.0 * cx + cy * nbrs(j)))
            .collect();
        let inv_e = strided(&inv_e, ny, sy);
        let ydiag: Vec<f64> = (0..nx * sy)
            .map(|k| {
                let (i, m) = (k / sy, k % sy);
                if m < ny { damp[i] + bk_modal[m] } else { 0.0 }
            })
            .collect();
        let bk_modal = strided(&bk_modal, ny, sy);
        let mut belt = Self {
            grid,
            p0,
            p1,
            phi,
            mass,
            beta: phys.beta,
            dt,
            bk_modal,
            bk_phys,
            ydiag,
            damp,
            bcx: phys.beta * cx,
            bcy: phys.beta * cy,
            c,
            cyk: kscale * cy,
            inv_e,
            base_p,
            g_left,
            g_right,
            kc_fixed_p: kc_fixed[p0 * ny..p1 * ny].to_vec(),
            kc_p: vec![0.0; np * ny],
            phys: phys.clone(),
            inv_t: vec![0.0; np * width],
            cinv_t: vec![0.0; np * width],
            diag_t: vec![1.0; np * width],
            real: (0..width)
                .map(|q| if perm.contains(&q) { 1.0 } else { 0.0 })
                .collect(),
            slots: (0..np * ny)
                .map(|k| {
                    let (r, q) = (k / ny, perm[k % ny]);
                    (q / lanes) * np * lanes + r * lanes + q % lanes
                })
                .collect(),
            xrow: vec![0.0; width],
            theta,
            sy,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            y: vec![0.0; n],
            rhs: vec![0.0; n],
            up: vec![0.0; np * ny],
            zeros: vec![0.0; sy.max(width)],
            lanes,
            g: vec![0.0; np * ny],
            pg: vec![0.0; np * width],
            px: vec![0.0; np * width],
            w: vec![0.0; np * width],
            rows: vec![0.0; 4 * sy],
            refactorizations: 0,
            sweeps: 0,
            arch: pulp::Arch::new(),
        };
        belt.factor_strips(pulp::Scalar::new())?;
        Ok(belt)
    }

    /// The contraction bound per sweep of the patch solve (module docs).
    pub fn contraction(&self) -> f64 {
        self.theta
    }

    /// The grid.
    pub fn grid(&self) -> &BeltGrid {
        &self.grid
    }

    /// The patch rows `(p0, p1)`.
    pub fn patch(&self) -> (usize, usize) {
        (self.p0, self.p1)
    }

    /// Factorizations of the strips' systems so far (1 after `new`, one more for each
    /// change of the moving stiffness).
    pub fn refactorizations(&self) -> usize {
        self.refactorizations
    }

    /// Block Jacobi sweeps of the patch solves so far.
    pub fn sweeps(&self) -> usize {
        self.sweeps
    }

    /// The strips' tridiagonal LDL^T under the current moving stiffness, whole registers
    /// at a time (the padding slots with the pivot one, their inverse then zeroed by
    /// `real`); the scalar pass below names the strip when a pivot is not positive.
    #[inline(always)]
    fn factor_strips<S: pulp::Simd>(&mut self, simd: S) -> Result<(), FdError> {
        let np = self.p1 - self.p0;
        for ((&q, &b), &k) in self.slots.iter().zip(&self.base_p).zip(&self.kc_p) {
            self.diag_t[q] = b + k;
        }
        let s = simd;
        let reg = lanes::lanes::<S>();
        let nb = self.lanes / reg;
        let (c, c2) = (s.splat_f64s(self.c), s.splat_f64s(self.c * self.c));
        let (zero, inf) = (s.splat_f64s(0.0), s.splat_f64s(f64::INFINITY));
        let d4 = S::as_simd_f64s(&self.diag_t).0;
        let real4 = S::as_simd_f64s(&self.real).0;
        let inv4 = S::as_mut_simd_f64s(&mut self.inv_t).0;
        let cinv4 = S::as_mut_simd_f64s(&mut self.cinv_t).0;
        let mut bad = zero;
        for k in 0..2 * np * nb {
            // colour block, and register within the colour's row
            let (col, b) = (k / (np * nb), k % nb);
            let mut p = d4[k];
            if k % (np * nb) >= nb {
                p = s.sub_f64s(p, s.mul_f64s(c2, inv4[k - nb]));
            }
            let ok = s.and_m64s(s.greater_than_f64s(p, zero), s.less_than_f64s(p, inf));
            bad = s.add_f64s(bad, s.select_f64s(ok, zero, inf));
            let inv = s.mul_f64s(s.div_f64s(s.splat_f64s(1.0), p), real4[col * nb + b]);
            inv4[k] = inv;
            cinv4[k] = s.mul_f64s(c, inv);
        }
        if s.reduce_sum_f64s(bad) != 0.0 {
            return self.factor_strips_scalar();
        }
        self.refactorizations += 1;
        Ok(())
    }

    /// [`Self::factor_strips`] one strip at a time, the first pivot that is not positive
    /// reported.
    fn factor_strips_scalar(&mut self) -> Result<(), FdError> {
        let (ny, lanes) = (self.grid.ny, self.lanes);
        let c2 = self.c * self.c;
        for r in 0..self.p1 - self.p0 {
            let k = r * ny;
            for j in 0..ny {
                let q = self.slots[k + j];
                let mut p = self.base_p[k + j] + self.kc_p[k + j];
                if r > 0 {
                    p -= c2 * self.inv_t[q - lanes];
                }
                if !(p.is_finite() && p > 0.0) {
                    return Err(FdError::Solver(format!(
                        "split belt: strip {j} not positive definite at patch row {r}"
                    )));
                }
                self.inv_t[q] = 1.0 / p;
            }
        }
        for (ci, &i) in self.cinv_t.iter_mut().zip(&self.inv_t) {
            *ci = self.c * i;
        }
        self.refactorizations += 1;
        Ok(())
    }

    /// Takes the moving stiffness `kc` of the patch rows (None = zero) and refactors the
    /// strips if it changed.
    #[inline(always)]
    fn update_kc<S: pulp::Simd>(&mut self, simd: S, kc: Option<&[f64]>) -> Result<(), FdError> {
        let changed = super::belt::take_moving_stiffness(
            &mut self.kc_p,
            kc,
            "length does not match the patch rows",
        )?;
        if changed {
            self.factor_strips(simd)?;
        }
        Ok(())
    }

    /// Whether row `i` is kept in modal coordinates.
    fn is_exterior(&self, i: usize) -> bool {
        i < self.p0 || i >= self.p1
    }

    /// Sets the physical displacement `u`, velocity `v`, load `f` (full grids,
    /// `i * ny + j`) and the moving stiffness `kc` of the patch rows (None = zero), and the
    /// consistent acceleration, as [`super::belt::Belt::set_state`].
    pub fn set_state(
        &mut self,
        u: &[f64],
        v: &[f64],
        f: &[f64],
        kc: Option<&[f64]>,
    ) -> Result<(), FdError> {
        let n = self.grid.len();
        super::belt::check_state(n, [u, v, f])?;
        if f.iter()
            .enumerate()
            .any(|(k, &s)| s != 0.0 && self.is_exterior(k / self.grid.ny))
        {
            return Err(FdError::InvalidParameter {
                name: "load",
                value: 0.0,
                reason: "the split belt carries loads on the patch rows only",
            });
        }
        self.update_kc(pulp::Scalar::new(), kc)?;
        let (nx, ny, p0) = (self.grid.nx, self.grid.ny, self.p0);
        let mut k0u = vec![0.0; n];
        let mut k0v = vec![0.0; n];
        super::belt::apply_k0(&self.grid, &self.phys, u, &mut k0u);
        super::belt::apply_k0(&self.grid, &self.phys, v, &mut k0v);
        let mut acc = vec![0.0; n];
        for k in 0..n {
            let i = k / ny;
            let kc = if self.is_exterior(i) {
                0.0
            } else {
                self.kc_p[k - p0 * ny] + self.kc_fixed_p[k - p0 * ny]
            };
            acc[k] =
                (f[k] - self.damp[i] * v[k] - self.beta * k0v[k] - k0u[k] - kc * u[k]) / self.mass;
        }
        let sy = self.sy;
        for i in 0..nx {
            let r = i * ny..(i + 1) * ny;
            let rs = i * sy..i * sy + ny;
            if self.is_exterior(i) {
                to_modes(&self.phi, &u[r.clone()], &mut self.u[rs.clone()]);
                to_modes(&self.phi, &v[r.clone()], &mut self.v[rs.clone()]);
                to_modes(&self.phi, &acc[r], &mut self.a[rs]);
            } else {
                self.u[rs.clone()].copy_from_slice(&u[r.clone()]);
                self.v[rs.clone()].copy_from_slice(&v[r.clone()]);
                self.a[rs].copy_from_slice(&acc[r]);
            }
        }
        self.up.copy_from_slice(&u[p0 * ny..self.p1 * ny]);
        Ok(())
    }

    /// Advances one step under the load per area `f_p` (N/m^2) and the moving contact
    /// stiffness `kc` (N/m^3, None = zero) on the patch rows (`(i - p0) * ny + j`,
    /// physical); the load is zero on every other row.
    pub fn step(&mut self, f_p: &[f64], kc: Option<&[f64]>) -> Result<(), FdError> {
        // compiled for the CPU's vector extensions where it has them (the same operations in
        // the same order: the results do not depend on it)
        let arch = self.arch;
        arch.dispatch(StepOp {
            belt: self,
            f_p,
            kc,
        })
    }

    #[inline(always)]
    fn step_inner<S: pulp::Simd>(
        &mut self,
        simd: S,
        f_p: &[f64],
        kc: Option<&[f64]>,
    ) -> Result<(), FdError> {
        let (nx, ny, p0, p1, sy) = (self.grid.nx, self.grid.ny, self.p0, self.p1, self.sy);
        if f_p.len() != (p1 - p0) * ny {
            return Err(FdError::InvalidParameter {
                name: "load",
                value: f_p.len() as f64,
                reason: "length does not match the patch rows",
            });
        }
        self.update_kc(simd, kc)?;
        let dt = self.dt;
        let (c0, c1, c2) = (4.0 / (dt * dt), 4.0 / dt, 2.0 / dt);
        // y = 2 u / dt + v on the patch rows and their neighbours (the exterior's is formed
        // as it is read)
        let ys = p0.saturating_sub(1) * sy..(p1 + 1).min(nx) * sy;
        for ((y, &u), &v) in self.y[ys.clone()]
            .iter_mut()
            .zip(&self.u[ys.clone()])
            .zip(&self.v[ys])
        {
            *y = c2 * u + v;
        }
        // The rows next to the interfaces in the other side's coordinates: the exterior's
        // neighbours of the patch in physical ones, the patch's end rows in modal ones.
        let mut rows = std::mem::take(&mut self.rows);
        let (yl_phys, rest) = rows.split_at_mut(sy);
        let (yr_phys, rest) = rest.split_at_mut(sy);
        let (yl_modal, yr_modal) = rest.split_at_mut(sy);
        let row = |i: usize| i * sy..i * sy + ny;
        if p0 > 0 {
            to_phys(&self.phi, &self.y[row(p0 - 1)], &mut yl_phys[..ny]);
            to_modes(&self.phi, &self.y[row(p0)], &mut yl_modal[..ny]);
        }
        if p1 < nx {
            to_phys(&self.phi, &self.y[row(p1)], &mut yr_phys[..ny]);
            to_modes(&self.phi, &self.y[row(p1 - 1)], &mut yr_modal[..ny]);
        }
        let mut rhs = std::mem::take(&mut self.rhs);
        let (mc0, mc1, mass, bcx) = (self.mass * c0, self.mass * c1, self.mass, self.bcx);
        // The patch rows' right-hand side,
        //   M (c0 u + c1 v + a) + ((alpha + sigma_i) M + beta K_0 diag) y - beta c_x (y_{i-1} + y_{i+1}),
        // the exterior's neighbours in physical coordinates.
        // an absent neighbour (at the belt's ends) reads as zero
        let zero_row: &[f64] = &[];
        for i in p0..p1 {
            let k = i * sy;
            let left: &[f64] = if i > p0 {
                &self.y[k - sy..k - sy + ny]
            } else if p0 > 0 {
                &yl_phys[..ny]
            } else {
                zero_row
            };
            let right: &[f64] = if i + 1 < p1 {
                &self.y[k + sy..k + sy + ny]
            } else if p1 < nx {
                &yr_phys[..ny]
            } else {
                zero_row
            };
            let damp = self.damp[i];
            let (u, v, a, y) = (
                &self.u[k..k + ny],
                &self.v[k..k + ny],
                &self.a[k..k + ny],
                &self.y[k..k + ny],
            );
            for (m, o) in rhs[k..k + ny].iter_mut().enumerate() {
                let l = left.get(m).copied().unwrap_or(0.0);
                let r = right.get(m).copied().unwrap_or(0.0);
                let d = damp + self.bk_phys[m];
                *o = mc0 * u[m] + mc1 * v[m] + mass * a[m] + d * y[m] - bcx * (l + r);
            }
        }
        self.exterior_rhs(simd, &mut rhs, (yl_modal, yr_modal), (c0, c1, c2));
        let mut g = std::mem::take(&mut self.g);
        self.patch_loads(&rhs, f_p, &mut g);
        let scratch = [&mut *yl_modal, &mut *yl_phys, &mut *yr_modal, &mut *yr_phys];
        self.swept_loads(&rhs, &mut g, scratch);
        // The patch solve, from the last displacement; the new one into rhs.
        let patch_rows = p0 * sy..p1 * sy;
        let (h, h2) = (dt, 0.25 * dt * dt);
        for (((x, &u), &v), &a) in rhs[patch_rows.clone()]
            .iter_mut()
            .zip(&self.u[patch_rows.clone()])
            .zip(&self.v[patch_rows.clone()])
            .zip(&self.a[patch_rows.clone()])
        {
            *x = u + h * v + h2 * a;
        }
        let sweeps = self.solve_patch(simd, &g, &mut rhs[patch_rows.clone()])?;
        self.sweeps += sweeps;
        self.g = g;
        // Newmark's update of the patch rows, and the exterior's back recurrences outwards
        // from the patch's end rows, each row updated as soon as it is solved.
        let cs = (c0, c1, c2);
        let mut finite = newmark(
            &mut self.u[patch_rows.clone()],
            &mut self.v[patch_rows.clone()],
            &mut self.a[patch_rows.clone()],
            &rhs[patch_rows.clone()],
            cs,
        );
        for (o, x) in self
            .up
            .chunks_exact_mut(ny)
            .zip(rhs[patch_rows].chunks_exact(sy))
        {
            o.copy_from_slice(&x[..ny]);
        }
        finite &= self.exterior_back(simd, &mut rhs, (yl_modal, yr_modal), cs);
        self.rows = rows;
        self.rhs = rhs;
        lanes::finite_displacement(finite, &self.u, (sy, ny))
    }

    /// The exterior rows' right-hand side (as the patch rows', in modes; `yl`, `yr` the
    /// patch's end rows' `y` in modes) and at once the forward recurrences towards the
    /// patch from either belt end, `rhs_i += (c / d_{i-1}) rhs_{i-1}`, register by register.
    #[inline(always)]
    fn exterior_rhs<S: pulp::Simd>(
        &self,
        simd: S,
        rhs: &mut [f64],
        (yl, yr): (&[f64], &[f64]),
        (c0, c1, c2): (f64, f64, f64),
    ) {
        let (nx, p0, p1, s) = (self.grid.nx, self.p0, self.p1, simd);
        let sr = self.sy / lanes::lanes::<S>();
        let k = [self.mass * c0, self.mass * c1, self.mass, self.bcx, c2].map(|x| s.splat_f64s(x));
        let c = s.splat_f64s(self.c);
        let r4 = S::as_mut_simd_f64s(rhs).0;
        let (u4, v4, a4, e4) = (
            S::as_simd_f64s(&self.u).0,
            S::as_simd_f64s(&self.v).0,
            S::as_simd_f64s(&self.a).0,
            S::as_simd_f64s(&self.inv_e).0,
        );
        let bk4 = &S::as_simd_f64s(&self.bk_modal).0[..sr];
        let d4 = S::as_simd_f64s(&self.ydiag).0;
        let (yl4, yr4) = (&S::as_simd_f64s(yl).0[..sr], &S::as_simd_f64s(yr).0[..sr]);
        let zeros = &S::as_simd_f64s(&self.zeros).0[..sr];
        let row = |i: usize| i * sr..(i + 1) * sr;
        // The rows between two exterior rows in one pass over their registers.
        let flats = [(1, p0.saturating_sub(1)), (p1 + 1, nx - 1)];
        for &(lo, hi) in &flats {
            if lo >= hi {
                continue;
            }
            let (a, b) = (lo * sr, hi * sr);
            let own = u4[a..b].iter().zip(&v4[a..b]).zip(&a4[a..b]).zip(&d4[a..b]);
            let sides = u4[a - sr..b - sr]
                .iter()
                .zip(&v4[a - sr..b - sr])
                .zip(u4[a + sr..b + sr].iter().zip(&v4[a + sr..b + sr]));
            for (o, ((((&u, &v), &a), &d), ((&lu, &lv), (&ru, &rv)))) in
                r4[a..b].iter_mut().zip(own.zip(sides))
            {
                *o = rhs_register(s, k, [u, v, a, d], [lu, lv, ru, rv]);
            }
        }
        // The rows at the belt's ends and beside the patch one by one.
        let ends = [0, p0.wrapping_sub(1), p1, nx - 1];
        for (e, &i) in ends.iter().enumerate() {
            let exterior = if e < 2 { i < p0 } else { i >= p1 && i < nx };
            if !exterior || ends[..e].contains(&i) {
                continue;
            }
            // a neighbour's y = c2 u + v, read from (u, v) = (0, y) at the patch's end rows
            // and (0, 0) past the belt's ends
            let (lu, lv) = if i == 0 {
                (zeros, zeros)
            } else if i == p1 {
                (zeros, yr4)
            } else {
                (&u4[row(i - 1)], &v4[row(i - 1)])
            };
            let (ru, rv) = if i + 1 == nx {
                (zeros, zeros)
            } else if i + 1 == p0 {
                (zeros, yl4)
            } else {
                (&u4[row(i + 1)], &v4[row(i + 1)])
            };
            let damp = s.splat_f64s(self.damp[i]);
            let (u, v, a) = (&u4[row(i)], &v4[row(i)], &a4[row(i)]);
            let neighbours = lu.iter().zip(lv).zip(ru).zip(rv);
            let own = u.iter().zip(v).zip(a).zip(bk4);
            for ((o, (((&lu, &lv), &ru), &rv)), (((&u, &v), &a), &bk)) in
                r4[row(i)].iter_mut().zip(neighbours).zip(own)
            {
                let d = s.add_f64s(damp, bk);
                *o = rhs_register(s, k, [u, v, a, d], [lu, lv, ru, rv]);
            }
        }
        // The forward recurrences from either belt end towards the patch.
        // (slices cut to the loops' lengths, so that no index is checked in them)
        if p0 > 1 {
            let (r, e) = (&mut r4[..p0 * sr], &e4[..(p0 - 1) * sr]);
            for k in 0..e.len() {
                let (p, m) = (r[k], s.mul_f64s(c, e[k]));
                r[k + sr] = s.add_f64s(r[k + sr], s.mul_f64s(m, p));
            }
        }
        if p1 + 1 < nx {
            let (r, e) = (&mut r4[p1 * sr..nx * sr], &e4[(p1 + 1) * sr..nx * sr]);
            for k in (0..e.len()).rev() {
                let (p, m) = (r[k + sr], s.mul_f64s(c, e[k]));
                r[k] = s.add_f64s(r[k], s.mul_f64s(m, p));
            }
        }
    }

    /// The patch rows' right-hand side `g`: the rows of `rhs`, the load `f_p` and the coupling
    /// across, physical.
    #[inline(always)]
    fn patch_loads(&self, rhs: &[f64], f_p: &[f64], g: &mut [f64]) {
        let (ny, p0, p1, bcy) = (self.grid.ny, self.p0, self.p1, self.bcy);
        for r in 0..p1 - p0 {
            let k = (p0 + r) * self.sy;
            let y = &self.y[k..k + ny];
            let (out, f, base) = (
                &mut g[r * ny..(r + 1) * ny],
                &f_p[r * ny..(r + 1) * ny],
                &rhs[k..k + ny],
            );
            for j in 0..ny {
                let mut across = 0.0;
                if j > 0 {
                    across += y[j - 1];
                }
                if j + 1 < ny {
                    across += y[j + 1];
                }
                out[j] = base[j] + f[j] - bcy * across;
            }
        }
    }

    /// The exteriors' swept loads onto the patch's end rows, added to `g` (through the scratch
    /// rows: left modal, left physical, right modal, right physical).
    #[inline(always)]
    fn swept_loads(&self, rhs: &[f64], g: &mut [f64], scratch: [&mut [f64]; 4]) {
        let (nx, ny, p0, p1, c) = (self.grid.nx, self.grid.ny, self.p0, self.p1, self.c);
        let [yl_modal, yl_phys, yr_modal, yr_phys] = scratch;
        if p0 > 0 {
            let k = (p0 - 1) * self.sy;
            for m in 0..ny {
                yl_modal[m] = c * rhs[k + m] * self.inv_e[k + m];
            }
            to_phys(&self.phi, &yl_modal[..ny], &mut yl_phys[..ny]);
            for (o, &s) in g[..ny].iter_mut().zip(&*yl_phys) {
                *o += s;
            }
        }
        if p1 < nx {
            let k = p1 * self.sy;
            for m in 0..ny {
                yr_modal[m] = c * rhs[k + m] * self.inv_e[k + m];
            }
            to_phys(&self.phi, &yr_modal[..ny], &mut yr_phys[..ny]);
            let last = (p1 - p0 - 1) * ny;
            for (o, &s) in g[last..last + ny].iter_mut().zip(&*yr_phys) {
                *o += s;
            }
        }
    }

    /// The exteriors' back recurrences outwards from the patch's solved end rows (taken into
    /// modes in `yl_modal`, `yr_modal`), each row's Newmark update as soon as it is solved;
    /// false when a displacement is not finite.
    #[inline(always)]
    fn exterior_back<S: pulp::Simd>(
        &mut self,
        simd: S,
        rhs: &mut [f64],
        (yl_modal, yr_modal): (&mut [f64], &mut [f64]),
        cs: (f64, f64, f64),
    ) -> bool {
        let (nx, ny, p0, p1, sy) = (self.grid.nx, self.grid.ny, self.p0, self.p1, self.sy);
        let (c0, c1, c2) = cs;
        let mut kernel = lanes::BackNewmark::<S> {
            c: simd.splat_f64s(self.c),
            cs: [c0, c1, c2].map(|c| simd.splat_f64s(c)),
            nan: simd.splat_f64s(0.0),
        };
        if p0 > 0 {
            to_modes(&self.phi, &rhs[p0 * sy..p0 * sy + ny], &mut yl_modal[..ny]);
        }
        if p1 < nx {
            to_modes(
                &self.phi,
                &rhs[(p1 - 1) * sy..(p1 - 1) * sy + ny],
                &mut yr_modal[..ny],
            );
        }
        let sr = sy / lanes::lanes::<S>();
        let x4 = S::as_mut_simd_f64s(rhs).0;
        let (u4, v4, a4) = (
            S::as_mut_simd_f64s(&mut self.u).0,
            S::as_mut_simd_f64s(&mut self.v).0,
            S::as_mut_simd_f64s(&mut self.a).0,
        );
        let iv4 = S::as_simd_f64s(&self.inv_e).0;
        let (yl4, yr4) = (S::as_simd_f64s(yl_modal).0, S::as_simd_f64s(yr_modal).0);
        // Each register from its neighbour towards the patch, `sr` registers on; the rows
        // beside the patch from the patch's end rows in modes.
        if p0 > 0 {
            let edge = (p0 - 1) * sr;
            for (b, &next) in yl4[..sr].iter().enumerate() {
                let k = edge + b;
                let [x, u, v, a] = kernel.apply(simd, [next, iv4[k]], [x4[k], u4[k], v4[k], a4[k]]);
                (x4[k], u4[k], v4[k], a4[k]) = (x, u, v, a);
            }
            // (slices cut to the loop's length, so that no index is checked in it)
            let (x4, iv4) = (&mut x4[..edge + sr], &iv4[..edge]);
            let (u4, v4, a4) = (&mut u4[..edge], &mut v4[..edge], &mut a4[..edge]);
            for k in (0..iv4.len()).rev() {
                let next = x4[k + sr];
                let [x, u, v, a] = kernel.apply(simd, [next, iv4[k]], [x4[k], u4[k], v4[k], a4[k]]);
                (x4[k], u4[k], v4[k], a4[k]) = (x, u, v, a);
            }
        }
        if p1 < nx {
            let edge = p1 * sr;
            for (b, &next) in yr4[..sr].iter().enumerate() {
                let k = edge + b;
                let [x, u, v, a] = kernel.apply(simd, [next, iv4[k]], [x4[k], u4[k], v4[k], a4[k]]);
                (x4[k], u4[k], v4[k], a4[k]) = (x, u, v, a);
            }
            // register `k` here is `edge + sr + k` of the belt, its neighbour `edge + k`
            let x4 = &mut x4[edge..nx * sr];
            let iv4 = &iv4[edge + sr..nx * sr];
            let (u4, v4, a4) = (
                &mut u4[edge + sr..nx * sr],
                &mut v4[edge + sr..nx * sr],
                &mut a4[edge + sr..nx * sr],
            );
            for k in 0..iv4.len() {
                let next = x4[k];
                let [x, u, v, a] =
                    kernel.apply(simd, [next, iv4[k]], [x4[k + sr], u4[k], v4[k], a4[k]]);
                (x4[k + sr], u4[k], v4[k], a4[k]) = (x, u, v, a);
            }
        }
        // NaN anywhere in `nan` makes the sum NaN
        simd.reduce_sum_f64s(kernel.nan).is_finite()
    }

    /// Row `r` of the patch iterate `px` (colour by colour) in the padded red-black order of
    /// one row, into `out`.
    #[inline(always)]
    fn gather_row(&self, px: &[f64], r: usize, out: &mut [f64]) {
        let (lanes, np) = (self.lanes, self.p1 - self.p0);
        let (even, odd) = out.split_at_mut(lanes);
        even.copy_from_slice(&px[r * lanes..(r + 1) * lanes]);
        odd.copy_from_slice(&px[(np + r) * lanes..(np + r + 1) * lanes]);
    }

    /// Adds a corner's off-diagonal part times row `xr` (padded red-black order) onto the
    /// registers `out` of the colour from slot `lo`: the corner is symmetric, so its column
    /// `b` on this colour's slots is row `b`'s, and the product is a sum of those columns
    /// times the row's values, whole registers at a time.
    #[inline(always)]
    fn corner_coupling<S: pulp::Simd>(
        &self,
        simd: S,
        corner: &[f64],
        xr: &[f64],
        lo: usize,
        out: &mut [S::f64s],
    ) {
        let width = 2 * self.lanes;
        for (b, &x) in xr.iter().enumerate() {
            if x != 0.0 {
                let col = S::as_simd_f64s(&corner[b * width + lo..b * width + lo + self.lanes]).0;
                let x = simd.splat_f64s(x);
                for (o, &g) in out.iter_mut().zip(col) {
                    *o = simd.add_f64s(*o, simd.mul_f64s(g, x));
                }
            }
        }
    }

    /// Solves the patch system `S x = g` by red-black block Gauss-Seidel sweeps over the
    /// strips from the start `x` (module docs); returns the sweeps taken.
    ///
    /// The arrays are held colour by colour (`slots`): all rows of the even strips, then
    /// all rows of the odd ones, each row in `lanes` slots (a multiple of four) with at
    /// least one zero padding slot at its end. A strip's two neighbours across are then the
    /// other colour's slots `a - 1`, `a` of the same row for the even strip in slot `a`, and
    /// `a`, `a + 1` for the odd one, a padding slot (zero) where a neighbour is missing: the
    /// coupling across is the other colour's block read at two shifts, and each colour's
    /// recurrences along x are one pass over its block's registers, without branches. The
    /// padding slots have zero pivots and stay zero.
    #[inline(always)]
    fn solve_patch<S: pulp::Simd>(
        &mut self,
        simd: S,
        g: &[f64],
        x: &mut [f64],
    ) -> Result<usize, FdError> {
        let ny = self.grid.ny;
        let np = self.p1 - self.p0;
        let lanes = self.lanes;
        let theta = self.theta;
        let bound = if theta > 0.0 {
            theta / (1.0 - theta)
        } else {
            0.0
        };
        let cyk = simd.splat_f64s(self.cyk);
        // f64 per register; `lanes` is a multiple of four, so every colour's slots of a
        // row are whole registers
        let reg = lanes::lanes::<S>();
        let (mut pg, mut px, mut w) = (
            std::mem::take(&mut self.pg),
            std::mem::take(&mut self.px),
            std::mem::take(&mut self.w),
        );
        let sy = self.sy;
        for r in 0..np {
            let (k, ks) = (r * ny, r * sy);
            for (j, &q) in self.slots[k..k + ny].iter().enumerate() {
                pg[q] = g[k + j];
                px[q] = x[ks + j];
            }
        }
        let mut xrow = std::mem::take(&mut self.xrow);
        let colours: &[(usize, usize)] = if ny > 1 {
            &[(0, lanes - 1), (lanes, 0)]
        } else {
            &[(0, lanes - 1)]
        };
        let mut converged = None;
        for sweep in 1..=MAX_SWEEPS {
            let mut change = simd.splat_f64s(0.0);
            let mut size = simd.splat_f64s(0.0);
            for &(lo, shift) in colours {
                let col = lo / lanes;
                let nb = lanes / reg;
                // this colour's block (elements, registers) and the other colour's
                let (cb, cr) = (col * np * lanes, col * np * nb);
                let ob = (1 - col) * np * lanes;
                let m = np * nb;
                // Forward: w_r = g_r + Y x_r + c inv_{r-1} w_{r-1} on this colour's strips,
                // the neighbours across read from the other colour shifted by `shift - lanes`
                // (-1 for the even strips) and one more; the corners added to the end rows as
                // soon as they are formed.
                let g4 = &S::as_simd_f64s(&pg).0[cr..cr + m];
                let ci4 = &S::as_simd_f64s(&self.cinv_t).0[cr..cr + m];
                let off = ob + shift + lo - lanes;
                let l4 = &S::as_simd_f64s(&px[off..]).0[..m];
                let q4 = &S::as_simd_f64s(&px[off + 1..]).0[..m];
                {
                    let w4 = &mut S::as_mut_simd_f64s(&mut w).0[cr..cr + m];
                    // the first row, then its corner; the rows after it from their previous
                    let first = w4[..nb]
                        .iter_mut()
                        .zip(g4[..nb].iter().zip(l4[..nb].iter().zip(&q4[..nb])));
                    for (o, (&g, (&l, &q))) in first {
                        *o = simd.add_f64s(g, simd.mul_f64s(cyk, simd.add_f64s(l, q)));
                    }
                    if !self.g_left.is_empty() {
                        self.gather_row(&px, 0, &mut xrow);
                        self.corner_coupling(simd, &self.g_left, &xrow, lo, &mut w4[..nb]);
                    }
                    let (g, l, q, ci) = (&g4[nb..m], &l4[nb..m], &q4[nb..m], &ci4[..m - nb]);
                    for k in 0..m - nb {
                        let x = simd.add_f64s(g[k], simd.mul_f64s(cyk, simd.add_f64s(l[k], q[k])));
                        w4[k + nb] = simd.add_f64s(x, simd.mul_f64s(ci[k], w4[k]));
                    }
                }
                if !self.g_right.is_empty() {
                    self.gather_row(&px, np - 1, &mut xrow);
                    let k = cb + (np - 1) * lanes;
                    let w4 = S::as_mut_simd_f64s(&mut w[k..k + lanes]).0;
                    self.corner_coupling(simd, &self.g_right, &xrow, lo, w4);
                }
                // Back: x_r = inv_r w_r + c inv_r x_{r+1}, and the size of the change; the
                // last row first.
                let inv4 = &S::as_simd_f64s(&self.inv_t).0[cr..cr + m];
                let w4 = &S::as_simd_f64s(&w).0[cr..cr + m];
                let x4 = &mut S::as_mut_simd_f64s(&mut px).0[cr..cr + m];
                for k in (m - nb..m).rev() {
                    let xn = simd.mul_f64s(inv4[k], w4[k]);
                    change = simd.max_f64s(simd.abs_f64s(simd.sub_f64s(xn, x4[k])), change);
                    size = simd.max_f64s(simd.abs_f64s(xn), size);
                    x4[k] = xn;
                }
                let (inv, wr, ci) = (&inv4[..m - nb], &w4[..m - nb], &ci4[..m - nb]);
                for k in (0..m - nb).rev() {
                    let xn = simd.add_f64s(
                        simd.mul_f64s(inv[k], wr[k]),
                        simd.mul_f64s(ci[k], x4[k + nb]),
                    );
                    change = simd.max_f64s(simd.abs_f64s(simd.sub_f64s(xn, x4[k])), change);
                    size = simd.max_f64s(simd.abs_f64s(xn), size);
                    x4[k] = xn;
                }
            }
            let (change, size) = (lanes::max_lane(simd, change), lanes::max_lane(simd, size));
            if bound * change <= TOLERANCE * size || change == 0.0 {
                converged = Some(sweep);
                break;
            }
            if !change.is_finite() {
                break;
            }
        }
        for r in 0..np {
            let (k, ks) = (r * ny, r * sy);
            for (j, &q) in self.slots[k..k + ny].iter().enumerate() {
                x[ks + j] = px[q];
            }
        }
        (self.pg, self.px, self.w, self.xrow) = (pg, px, w, xrow);
        converged.ok_or_else(|| {
            FdError::Solver(format!(
                "split belt: the patch solve did not converge in {MAX_SWEEPS} sweeps (contraction bound {theta:e}); use the block solver"
            ))
        })
    }

    /// Physical displacement of row `i` into `out` (`ny` values).
    pub fn displacement_row(&self, i: usize, out: &mut [f64]) {
        let (ny, sy) = (self.grid.ny, self.sy);
        let r = i * sy..i * sy + ny;
        if self.is_exterior(i) {
            to_phys(&self.phi, &self.u[r], out);
        } else {
            out.copy_from_slice(&self.u[r]);
        }
    }

    /// Physical displacement of the patch rows, `(i - p0) * ny + j`.
    pub fn patch_displacement(&self) -> &[f64] {
        &self.up
    }

    /// Sum of the physical displacement across row `i`.
    pub fn row_sum(&self, i: usize) -> f64 {
        let ny = self.grid.ny;
        if self.is_exterior(i) {
            // only the uniform mode has a non-zero sum
            self.u[i * self.sy] * (ny as f64).sqrt()
        } else {
            self.u[i * self.sy..i * self.sy + ny].iter().sum()
        }
    }

    /// The whole physical displacement field, `i * ny + j`.
    pub fn displacement(&self) -> Vec<f64> {
        let ny = self.grid.ny;
        let mut out = vec![0.0; self.grid.len()];
        for (i, row) in out.chunks_exact_mut(ny).enumerate() {
            self.displacement_row(i, row);
        }
        out
    }
}
