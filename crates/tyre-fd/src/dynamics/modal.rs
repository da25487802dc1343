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
//! reads. The storage is `w[i * sy + m]`, each x row's modes in `sy` slots ($n_y$ rounded up
//! to a multiple of four, the padding zero), so that a row is whole vector registers: the
//! step runs inside `pulp`'s runtime dispatch (AVX2 where the CPU has it), as the split
//! belt's exterior does ([`super::split`], "In vector registers"): the right-hand side is one
//! pass over the registers of all rows, the load's rows are taken into the modes as a sum of
//! the cosine vectors' columns, four modes at a time, and the forward recurrence along x is
//! one pass, the back recurrence fused with Newmark's update another. Rust does not fuse or
//! reorder floating-point operations, so the numbers do not depend on the vector extensions.
//!
//! It is the same discrete system as the sparse Cholesky path, solved exactly (no iteration):
//! the two agree to round-off (`tests/it/dynamics.rs`), while a step costs O(n) plus
//! $2 n_p n_y^2$ for the $n_p$ loaded rows instead of a pair of sparse triangular solves.

use super::belt::{BeltGrid, BeltPhysics};
use super::lanes::{self, Kernel, rhs_register};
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
    /// The same vectors by registers of the step's vector width `w` (four modes with AVX2):
    /// `phi_r[(b * ny + j) * w + l] = phi_{b w + l}(j)` (zero for modes past `ny`), so that
    /// register `b` of a row's modes is a sum over `ny` consecutive registers.
    phi_r: Vec<f64>,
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
    /// Coupling of neighbouring rows, `c = kappa c_x`, and `beta c_x`.
    c: f64,
    bcx: f64,
    /// Slots of a row: `ny` rounded up to a multiple of four (whole vector registers).
    sy: usize,
    /// The diagonal that multiplies `y = 2 u / dt + v` in the right-hand side,
    /// `(alpha + sigma_i) M + beta (K_w + lambda_m + 2 c_x)`, per node `i * sy + m`.
    ydiag: Vec<f64>,
    /// LDL^T of each mode's tridiagonal matrix (off-diagonal `-c`): the inverted pivots
    /// `inv_d[i * sy + m]` (zero on the padding).
    inv_d: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    rhs: Vec<f64>,
    /// One row of zeros (the missing neighbour of an end row).
    zeros: Vec<f64>,
    /// The vector extensions the step runs with.
    arch: pulp::Arch,
}

/// The number of `f64` in a vector register of the vector extensions `pulp` dispatches to.
struct Width;

impl pulp::WithSimd for Width {
    type Output = usize;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> usize {
        lanes::lanes::<S>()
    }
}

/// One step of the modal belt as a [`pulp::WithSimd`] operation, so that the whole step is
/// inlined into, and compiled for, the vector extensions the CPU has.
struct StepOp<'a> {
    belt: &'a mut ModalBelt,
    f_rows: &'a [f64],
    first_row: usize,
}

impl pulp::WithSimd for StepOp<'_> {
    type Output = Result<(), FdError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        self.belt.step_inner(simd, self.f_rows, self.first_row)
    }
}

impl ModalBelt {
    /// Builds and factors the modal systems for time step `dt` with the contact stiffness
    /// `kd_x` per x node (N/m^3, the same on every cell across). The belt starts at rest.
    pub fn new(grid: BeltGrid, phys: &BeltPhysics, dt: f64, kd_x: &[f64]) -> Result<Self, FdError> {
        super::belt::check_belt(&grid, phys, dt)?;
        super::belt::check_stiffness(kd_x, grid.nx)?;
        let (nx, ny) = (grid.nx, grid.ny);
        let sy = ny.next_multiple_of(4);
        let phi = cosine_modes(ny);
        let arch = pulp::Arch::new();
        let w = arch.dispatch(Width);
        // (pulp's x86-v3 registers hold at most four f64, so a row is whole registers)
        debug_assert_eq!(sy % w, 0);
        let mut phi_r = vec![0.0; ny * sy];
        for m in 0..ny {
            for j in 0..ny {
                phi_r[((m / w) * ny + j) * w + m % w] = phi[m * ny + j];
            }
        }
        let lambda = mode_eigenvalues(&grid, phys);
        let mass = phys.mass_per_area;
        let damp: Vec<f64> = (0..nx)
            .map(|i| (phys.alpha + phys.sponge.get(i).copied().unwrap_or(0.0)) * mass)
            .collect();
        let cx = phys.tension_x / (grid.dx * grid.dx);
        let kw = phys.sidewall_stiffness;
        let kscale = 1.0 + 2.0 * phys.beta / dt;
        let c = kscale * cx;
        let mut inv_d = vec![0.0; nx * sy];
        let mut ydiag = vec![0.0; nx * sy];
        for i in 0..nx {
            let base = mass * 4.0 / (dt * dt) + 2.0 * damp[i] / dt + kd_x[i];
            for m in 0..ny {
                let diag = kscale * (2.0 * cx + kw + lambda[m]) + base;
                let k = i * sy + m;
                let pivot = if i == 0 {
                    diag
                } else {
                    diag - c * c * inv_d[k - sy]
                };
                if !(pivot.is_finite() && pivot > 0.0) {
                    return Err(FdError::Solver(format!(
                        "modal belt matrix not positive definite at x node {i}, mode {m}"
                    )));
                }
                inv_d[k] = 1.0 / pivot;
                ydiag[k] = damp[i] + phys.beta * (kw + lambda[m] + 2.0 * cx);
            }
        }
        let n = nx * sy;
        Ok(Self {
            grid,
            phi,
            phi_r,
            lambda,
            damp,
            kd: kd_x.to_vec(),
            mass,
            cx,
            kw,
            beta: phys.beta,
            dt,
            c,
            bcx: phys.beta * cx,
            sy,
            ydiag,
            inv_d,
            u: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            rhs: vec![0.0; n],
            zeros: vec![0.0; sy],
            arch,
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
        let sy = self.sy;
        for i in 0..self.grid.nx {
            for m in 0..ny {
                let (k, ks) = (i * ny + m, i * sy + m);
                self.a[ks] = (fh[k]
                    - self.damp[i] * vh[k]
                    - self.beta * k0v[k]
                    - k0u[k]
                    - self.kd[i] * uh[k])
                    / self.mass;
                self.u[ks] = uh[k];
                self.v[ks] = vh[k];
            }
        }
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
        // compiled for the CPU's vector extensions where it has them (the same operations in
        // the same order: the results do not depend on it)
        let arch = self.arch;
        arch.dispatch(StepOp {
            belt: self,
            f_rows,
            first_row,
        })
    }

    #[inline(always)]
    fn step_inner<S: pulp::Simd>(
        &mut self,
        simd: S,
        f_rows: &[f64],
        first_row: usize,
    ) -> Result<(), FdError> {
        let dt = self.dt;
        let cs = (4.0 / (dt * dt), 4.0 / dt, 2.0 / dt);
        let mut rhs = std::mem::take(&mut self.rhs);
        self.right_hand_side(simd, &mut rhs, cs);
        self.add_loads(simd, &mut rhs, f_rows, first_row);
        // The forward recurrence up x, rhs_i += (c / d_{i-1}) rhs_{i-1}, register by register
        // (slices cut to the loop's length, so that no index is checked in it).
        let sr = self.sy / lanes::lanes::<S>();
        let n4 = self.grid.nx * sr;
        {
            let c = simd.splat_f64s(self.c);
            let r4 = &mut S::as_mut_simd_f64s(&mut rhs).0[..n4];
            let e4 = &S::as_simd_f64s(&self.inv_d).0[..n4.saturating_sub(sr)];
            for k in 0..e4.len() {
                let (p, m) = (r4[k], simd.mul_f64s(c, e4[k]));
                r4[k + sr] = simd.add_f64s(r4[k + sr], simd.mul_f64s(m, p));
            }
        }
        let finite = self.back_newmark(simd, &mut rhs, cs);
        self.rhs = rhs;
        lanes::finite_displacement(finite, &self.u, (self.sy, self.grid.ny))
    }

    /// The right-hand side of every row in modes ([`lanes::rhs_register`]), the rows between the
    /// belt's end rows in one pass over their registers, the end rows with zero beyond them.
    #[inline(always)]
    fn right_hand_side<S: pulp::Simd>(&self, s: S, rhs: &mut [f64], (c0, c1, c2): (f64, f64, f64)) {
        let nx = self.grid.nx;
        let sr = self.sy / lanes::lanes::<S>();
        let k = [self.mass * c0, self.mass * c1, self.mass, self.bcx, c2].map(|x| s.splat_f64s(x));
        let r4 = S::as_mut_simd_f64s(rhs).0;
        let (u4, v4, a4, d4) = (
            S::as_simd_f64s(&self.u).0,
            S::as_simd_f64s(&self.v).0,
            S::as_simd_f64s(&self.a).0,
            S::as_simd_f64s(&self.ydiag).0,
        );
        if nx > 2 {
            let (a, b) = (sr, (nx - 1) * sr);
            let own = u4[a..b].iter().zip(&v4[a..b]).zip(&a4[a..b]).zip(&d4[a..b]);
            let sides = u4[..b - sr]
                .iter()
                .zip(&v4[..b - sr])
                .zip(u4[a + sr..].iter().zip(&v4[a + sr..]));
            for (o, ((((&u, &v), &a), &d), ((&lu, &lv), (&ru, &rv)))) in
                r4[a..b].iter_mut().zip(own.zip(sides))
            {
                *o = rhs_register(s, k, [u, v, a, d], [lu, lv, ru, rv]);
            }
        }
        let zeros = &S::as_simd_f64s(&self.zeros).0[..sr];
        let ends: &[usize] = match nx {
            0 => &[],
            1 => &[0],
            _ => &[0, nx - 1],
        };
        for &i in ends {
            let row = |i: usize| i * sr..(i + 1) * sr;
            let (lu, lv) = if i == 0 {
                (zeros, zeros)
            } else {
                (&u4[row(i - 1)], &v4[row(i - 1)])
            };
            let (ru, rv) = if i + 1 == nx {
                (zeros, zeros)
            } else {
                (&u4[row(i + 1)], &v4[row(i + 1)])
            };
            for b in 0..sr {
                let q = i * sr + b;
                r4[q] = rhs_register(
                    s,
                    k,
                    [u4[q], v4[q], a4[q], d4[q]],
                    [lu[b], lv[b], ru[b], rv[b]],
                );
            }
        }
    }

    /// Adds the load rows `f_rows` from x row `first_row` on, taken into the modes, to `rhs`:
    /// `f_hat = sum_j f_j phi(j)`, the columns of the cosine vectors summed in the order
    /// of `j`, four modes at a time.
    #[inline(always)]
    fn add_loads<S: pulp::Simd>(&self, s: S, rhs: &mut [f64], f_rows: &[f64], first_row: usize) {
        let (ny, sy) = (self.grid.ny, self.sy);
        let sr = sy / lanes::lanes::<S>();
        let cols = S::as_simd_f64s(&self.phi_r).0;
        let r4 = S::as_mut_simd_f64s(rhs).0;
        for (r, f) in f_rows.chunks_exact(ny).enumerate() {
            let row = (first_row + r) * sr;
            for (o, col) in r4[row..row + sr].iter_mut().zip(cols.chunks_exact(ny)) {
                // one register of the modes, column by column, held in a register
                let mut fh = s.splat_f64s(0.0);
                for (&fj, &p) in f.iter().zip(col) {
                    fh = s.add_f64s(fh, s.mul_f64s(p, s.splat_f64s(fj)));
                }
                *o = s.add_f64s(*o, fh);
            }
        }
    }

    /// The back recurrence down x fused with Newmark's update of each row as it is solved
    /// ([`lanes::BackNewmark`]); false when a displacement is not finite.
    #[inline(always)]
    fn back_newmark<S: pulp::Simd>(&mut self, s: S, rhs: &mut [f64], cs: (f64, f64, f64)) -> bool {
        let sr = self.sy / lanes::lanes::<S>();
        let n4 = self.grid.nx * sr;
        if n4 == 0 {
            return true;
        }
        let (c0, c1, c2) = cs;
        let mut kernel = lanes::BackNewmark::<S> {
            c: s.splat_f64s(self.c),
            cs: [c0, c1, c2].map(|c| s.splat_f64s(c)),
            nan: s.splat_f64s(0.0),
        };
        let x4 = &mut S::as_mut_simd_f64s(rhs).0[..n4];
        let (u4, v4, a4) = (
            &mut S::as_mut_simd_f64s(&mut self.u).0[..n4],
            &mut S::as_mut_simd_f64s(&mut self.v).0[..n4],
            &mut S::as_mut_simd_f64s(&mut self.a).0[..n4],
        );
        let iv4 = &S::as_simd_f64s(&self.inv_d).0[..n4];
        let zeros = &S::as_simd_f64s(&self.zeros).0[..sr];
        // the last row (nothing beyond it), then each register from the one a row on
        for (b, &next) in zeros.iter().enumerate() {
            let k = n4 - sr + b;
            let [x, u, v, a] = kernel.apply(s, [next, iv4[k]], [x4[k], u4[k], v4[k], a4[k]]);
            (x4[k], u4[k], v4[k], a4[k]) = (x, u, v, a);
        }
        let m = n4 - sr;
        let (iv4, u4, v4, a4) = (&iv4[..m], &mut u4[..m], &mut v4[..m], &mut a4[..m]);
        for k in (0..m).rev() {
            let next = x4[k + sr];
            let [x, u, v, a] = kernel.apply(s, [next, iv4[k]], [x4[k], u4[k], v4[k], a4[k]]);
            (x4[k], u4[k], v4[k], a4[k]) = (x, u, v, a);
        }
        // NaN anywhere in `nan` makes the sum NaN
        s.reduce_sum_f64s(kernel.nan).is_finite()
    }

    /// Physical displacement of x rows `first_row ..` into `out` (`(i - first_row) * ny + j`).
    pub fn displacement_rows(&self, first_row: usize, out: &mut [f64]) {
        let (ny, sy) = (self.grid.ny, self.sy);
        for (r, row) in out.chunks_exact_mut(ny).enumerate() {
            let k = (first_row + r) * sy;
            self.modes_to_row(&self.u[k..k + ny], row);
        }
    }

    /// Sum of the physical displacement across x row `i`, $\sum_j w_{ij}$: only the uniform
    /// mode has a non-zero sum, so this is $\sqrt{n_y}\ \hat w_{i0}$ (no transform).
    pub fn row_sum(&self, i: usize) -> f64 {
        self.u[i * self.sy] * (self.grid.ny as f64).sqrt()
    }

    /// The whole physical displacement field, `i * ny + j`.
    pub fn displacement(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.grid.len()];
        self.displacement_rows(0, &mut out);
        out
    }
}
