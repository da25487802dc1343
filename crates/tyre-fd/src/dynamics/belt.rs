//! The discrete belt: grid, finite-difference operator, Newmark time stepping and the faer
//! sparse Cholesky factor of the effective matrix.
//!
//! Unknowns are the belt displacements `w[i * ny + j]` at node `i` along x (spacing `dx`,
//! `nx` nodes, `w = 0` on ghost nodes one step beyond both ends) and cell `j` across
//! (width `dy`, `ny` cells, no flux through the outer edges: a free membrane edge,
//! $N_y w_y = 0$). All operators are per unit belt area, so the semi-discrete system is
//!
//! $$ M \ddot w + C \dot w + (K_0 + K_c)\ w = f, $$
//!
//! with $M$ the mass per area (times the identity), $K_0$ the free-belt operator
//!
//! $$ K_0 w \text{ at cell } (i, j) = N_x \frac{2w_{ij} - w_{i-1,j} - w_{i+1,j}}{\Delta x^2} +
//!   N_y \sum_{j^\prime = j\pm1} \frac{w_{ij} - w_{ij^\prime}}{\Delta y^2} + K_w w_{ij} $$
//!
//! (second-order central differences; the y sum runs over the cells that exist),
//! $K_c$ a diagonal contact stiffness (a fixed part, the linear variant's $K_d(x)$, plus a
//! part that may change every step, the moving $(E^\ast /D)\ w_{r0}$), and the damping
//! $C = (\alpha + \sigma(x)) M + \beta K_0$ (Rayleigh damping plus the end sponge $\sigma$).

use faer::Side;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, Triplet};

use super::block::BlockFactor;
use crate::error::FdError;

/// Physical coefficients of the discrete belt, all per unit area.
#[derive(Debug, Clone, PartialEq)]
pub struct BeltPhysics {
    /// Mass per area M (kg/m^2).
    pub mass_per_area: f64,
    /// Tension along the belt N_x (N/m).
    pub tension_x: f64,
    /// Tension across the belt N_y (N/m); unused when there is one cell across.
    pub tension_y: f64,
    /// Sidewall (foundation) stiffness per area K_w (N/m^3).
    pub sidewall_stiffness: f64,
    /// Mass-proportional Rayleigh coefficient alpha (1/s).
    pub alpha: f64,
    /// Stiffness-proportional Rayleigh coefficient beta (s), applied to the free belt K_0.
    pub beta: f64,
    /// Extra mass-proportional damping sigma(x_i) of the absorbing sponge at each x node
    /// (1/s); empty means none.
    pub sponge: Vec<f64>,
}

/// Node layout of the discrete belt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeltGrid {
    /// Nodes along x.
    pub nx: usize,
    /// Cells across (1 for the 1-D belt).
    pub ny: usize,
    /// Node spacing along x (m).
    pub dx: f64,
    /// Cell width across (m); for the 1-D belt, the width the unit-width result is scaled to.
    pub dy: f64,
}

impl BeltGrid {
    /// Number of unknowns `nx * ny`.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Belt area carried by one node, `dx * dy` (m^2).
    pub fn cell_area(&self) -> f64 {
        self.dx * self.dy
    }
}

/// Newmark average-acceleration integrator of the belt ($\beta = 1/4$, $\gamma = 1/2$):
///
/// $$ \Bigl(K + \tfrac{2}{\Delta t} C + \tfrac{4}{\Delta t^2} M\Bigr) w_{n+1} = f_{n+1} +
///   M\Bigl(\tfrac{4}{\Delta t^2} w_n + \tfrac{4}{\Delta t} \dot w_n + \ddot w_n\Bigr) +
///   C\Bigl(\tfrac{2}{\Delta t} w_n + \dot w_n\Bigr), $$
///
/// $\ddot w_{n+1} = \tfrac{4}{\Delta t^2}(w_{n+1} - w_n) - \tfrac{4}{\Delta t}\dot w_n - \ddot w_n$,
/// $\dot w_{n+1} = \tfrac{2}{\Delta t}(w_{n+1} - w_n) - \dot w_n$. Unconditionally stable;
/// for constant $K$ and no damping or load it conserves
/// $E = \tfrac12 \dot w^T M \dot w + \tfrac12 w^T K w$ exactly, and with damping
/// $E_{n+1} - E_n = -\tfrac{\Delta t}{4} (\dot w_n + \dot w_{n+1})^T C (\dot w_n + \dot w_{n+1}) \le 0$.
///
/// [`Belt::new`]: the effective matrix is assembled once (lower triangle, faer CSC) and
/// factored by faer's sparse Cholesky (AMD ordering, symbolic analysis done once);
/// [`Belt::new_block`]: the twisted block factorization of [`super::block::BlockFactor`],
/// which refactors only the rows that carry moving contact stiffness. A step with an
/// unchanged contact stiffness costs one solve plus O(n) vector work; when the moving
/// stiffness changes, the sparse path rewrites the diagonal values and redoes the numeric
/// factorization on the stored symbolic structure, the block path recomputes the pivots of
/// the contact rows.
#[derive(Debug, Clone)]
pub struct Belt {
    grid: BeltGrid,
    phys: BeltPhysics,
    dt: f64,
    /// Fixed diagonal contact stiffness per node (N/m^3).
    kc_fixed: Vec<f64>,
    /// Current moving diagonal contact stiffness per node (N/m^3).
    kc_var: Vec<f64>,
    factor: Factor,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    refactorizations: usize,
}

/// The factored effective matrix: faer's sparse Cholesky of the whole belt, or the twisted
/// block factorization that refactors only the contact rows.
#[derive(Debug, Clone)]
enum Factor {
    Sparse(Box<SparseFactor>),
    Block(Box<BlockFactor>),
}

impl Factor {
    fn solve_in_place(&mut self, rhs: &mut [f64]) {
        let n = rhs.len();
        match self {
            Self::Sparse(f) => f
                .llt
                .solve_in_place(faer::MatMut::from_column_major_slice_mut(rhs, n, 1)),
            Self::Block(f) => f.solve_in_place(rhs),
        }
    }
}

#[derive(Debug, Clone)]
struct SparseFactor {
    mat: SparseColMat<usize, f64>,
    /// Position of each node's diagonal entry in the CSC values.
    diag_pos: Vec<usize>,
    /// Diagonal of the effective matrix without the moving stiffness.
    base_diag: Vec<f64>,
    symbolic: SymbolicLlt<usize>,
    llt: Llt<usize, f64>,
}

fn sponge_at(phys: &BeltPhysics, i: usize) -> f64 {
    phys.sponge.get(i).copied().unwrap_or(0.0)
}

impl Belt {
    /// Builds and factors the effective matrix for time step `dt`, with the fixed diagonal
    /// contact stiffness `kc_fixed` (per node, N/m^3; `None` = zero). The belt starts at rest.
    pub fn new(
        grid: BeltGrid,
        phys: BeltPhysics,
        dt: f64,
        kc_fixed: Option<&[f64]>,
    ) -> Result<Self, FdError> {
        Self::build(grid, phys, dt, kc_fixed, false)
    }

    /// As [`Belt::new`], factored by the twisted block factorization of
    /// [`super::block::BlockFactor`]: a change of the contact stiffness refactors only the rows
    /// from the first to the last that carry any, instead of the whole belt.
    pub fn new_block(
        grid: BeltGrid,
        phys: BeltPhysics,
        dt: f64,
        kc_fixed: Option<&[f64]>,
    ) -> Result<Self, FdError> {
        Self::build(grid, phys, dt, kc_fixed, true)
    }

    fn build(
        grid: BeltGrid,
        phys: BeltPhysics,
        dt: f64,
        kc_fixed: Option<&[f64]>,
        block: bool,
    ) -> Result<Self, FdError> {
        check_belt(&grid, &phys, dt)?;
        let n = grid.len();
        let kc_fixed = match kc_fixed {
            Some(k) => {
                check_stiffness(k, n)?;
                k.to_vec()
            }
            None => vec![0.0; n],
        };

        let factor = if block {
            Factor::Block(Box::new(BlockFactor::new(&grid, &phys, dt, &kc_fixed)?))
        } else {
            Factor::Sparse(Box::new(SparseFactor::new(&grid, &phys, dt, &kc_fixed)?))
        };
        Ok(Self {
            grid,
            phys,
            dt,
            kc_fixed,
            kc_var: vec![0.0; n],
            factor,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
            refactorizations: 1,
        })
    }
}

impl SparseFactor {
    fn new(
        grid: &BeltGrid,
        phys: &BeltPhysics,
        dt: f64,
        kc_fixed: &[f64],
    ) -> Result<Self, FdError> {
        let n = grid.len();
        let kscale = 1.0 + 2.0 * phys.beta / dt;
        let (mat, base_diag) = assemble(grid, phys, kscale, |i, k| {
            phys.mass_per_area * (4.0 / (dt * dt) + 2.0 * (phys.alpha + sponge_at(phys, i)) / dt)
                + kc_fixed[k]
        })?;
        let col_ptr = mat.symbolic().col_ptr();
        let row_idx = mat.symbolic().row_idx();
        let mut diag_pos = vec![0usize; n];
        for c in 0..n {
            let pos = (col_ptr[c]..col_ptr[c + 1])
                .find(|&p| row_idx[p] == c)
                .ok_or_else(|| FdError::Solver(format!("no diagonal entry in column {c}")))?;
            diag_pos[c] = pos;
        }
        let symbolic = SymbolicLlt::try_new(mat.symbolic(), Side::Lower)
            .map_err(|e| FdError::Solver(format!("symbolic Cholesky of the belt matrix: {e:?}")))?;
        let llt = Llt::try_new_with_symbolic(symbolic.clone(), mat.as_ref(), Side::Lower)
            .map_err(|e| FdError::Solver(format!("Cholesky of the belt matrix: {e:?}")))?;
        Ok(Self {
            mat,
            diag_pos,
            base_diag,
            symbolic,
            llt,
        })
    }

    /// Rewrites the diagonal with the moving stiffness `kc_var` and refactors numerically.
    fn refactor(&mut self, kc_var: &[f64]) -> Result<(), FdError> {
        let vals = self.mat.val_mut();
        for (c, &k) in kc_var.iter().enumerate() {
            vals[self.diag_pos[c]] = self.base_diag[c] + k;
        }
        self.llt =
            Llt::try_new_with_symbolic(self.symbolic.clone(), self.mat.as_ref(), Side::Lower)
                .map_err(|e| FdError::Solver(format!("Cholesky of the belt matrix: {e:?}")))?;
        Ok(())
    }
}

impl Belt {
    /// The grid.
    pub fn grid(&self) -> &BeltGrid {
        &self.grid
    }

    /// The time step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Displacement w at every node (m), index `i * ny + j`.
    pub fn displacement(&self) -> &[f64] {
        &self.u
    }

    /// Velocity at every node (m/s).
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// How many numeric Cholesky factorizations have been done so far (1 after `new`).
    pub fn refactorizations(&self) -> usize {
        self.refactorizations
    }

    /// `out = K_0 w` (the free-belt operator, per unit area).
    pub fn apply_k0(&self, w: &[f64], out: &mut [f64]) {
        apply_k0(&self.grid, &self.phys, w, out);
    }

    /// Sets displacement and velocity, the load `f` (per area, N/m^2) and moving stiffness
    /// `kc` (per node, N/m^3; `None` = zero) acting now, and the consistent acceleration
    /// $\ddot w = M^{-1}(f - C\dot w - K w)$.
    pub fn set_state(
        &mut self,
        u: &[f64],
        v: &[f64],
        f: &[f64],
        kc: Option<&[f64]>,
    ) -> Result<(), FdError> {
        let n = self.grid.len();
        check_state(n, [u, v, f])?;
        self.u.copy_from_slice(u);
        self.v.copy_from_slice(v);
        self.update_kc(kc)?;
        // a = (f - C v - K u) / M, C v = (alpha + sigma) M v + beta K0 v.
        let mut k0u = vec![0.0; n];
        let mut k0v = vec![0.0; n];
        apply_k0(&self.grid, &self.phys, u, &mut k0u);
        apply_k0(&self.grid, &self.phys, v, &mut k0v);
        let m = self.phys.mass_per_area;
        for i in 0..self.grid.nx {
            let damp = self.phys.alpha + sponge_at(&self.phys, i);
            for j in 0..self.grid.ny {
                let k = i * self.grid.ny + j;
                let kc = self.kc_fixed[k] + self.kc_var[k];
                self.a[k] =
                    (f[k] - damp * m * v[k] - self.phys.beta * k0v[k] - k0u[k] - kc * u[k]) / m;
            }
        }
        Ok(())
    }

    fn update_kc(&mut self, kc: Option<&[f64]>) -> Result<(), FdError> {
        let changed =
            take_moving_stiffness(&mut self.kc_var, kc, "length does not match the belt grid")?;
        if changed {
            match &mut self.factor {
                Factor::Sparse(f) => f.refactor(&self.kc_var)?,
                Factor::Block(f) => f.refactor(&self.kc_var)?,
            }
            self.refactorizations += 1;
        }
        Ok(())
    }

    /// Advances one step: `f` is the load per area at the new time (N/m^2), `kc` the moving
    /// contact stiffness at the new time (per node, N/m^3; `None` = zero).
    pub fn step(&mut self, f: &[f64], kc: Option<&[f64]>) -> Result<(), FdError> {
        let n = self.grid.len();
        if f.len() != n {
            return Err(FdError::InvalidParameter {
                name: "load",
                value: f.len() as f64,
                reason: "length does not match the belt grid",
            });
        }
        self.update_kc(kc)?;
        let dt = self.dt;
        let (c0, c1, c2) = (4.0 / (dt * dt), 4.0 / dt, 2.0 / dt);
        let m = self.phys.mass_per_area;
        // tmp = y = c2 u + v; rhs = f + M (c0 u + c1 v + a) + (alpha + sigma) M y + beta K0 y.
        for k in 0..n {
            self.tmp[k] = c2 * self.u[k] + self.v[k];
        }
        if self.phys.beta != 0.0 {
            apply_k0(&self.grid, &self.phys, &self.tmp, &mut self.rhs);
        } else {
            self.rhs.fill(0.0);
        }
        let ny = self.grid.ny;
        for i in 0..self.grid.nx {
            let damp = (self.phys.alpha + sponge_at(&self.phys, i)) * m;
            for j in 0..ny {
                let k = i * ny + j;
                self.rhs[k] = f[k]
                    + m * (c0 * self.u[k] + c1 * self.v[k] + self.a[k])
                    + damp * self.tmp[k]
                    + self.phys.beta * self.rhs[k];
            }
        }
        self.factor.solve_in_place(&mut self.rhs);
        for k in 0..n {
            let un = self.rhs[k];
            if !un.is_finite() {
                return Err(FdError::NonFinite {
                    what: "belt displacement",
                    index: k,
                });
            }
            let du = un - self.u[k];
            let an = c0 * du - c1 * self.v[k] - self.a[k];
            self.v[k] = c2 * du - self.v[k];
            self.a[k] = an;
            self.u[k] = un;
        }
        Ok(())
    }

    /// Newmark's conserved quantity over the whole belt (J):
    /// $\tfrac12 \dot w^T M \dot w + \tfrac12 w^T (K_0 + K_{c,\text{fixed}}) w$ times the cell area.
    /// (The moving stiffness is not included: with it the system is not autonomous.)
    pub fn energy(&self) -> f64 {
        let n = self.grid.len();
        let mut k0u = vec![0.0; n];
        apply_k0(&self.grid, &self.phys, &self.u, &mut k0u);
        let mut e = 0.0;
        for k in 0..n {
            e += 0.5 * self.phys.mass_per_area * self.v[k] * self.v[k]
                + 0.5 * self.u[k] * (k0u[k] + self.kc_fixed[k] * self.u[k]);
        }
        e * self.grid.cell_area()
    }

    /// One solve with the current factor, in place: a pair of sparse triangular solves, or
    /// the two block sweeps (the floor of a step's cost; exposed for the bench).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) {
        self.factor.solve_in_place(rhs);
    }
}

/// Checks the grid, the physics and the time step of a belt: typed errors naming the
/// parameter.
pub(crate) fn check_belt(grid: &BeltGrid, phys: &BeltPhysics, dt: f64) -> Result<(), FdError> {
    if grid.is_empty() {
        return Err(FdError::InvalidParameter {
            name: "grid",
            value: 0.0,
            reason: "the belt grid has no node",
        });
    }
    let checks = [
        ("dt", dt, true),
        ("dx", grid.dx, true),
        ("dy", grid.dy, true),
        ("mass_per_area", phys.mass_per_area, true),
        ("tension", phys.tension_x, false),
        ("tension_y", phys.tension_y, false),
        ("sidewall_stiffness", phys.sidewall_stiffness, false),
        ("alpha", phys.alpha, false),
        ("beta", phys.beta, false),
    ];
    for (name, value, strict) in checks {
        let ok = value.is_finite() && if strict { value > 0.0 } else { value >= 0.0 };
        if !ok {
            return Err(FdError::InvalidParameter {
                name,
                value,
                reason: if strict {
                    "must be positive and finite"
                } else {
                    "must be non-negative and finite"
                },
            });
        }
    }
    if let Some(&bad) = phys.sponge.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(FdError::InvalidParameter {
            name: "sponge",
            value: bad,
            reason: "sponge damping must be non-negative and finite",
        });
    }
    Ok(())
}

/// Checks a fixed contact stiffness: `len` values, each non-negative and finite.
/// The state vectors (displacement, velocity, load) of a belt of `n` nodes, each `n` long.
pub(crate) fn check_state(n: usize, [u, v, f]: [&[f64]; 3]) -> Result<(), FdError> {
    for (what, s) in [("displacement", u), ("velocity", v), ("load", f)] {
        if s.len() != n {
            return Err(FdError::InvalidParameter {
                name: what,
                value: s.len() as f64,
                reason: "length does not match the belt grid",
            });
        }
    }
    Ok(())
}

/// Takes the moving contact stiffness `kc` (None = zero) into `stored`, checked (as long as
/// `stored`, `length` the message otherwise; non-negative and finite) only when it differs;
/// whether it changed.
pub(crate) fn take_moving_stiffness(
    stored: &mut [f64],
    kc: Option<&[f64]>,
    length: &'static str,
) -> Result<bool, FdError> {
    let Some(k) = kc else {
        let any = stored.iter().any(|&s| s != 0.0);
        stored.fill(0.0);
        return Ok(any);
    };
    if k.len() != stored.len() {
        return Err(FdError::InvalidParameter {
            name: "moving contact stiffness",
            value: k.len() as f64,
            reason: length,
        });
    }
    if k == &*stored {
        return Ok(false);
    }
    // the check without an early exit (it vectorises), the culprit looked up only on failure
    let valid = k
        .iter()
        .fold(true, |ok, s| ok & (0.0..f64::INFINITY).contains(s));
    if let Some(&bad) = (!valid)
        .then(|| k.iter().find(|s| !(s.is_finite() && **s >= 0.0)))
        .flatten()
    {
        return Err(FdError::InvalidParameter {
            name: "contact stiffness",
            value: bad,
            reason: "must be non-negative and finite",
        });
    }
    stored.copy_from_slice(k);
    Ok(true)
}

pub(crate) fn check_stiffness(k: &[f64], len: usize) -> Result<(), FdError> {
    if k.len() != len {
        return Err(FdError::InvalidParameter {
            name: "k_dynamic",
            value: k.len() as f64,
            reason: "needs one contact stiffness per belt node",
        });
    }
    if let Some(&bad) = k.iter().find(|s| !(s.is_finite() && **s >= 0.0)) {
        return Err(FdError::InvalidParameter {
            name: "k_dynamic",
            value: bad,
            reason: "contact stiffness must be non-negative and finite",
        });
    }
    Ok(())
}

/// Lower triangle of `kscale * K_0 + diag(extra(i, k))` (node `k = i * ny + j`) in faer CSC
/// form, and its diagonal.
fn assemble(
    grid: &BeltGrid,
    phys: &BeltPhysics,
    kscale: f64,
    extra: impl Fn(usize, usize) -> f64,
) -> Result<(SparseColMat<usize, f64>, Vec<f64>), FdError> {
    let (nx, ny) = (grid.nx, grid.ny);
    let n = grid.len();
    let cx = phys.tension_x / (grid.dx * grid.dx);
    let cy = phys.tension_y / (grid.dy * grid.dy);
    let mut trip = Vec::with_capacity(3 * n);
    let mut diag = vec![0.0; n];
    for i in 0..nx {
        for j in 0..ny {
            let k = i * ny + j;
            let ny_nbrs = (j > 0) as usize + (j + 1 < ny) as usize;
            let k0 = 2.0 * cx + cy * ny_nbrs as f64 + phys.sidewall_stiffness;
            diag[k] = kscale * k0 + extra(i, k);
            trip.push(Triplet::new(k, k, diag[k]));
            if j + 1 < ny {
                trip.push(Triplet::new(k + 1, k, -kscale * cy));
            }
            if i + 1 < nx {
                trip.push(Triplet::new(k + ny, k, -kscale * cx));
            }
        }
    }
    let mat = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| FdError::Solver(format!("assembling the belt matrix: {e:?}")))?;
    Ok((mat, diag))
}

/// Static displacement of the free belt with a diagonal contact stiffness:
/// solves $(K_0 + K_c) w = f$ on `grid` (faer sparse Cholesky). `kc` and `f` are per node
/// (N/m^3 and N/m^2).
pub fn static_displacement(
    grid: &BeltGrid,
    phys: &BeltPhysics,
    kc: &[f64],
    f: &[f64],
) -> Result<Vec<f64>, FdError> {
    let n = grid.len();
    for (name, s) in [("contact stiffness", kc), ("load", f)] {
        if s.len() != n {
            return Err(FdError::InvalidParameter {
                name,
                value: s.len() as f64,
                reason: "length does not match the belt grid",
            });
        }
    }
    let (mat, _) = assemble(grid, phys, 1.0, |_, k| kc[k])?;
    let llt = mat
        .sp_cholesky(Side::Lower)
        .map_err(|e| FdError::Solver(format!("Cholesky of the static belt matrix: {e:?}")))?;
    let mut w = f.to_vec();
    llt.solve_in_place(faer::MatMut::from_column_major_slice_mut(&mut w, n, 1));
    Ok(w)
}

/// `out = K_0 w` for the free belt of `grid` (per unit area), ghost nodes `w = 0` beyond the
/// x ends and no flux through the y edges.
pub fn apply_k0(grid: &BeltGrid, phys: &BeltPhysics, w: &[f64], out: &mut [f64]) {
    let (nx, ny) = (grid.nx, grid.ny);
    let cx = phys.tension_x / (grid.dx * grid.dx);
    let cy = phys.tension_y / (grid.dy * grid.dy);
    for i in 0..nx {
        for j in 0..ny {
            let k = i * ny + j;
            let wk = w[k];
            let left = if i > 0 { w[k - ny] } else { 0.0 };
            let right = if i + 1 < nx { w[k + ny] } else { 0.0 };
            let mut s = phys.sidewall_stiffness * wk + cx * (2.0 * wk - left - right);
            if j > 0 {
                s += cy * (wk - w[k - 1]);
            }
            if j + 1 < ny {
                s += cy * (wk - w[k + 1]);
            }
            out[k] = s;
        }
    }
}
