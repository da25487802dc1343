//! An exact direct solver of the belt's Newmark system that refactors only the contact rows:
//! a twisted block-tridiagonal $LDL^T$ factorization.
//!
//! In the node order `i * ny + j` the effective matrix of [`super::belt::Belt`] is block
//! tridiagonal along x, with $n_y \times n_y$ diagonal blocks $A_i$ (the y coupling, the
//! diagonal terms and the contact stiffness of row $i$) and off-diagonal blocks
//! $-c\,I$, $c = (1 + 2\beta/\Delta t)\,N_x/\Delta x^2$. Eliminating from the left gives the
//! pivots $D^L_0 = A_0$, $D^L_i = A_i - c^2 (D^L_{i-1})^{-1}$, and from the right
//! $D^R_{n-1} = A_{n-1}$, $D^R_i = A_i - c^2 (D^R_{i+1})^{-1}$. The two sweeps meet at a twist
//! row $t$ with the pivot $T = A_t - c^2 (D^L_{t-1})^{-1} - c^2 (D^R_{t+1})^{-1}$; then
//!
//! $$ y_i = r_i + c (D^L_{i-1})^{-1} y_{i-1} \ (i < t), \qquad
//!    y_i = r_i + c (D^R_{i+1})^{-1} y_{i+1} \ (i > t), $$
//! $$ x_t = T^{-1}\bigl(r_t + c (D^L_{t-1})^{-1} y_{t-1} + c (D^R_{t+1})^{-1} y_{t+1}\bigr), $$
//! $$ x_i = (D^L_i)^{-1}(y_i + c\,x_{i+1}) \ (i < t), \qquad
//!    x_i = (D^R_i)^{-1}(y_i + c\,x_{i-1}) \ (i > t). $$
//!
//! The contact stiffness acts only on the rows $r_0 \le i < r_1$ under the patch. Rows
//! before $r_0$ and after $r_1 - 1$ carry none, so their left and right pivots are those of the
//! free belt, computed once; with the twist at $t = r_1 - 1$ a change of the contact set
//! recomputes only the left pivots of the patch rows and the twist pivot, $n_p$ inversions of
//! $n_y \times n_y$ blocks, instead of a numeric sparse Cholesky of the whole belt. A solve is
//! two block sweeps over the belt, $2 n_x n_y^2$ multiply-adds. It is exact (no iteration) and
//! agrees with the sparse Cholesky to round-off (`tests/it/dynamics.rs`).

use super::belt::{BeltGrid, BeltPhysics};
use crate::error::FdError;

/// The twisted block factorization of the belt's effective matrix (see the module docs).
#[derive(Debug, Clone)]
pub struct BlockFactor {
    nx: usize,
    ny: usize,
    /// Coupling `c` of the off-diagonal blocks `-c I`.
    c: f64,
    /// Coupling of neighbouring cells across inside a block (the off-diagonal `-kscale c_y`).
    off_y: f64,
    /// Diagonal of every block without the contact stiffness, per node.
    base_diag: Vec<f64>,
    /// Inverted left pivots of the free belt, `nx` blocks of `ny * ny`.
    inv_l0: Vec<f64>,
    /// Inverted right pivots of the free belt.
    inv_r0: Vec<f64>,
    /// Inverted left pivots of the rows `r0 .. t` under the current contact stiffness.
    inv_l: Vec<f64>,
    /// Inverted twist pivot.
    inv_t: Vec<f64>,
    /// First contact row and the twist row.
    r0: usize,
    t: usize,
    /// Scratch: one block and two rows.
    work: Vec<f64>,
    y: Vec<f64>,
}

/// Inverts the symmetric positive definite `n x n` matrix `a` (row major) in place by
/// Gauss-Jordan elimination without pivoting (stable for SPD matrices); `row` is scratch.
fn spd_invert(a: &mut [f64], n: usize, row: &mut Vec<f64>) -> Result<(), FdError> {
    row.resize(n, 0.0);
    for k in 0..n {
        let p = a[k * n + k];
        if !(p.is_finite() && p > 0.0) {
            return Err(FdError::Solver(format!(
                "belt block not positive definite (pivot {p:e} at {k})"
            )));
        }
        let inv = 1.0 / p;
        a[k * n + k] = 1.0;
        for v in &mut a[k * n..(k + 1) * n] {
            *v *= inv;
        }
        row.copy_from_slice(&a[k * n..(k + 1) * n]);
        for (i, ri) in a.chunks_exact_mut(n).enumerate() {
            if i == k {
                continue;
            }
            let f = ri[k];
            if f == 0.0 {
                continue;
            }
            ri[k] = 0.0;
            for (x, &y) in ri.iter_mut().zip(row.iter()) {
                *x -= f * y;
            }
        }
    }
    Ok(())
}

/// `out = m v` for an `n x n` row-major block.
#[inline]
fn block_mul(m: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    for (i, o) in out.iter_mut().enumerate() {
        let row = &m[i * n..(i + 1) * n];
        *o = row.iter().zip(v).map(|(a, b)| a * b).sum();
    }
}

impl BlockFactor {
    /// Factors the belt of `grid` and `phys` at time step `dt` without contact stiffness.
    pub fn new(grid: &BeltGrid, phys: &BeltPhysics, dt: f64) -> Result<Self, FdError> {
        super::belt::check_belt(grid, phys, dt)?;
        let (nx, ny) = (grid.nx, grid.ny);
        let kscale = 1.0 + 2.0 * phys.beta / dt;
        let cx = phys.tension_x / (grid.dx * grid.dx);
        let cy = phys.tension_y / (grid.dy * grid.dy);
        let mut base_diag = vec![0.0; nx * ny];
        for i in 0..nx {
            let sigma = phys.sponge.get(i).copied().unwrap_or(0.0);
            let mass = phys.mass_per_area * (4.0 / (dt * dt) + 2.0 * (phys.alpha + sigma) / dt);
            for j in 0..ny {
                let nbrs = (j > 0) as usize + (j + 1 < ny) as usize;
                base_diag[i * ny + j] =
                    kscale * (2.0 * cx + cy * nbrs as f64 + phys.sidewall_stiffness) + mass;
            }
        }
        let mut f = Self {
            nx,
            ny,
            c: kscale * cx,
            off_y: -kscale * cy,
            base_diag,
            inv_l0: vec![0.0; nx * ny * ny],
            inv_r0: vec![0.0; nx * ny * ny],
            inv_l: Vec::new(),
            inv_t: vec![0.0; ny * ny],
            r0: 0,
            t: nx - 1,
            work: vec![0.0; ny * ny],
            y: vec![0.0; nx * ny],
        };
        let zero = vec![0.0; ny];
        let bs = ny * ny;
        let mut scratch = Vec::new();
        for i in 0..nx {
            let mut blk = f.block(i, &zero);
            if i > 0 {
                let prev = &f.inv_l0[(i - 1) * bs..i * bs];
                for (b, p) in blk.iter_mut().zip(prev) {
                    *b -= f.c * f.c * p;
                }
            }
            spd_invert(&mut blk, ny, &mut scratch)?;
            f.inv_l0[i * bs..(i + 1) * bs].copy_from_slice(&blk);
        }
        for i in (0..nx).rev() {
            let mut blk = f.block(i, &zero);
            if i + 1 < nx {
                let next = &f.inv_r0[(i + 1) * bs..(i + 2) * bs];
                for (b, p) in blk.iter_mut().zip(next) {
                    *b -= f.c * f.c * p;
                }
            }
            spd_invert(&mut blk, ny, &mut scratch)?;
            f.inv_r0[i * bs..(i + 1) * bs].copy_from_slice(&blk);
        }
        f.refactor(&vec![0.0; nx * ny])?;
        Ok(f)
    }

    /// The diagonal block `A_i` with the contact stiffness `kc_row` (length ny) of row `i`.
    fn block(&self, i: usize, kc_row: &[f64]) -> Vec<f64> {
        let ny = self.ny;
        let mut b = vec![0.0; ny * ny];
        for j in 0..ny {
            b[j * ny + j] = self.base_diag[i * ny + j] + kc_row[j];
            if j + 1 < ny {
                b[j * ny + j + 1] = self.off_y;
                b[(j + 1) * ny + j] = self.off_y;
            }
        }
        b
    }

    /// Refactors for the contact stiffness `kc` (per node, N/m^3, `i * ny + j`): only the
    /// rows from the first to the last that carry any are redone.
    pub fn refactor(&mut self, kc: &[f64]) -> Result<(), FdError> {
        let (nx, ny) = (self.nx, self.ny);
        let bs = ny * ny;
        let rows = |k: usize| k / ny;
        let first = kc.iter().position(|&k| k != 0.0).map(rows);
        let last = kc.iter().rposition(|&k| k != 0.0).map(rows);
        let (r0, t) = match (first, last) {
            (Some(a), Some(b)) => (a, b),
            _ => (nx - 1, nx - 1),
        };
        self.r0 = r0;
        self.t = t;
        self.inv_l.resize((t - r0) * bs, 0.0);
        let c2 = self.c * self.c;
        let mut scratch = Vec::new();
        for i in r0..t {
            let mut blk = self.block(i, &kc[i * ny..(i + 1) * ny]);
            if i > 0 {
                let prev = if i > r0 {
                    &self.inv_l[(i - 1 - r0) * bs..(i - r0) * bs]
                } else {
                    &self.inv_l0[(i - 1) * bs..i * bs]
                };
                for (b, p) in blk.iter_mut().zip(prev) {
                    *b -= c2 * p;
                }
            }
            spd_invert(&mut blk, ny, &mut scratch)?;
            self.inv_l[(i - r0) * bs..(i + 1 - r0) * bs].copy_from_slice(&blk);
        }
        let mut blk = self.block(t, &kc[t * ny..(t + 1) * ny]);
        if t > 0 {
            let prev = self.left_inv(t - 1);
            for (b, p) in blk.iter_mut().zip(prev) {
                *b -= c2 * p;
            }
        }
        if t + 1 < nx {
            let next = &self.inv_r0[(t + 1) * bs..(t + 2) * bs];
            for (b, p) in blk.iter_mut().zip(next) {
                *b -= c2 * p;
            }
        }
        spd_invert(&mut blk, ny, &mut scratch)?;
        self.inv_t = blk;
        Ok(())
    }

    /// The inverted left pivot of row `i < t`.
    fn left_inv(&self, i: usize) -> &[f64] {
        let bs = self.ny * self.ny;
        if i >= self.r0 {
            &self.inv_l[(i - self.r0) * bs..(i + 1 - self.r0) * bs]
        } else {
            &self.inv_l0[i * bs..(i + 1) * bs]
        }
    }

    /// Solves `A x = r` in place.
    pub fn solve_in_place(&mut self, r: &mut [f64]) {
        let (nx, ny, t, c) = (self.nx, self.ny, self.t, self.c);
        let bs = ny * ny;
        let mut y = std::mem::take(&mut self.y);
        let mut tmp = std::mem::take(&mut self.work);
        tmp.resize(ny, 0.0);
        y.copy_from_slice(r);
        // forward sweeps towards the twist row
        for i in 1..t {
            block_mul(self.left_inv(i - 1), &y[(i - 1) * ny..i * ny], &mut tmp);
            for (o, v) in y[i * ny..(i + 1) * ny].iter_mut().zip(&tmp) {
                *o += c * v;
            }
        }
        for i in (t + 1..nx.saturating_sub(1)).rev() {
            block_mul(
                &self.inv_r0[(i + 1) * bs..(i + 2) * bs],
                &y[(i + 1) * ny..(i + 2) * ny],
                &mut tmp,
            );
            for (o, v) in y[i * ny..(i + 1) * ny].iter_mut().zip(&tmp) {
                *o += c * v;
            }
        }
        // the twist row
        let mut rt = y[t * ny..(t + 1) * ny].to_vec();
        if t > 0 {
            block_mul(self.left_inv(t - 1), &y[(t - 1) * ny..t * ny], &mut tmp);
            for (o, v) in rt.iter_mut().zip(&tmp) {
                *o += c * v;
            }
        }
        if t + 1 < nx {
            block_mul(
                &self.inv_r0[(t + 1) * bs..(t + 2) * bs],
                &y[(t + 1) * ny..(t + 2) * ny],
                &mut tmp,
            );
            for (o, v) in rt.iter_mut().zip(&tmp) {
                *o += c * v;
            }
        }
        block_mul(&self.inv_t, &rt, &mut r[t * ny..(t + 1) * ny]);
        // back substitution outwards
        for i in (0..t).rev() {
            for j in 0..ny {
                rt[j] = y[i * ny + j] + c * r[(i + 1) * ny + j];
            }
            block_mul(self.left_inv(i), &rt, &mut r[i * ny..(i + 1) * ny]);
        }
        for i in t + 1..nx {
            for j in 0..ny {
                rt[j] = y[i * ny + j] + c * r[(i - 1) * ny + j];
            }
            block_mul(
                &self.inv_r0[i * bs..(i + 1) * bs],
                &rt,
                &mut r[i * ny..(i + 1) * ny],
            );
        }
        self.y = y;
        self.work = tmp;
    }
}
