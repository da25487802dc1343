//! The exact fast path of the linear belt: cosine modes across, tridiagonal systems along.
//!
//! When the contact stiffness depends on x only (the linear variant, eq. 24a as printed,
//! with no free margin strips: the steady $K_d(x)$ is the same on every strip), every
//! operator of [`super::belt::Belt`] separates,
//!
//! $$ K_0 = K_x \otimes I + I \otimes L_y, \qquad
//!    A = \kappa K_0 + \mathrm{diag}\bigl(M(4/\Delta t^2 + 2(\alpha + \sigma_i)/\Delta t) +
//!        K_{d,i}\bigr) \otimes I, \quad \kappa = 1 + 2\beta/\Delta t, $$
//!
//! with $K_x$ the tridiagonal $N_x \delta_{xx}$ plus $K_w$ and $L_y$ the cell-centred
//! $N_y \delta_{yy}$ with free edges. $L_y$ is diagonalised by the orthonormal cosine (DCT-II)
//! vectors
//!
//! $$ \phi_m(j) = c_m \cos\frac{\pi m (j + 1/2)}{n_y}, \quad
//!    \lambda_m = \frac{4 N_y}{\Delta y^2} \sin^2\frac{\pi m}{2 n_y}, \quad
//!    c_0 = \sqrt{1/n_y},\ c_{m>0} = \sqrt{2/n_y}, $$
//!
//! so in the modal coordinates $\hat w_{im} = \sum_j \phi_m(j) w_{ij}$ the Newmark system of
//! every step is $n_y$ independent SPD tridiagonal systems
//! $(\kappa (K_x + \lambda_m) + D)\ \hat w_{\cdot m} = \hat r_{\cdot m}$ along x, factored once
//! ($LDL^T$) and solved by two recurrences. The whole state (displacement, velocity,
//! acceleration) stays in modal coordinates; a step transforms only the rows that carry
//! load (the contact patch) into the modes, and the caller transforms back only the rows it
//! reads. The storage is `w[i * ny + m]`, the layout of the physical field, so each
//! recurrence runs over x with the modes as the inner (vectorised) loop.
//!
//! It is the same discrete system as the sparse Cholesky path, solved exactly (no iteration):
//! the two agree to round-off (`tests/it/dynamics.rs`), while a step costs O(n) plus
//! $2 n_p n_y^2$ for the $n_p$ loaded rows instead of a pair of sparse triangular solves.

use super::belt::{BeltGrid, BeltPhysics};
use crate::error::FdError;

/// The orthonormal cosine (DCT-II) vectors across `ny` cells, `phi[m * ny + j]` (module
/// docs).
pub(crate) fn cosine_modes(ny: usize) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    let mut phi = vec![0.0; ny * ny];
    for m in 0..ny {
        let c = if m == 0 {
            1.0 / ny as f64
        } else {
            2.0 / ny as f64
        }
        .sqrt();
        for j in 0..ny {
            phi[m * ny + j] = c * (pi * m as f64 * (j as f64 + 0.5) / ny as f64).cos();
        }
    }
    phi
}

/// The eigenvalue of the cell-centred $N_y \delta_{yy}$ with free edges per cosine mode
/// (N/m^3).
pub(crate) fn mode_eigenvalues(grid: &BeltGrid, phys: &BeltPhysics) -> Vec<f64> {
    let ny = grid.ny;
    let cy = phys.tension_y / (grid.dy * grid.dy);
    let pi = std::f64::consts::PI;
    (0..ny)
        .map(|m| 4.0 * cy * (pi * m as f64 / (2.0 * ny as f64)).sin().powi(2))
        .collect()
}

/// The linear belt in cosine modes across (see the module docs). Same physics, time step and
/// Newmark scheme as [`super::belt::Belt`] with a fixed contact stiffness `K_d(x)`.
#[derive(Debug, Clone)]
pub struct ModalBelt {
    grid: BeltGrid,
    /// `phi[m * ny + j]`, orthonormal.
    phi: Vec<f64>,
    /// Eigenvalue of the y operator per mode (N/m^3).
    lambda: Vec<f64>,
    /// Mass-proportional damping coefficient per x node, (alpha + sigma_i) M.
    damp: Vec<f64>,
    /// Contact stiffness per x node (N/m^3).
    kd: Vec<f64>,
    mass: f64,
    cx: f64,
    kw: f64,
    beta: f64,
    dt: f64,
    /// LDL^T of each mode's tridiagonal matrix: the sub-diagonal multipliers
    /// `l[i * ny + m]` (row i >= 1) and the inverted pivots `inv_d[i * ny + m]`.
    l: Vec<f64>,
    inv_d: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    y: Vec<f64>,
    /// The loaded rows of the current step in modal coordinates.
    fh: Vec<f64>,
}

impl ModalBelt {
    /// Builds and factors the modal systems for time step `dt` with the contact stiffness
    /// `kd_x` per x node (N/m^3, the same on every cell across). The belt starts at rest.
    pub fn new(grid: BeltGrid, phys: &BeltPhysics, dt: f64, kd_x: &[f64]) -> Result<Self, FdError> {
        super::belt::check_belt(&grid, phys, dt)?;
        super::belt::check_stiffness(kd_x, grid.nx)?;
        let (nx, ny) = (grid.nx, grid.ny);
        let phi = cosine_modes(ny);
        let lambda = mode_eigenvalues(&grid, phys);
        let mass = phys.mass_per_area;
        let damp: Vec<f64> = (0..nx)
            .map(|i| (phys.alpha + phys.sponge.get(i).copied().unwrap_or(0.0)) * mass)
            .collect();
        let cx = phys.tension_x / (grid.dx * grid.dx);
        let kscale = 1.0 + 2.0 * phys.beta / dt;
        let off = -kscale * cx;
        let mut l = vec![0.0; nx * ny];
        let mut inv_d = vec![0.0; nx * ny];
        for i in 0..nx {
            let base = mass * 4.0 / (dt * dt) + 2.0 * damp[i] / dt + kd_x[i];
            for m in 0..ny {
                let diag = kscale * (2.0 * cx + phys.sidewall_stiffness + lambda[m]) + base;
                let k = i * ny + m;
                let pivot = if i == 0 {
                    diag
                } else {
                    let lm = off * inv_d[k - ny];
                    l[k] = lm;
                    diag - lm * off
                };
                if !(pivot.is_finite() && pivot > 0.0) {
                    return Err(FdError::Solver(format!(
                        "modal belt matrix not positive definite at x node {i}, mode {m}"
                    )));
                }
                inv_d[k] = 1.0 / pivot;
            }
        }
        let n = grid.len();
        Ok(Self {
            grid,
            phi,
            lambda,
            damp,
            kd: kd_x.to_vec(),
            mass,
            cx,
            kw: phys.sidewall_stiffness,
            beta: phys.beta,
            dt,
            l,
            inv_d,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            rhs: vec![0.0; n],
            y: vec![0.0; n],
            fh: Vec::new(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> &BeltGrid {
        &self.grid
    }

    /// Modal row `out[m] = sum_j phi_m(j) w[j]` of one physical row `w` (length ny).
    fn row_to_modes(&self, w: &[f64], out: &mut [f64]) {
        let ny = self.grid.ny;
        for m in 0..ny {
            let p = &self.phi[m * ny..(m + 1) * ny];
            out[m] = p.iter().zip(w).map(|(a, b)| a * b).sum();
        }
    }

    /// Physical row `out[j] = sum_m phi_m(j) w_hat[m]` of one modal row.
    fn modes_to_row(&self, w_hat: &[f64], out: &mut [f64]) {
        let ny = self.grid.ny;
        out.fill(0.0);
        for (m, &c) in w_hat.iter().enumerate() {
            let p = &self.phi[m * ny..(m + 1) * ny];
            for (o, &pj) in out.iter_mut().zip(p) {
                *o += c * pj;
            }
        }
    }

    /// `out = (K_x + lambda_m) w_hat` in modal coordinates (ghost nodes zero at the x ends).
    fn apply_k0_modal(&self, w: &[f64], out: &mut [f64]) {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        for i in 0..nx {
            for m in 0..ny {
                let k = i * ny + m;
                let left = if i > 0 { w[k - ny] } else { 0.0 };
                let right = if i + 1 < nx { w[k + ny] } else { 0.0 };
                out[k] = (self.kw + self.lambda[m]) * w[k] + self.cx * (2.0 * w[k] - left - right);
            }
        }
    }

    /// Sets the physical displacement `u`, velocity `v` and load `f` (full grids, `i * ny + j`)
    /// and the consistent acceleration, as [`super::belt::Belt::set_state`] with the fixed
    /// contact stiffness.
    pub fn set_state(&mut self, u: &[f64], v: &[f64], f: &[f64]) -> Result<(), FdError> {
        let n = self.grid.len();
        super::belt::check_state(n, [u, v, f])?;
        let ny = self.grid.ny;
        let mut fh = vec![0.0; n];
        let (mut uh, mut vh) = (vec![0.0; n], vec![0.0; n]);
        for i in 0..self.grid.nx {
            let r = i * ny..(i + 1) * ny;
            self.row_to_modes(&u[r.clone()], &mut uh[r.clone()]);
            self.row_to_modes(&v[r.clone()], &mut vh[r.clone()]);
            self.row_to_modes(&f[r.clone()], &mut fh[r]);
        }
        let mut k0u = vec![0.0; n];
        let mut k0v = vec![0.0; n];
        self.apply_k0_modal(&uh, &mut k0u);
        self.apply_k0_modal(&vh, &mut k0v);
        for i in 0..self.grid.nx {
            for m in 0..ny {
                let k = i * ny + m;
                self.a[k] = (fh[k]
                    - self.damp[i] * vh[k]
                    - self.beta * k0v[k]
                    - k0u[k]
                    - self.kd[i] * uh[k])
                    / self.mass;
            }
        }
        self.u = uh;
        self.v = vh;
        Ok(())
    }

    /// Advances one step under the load per area `f_rows` (N/m^2) on the x rows
    /// `first_row ..` (`f_rows[(i - first_row) * ny + j]`, physical layout); the load is zero
    /// on every other row.
    pub fn step(&mut self, f_rows: &[f64], first_row: usize) -> Result<(), FdError> {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        if f_rows.len() % ny != 0 || first_row + f_rows.len() / ny > nx {
            return Err(FdError::InvalidParameter {
                name: "load",
                value: f_rows.len() as f64,
                reason: "load rows do not fit the belt grid",
            });
        }
        let dt = self.dt;
        let (c0, c1, c2) = (4.0 / (dt * dt), 4.0 / dt, 2.0 / dt);
        let (mass, beta, cx, kw) = (self.mass, self.beta, self.cx, self.kw);
        // The load rows in modal coordinates.
        let mut fh = std::mem::take(&mut self.fh);
        fh.resize(f_rows.len(), 0.0);
        for (row, out) in f_rows.chunks_exact(ny).zip(fh.chunks_exact_mut(ny)) {
            self.row_to_modes(row, out);
        }
        let loaded = first_row..first_row + f_rows.len() / ny;
        // y = c2 u + v, the velocity-like vector the damping acts on.
        for ((y, &u), &v) in self.y.iter_mut().zip(&self.u).zip(&self.v) {
            *y = c2 * u + v;
        }
        // One sweep up x: the right-hand side of row i,
        //   M (c0 u + c1 v + a) + (alpha + sigma_i) M y + beta (K_x + lambda) y + f,
        // and at once the forward recurrence of the LDL^T solve, modes innermost.
        let mut rhs = std::mem::take(&mut self.rhs);
        let zero_row = vec![0.0; ny];
        for i in 0..nx {
            let r = i * ny..(i + 1) * ny;
            let y_left = if i > 0 {
                &self.y[r.start - ny..r.start]
            } else {
                &zero_row[..]
            };
            let y_right = if i + 1 < nx {
                &self.y[r.end..r.end + ny]
            } else {
                &zero_row[..]
            };
            let damp = self.damp[i];
            let (done, rest) = rhs.split_at_mut(r.start);
            let out = &mut rest[..ny];
            let prev = if i > 0 {
                &done[r.start - ny..]
            } else {
                &zero_row[..]
            };
            let l = &self.l[r.clone()];
            let (u, v, a, y) = (
                &self.u[r.clone()],
                &self.v[r.clone()],
                &self.a[r.clone()],
                &self.y[r.clone()],
            );
            for m in 0..ny {
                let k0y = (kw + self.lambda[m]) * y[m] + cx * (2.0 * y[m] - y_left[m] - y_right[m]);
                out[m] = mass * (c0 * u[m] + c1 * v[m] + a[m]) + damp * y[m] + beta * k0y
                    - l[m] * prev[m];
            }
            if loaded.contains(&i) {
                let f = &fh[(i - first_row) * ny..(i - first_row + 1) * ny];
                for m in 0..ny {
                    out[m] += f[m];
                }
            }
        }
        self.fh = fh;
        // One sweep down x: the backward recurrence, then the Newmark update of the row.
        for i in (0..nx).rev() {
            let r = i * ny..(i + 1) * ny;
            let (cur, next) = rhs.split_at_mut(r.end);
            let cur = &mut cur[r.start..];
            let inv = &self.inv_d[r.clone()];
            if i + 1 < nx {
                let l = &self.l[r.end..r.end + ny];
                let next = &next[..ny];
                for m in 0..ny {
                    cur[m] = cur[m] * inv[m] - l[m] * next[m];
                }
            } else {
                for m in 0..ny {
                    cur[m] *= inv[m];
                }
            }
            let (u, v, a) = (
                &mut self.u[r.clone()],
                &mut self.v[r.clone()],
                &mut self.a[r.clone()],
            );
            for m in 0..ny {
                let un = cur[m];
                let du = un - u[m];
                let an = c0 * du - c1 * v[m] - a[m];
                v[m] = c2 * du - v[m];
                a[m] = an;
                u[m] = un;
            }
        }
        self.rhs = rhs;
        if let Some(k) = self.u.iter().position(|v| !v.is_finite()) {
            return Err(FdError::NonFinite {
                what: "belt displacement",
                index: k,
            });
        }
        Ok(())
    }

    /// Physical displacement of x rows `first_row ..` into `out` (`(i - first_row) * ny + j`).
    pub fn displacement_rows(&self, first_row: usize, out: &mut [f64]) {
        let ny = self.grid.ny;
        for (r, row) in out.chunks_exact_mut(ny).enumerate() {
            let k = (first_row + r) * ny;
            self.modes_to_row(&self.u[k..k + ny], row);
        }
    }

    /// Sum of the physical displacement across x row `i`, $\sum_j w_{ij}$: only the uniform
    /// mode has a non-zero sum, so this is $\sqrt{n_y}\ \hat w_{i0}$ (no transform).
    pub fn row_sum(&self, i: usize) -> f64 {
        let ny = self.grid.ny;
        self.u[i * ny] * (ny as f64).sqrt()
    }

    /// The whole physical displacement field, `i * ny + j`.
    pub fn displacement(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.grid.len()];
        self.displacement_rows(0, &mut out);
        out
    }
}
