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
//! $u + \Delta t\ v + (\Delta t^2/4)\ a$ (7 sweeps a step on the bench's case, against 7.7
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
//! ## The state kept
//!
//! Newmark's average-acceleration step solves $A u_{n+1} = f_{n+1} + M p_n + C y_n$ with
//! $p = c_0 u + c_1 v + a$, $y = c_2 u + v$ ($c_0 = 4/\Delta t^2$, $c_1 = 4/\Delta t$,
//! $c_2 = 2/\Delta t$) and the damping $C = (\alpha + \sigma_i) M + \beta K_0$. Its update,
//! $a_{n+1} = c_0 (u_{n+1} - u_n) - c_1 v_n - a_n$ and $v_{n+1} = c_2 (u_{n+1} - u_n) - v_n$,
//! gives with $c_1 c_2 = 2 c_0$
//!
//! $$ y_{n+1} = 2 c_2 u_{n+1} - y_n, \qquad p_{n+1} = 4 c_0 u_{n+1} - p_n - c_1 y_n, $$
//!
//! so the step needs neither the velocity nor the acceleration: the belt keeps $u$, $y$ and
//! $q = M p + D y$, $D$ the diagonal of $C$ (per mode on the exterior rows, per node on the
//! patch rows), updated as $q_{n+1} = (4 M c_0 + 2 c_2 D) u_{n+1} - q_n - M c_1 y_n$. A row's
//! right-hand side is then $q_i - \beta c_x (y_{i-1} + y_{i+1})$ (less $\beta c_y$ times the
//! neighbouring strips' $y$ on the patch rows, plus the load), and the predictor above is
//! $p/c_0 = (q - D y)/(M c_0)$. It is the $(u, v, a)$ form rearranged: the same numbers to
//! round-off (the tests compare with the sparse Cholesky of [`super::belt::Belt`], which
//! keeps $u, v, a$).
//!
//! ## In vector registers
//!
//! The step runs inside `pulp`'s runtime dispatch, compiled for AVX2 where the CPU has it,
//! and every pass runs over whole registers (`dynamics::lanes`): the exterior's rows are held
//! in `n_y` rounded up to a multiple of four slots (the padding zero), so its right-hand side
//! fused with the forward recurrence along x is one pass over the registers of its rows
//! from either belt end, and the back recurrence fused with the update of $q$, $y$ one pass
//! back, four modes at a time. The patch rows' state is held in the patch solve's layout,
//! colour by colour, each row of a colour padded to a multiple of four with at least one zero
//! slot, so that a strip's neighbours across are the other colour's block read at two shifts
//! (the padding standing in for a missing neighbour): the patch's right-hand side, the
//! predictor and the update are one pass over the blocks and each colour's two recurrences
//! along x in a sweep one pass each. The recurrences run over rows of a register count fixed
//! at compile time where it is one, two or four (`lanes::Rows`), so that the loop over a
//! row's registers is unrolled and no index is checked. A recurrence is a chain of dependent
//! operations from row to row, so it carries the row it has just solved to the next in
//! registers (`Rows::Carry`) rather than through the row's store and a load of it (which
//! would add the store's forwarding to the load to every link of the chain), and the two
//! exterior sides, independent of each other, run row for row side by side, two chains at
//! once. Rust does not fuse or reorder
//! floating-point operations, so the numbers are the same with or without the vector
//! extensions.

use pulp::Simd;

use super::belt::{BeltGrid, BeltPhysics};
use super::lanes::{self, Dyn, Fixed, Rows};
use super::modal::{cosine_modes, mode_eigenvalues};
use crate::error::FdError;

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
    /// The diagonal of `beta K_0` per strip on the patch rows.
    bk_phys: Vec<f64>,
    /// The diagonal `D` of the damping matrix (mass-proportional plus `beta K_0`'s diagonal)
    /// on the exterior rows, per mode and node (`sy` slots a row), for a new state.
    ydiag: Vec<f64>,
    /// The modal diagonal of `beta K_0`, `beta (K_w + lambda_m + 2 c_x)`, in a row of `sy`
    /// slots (zero past `ny`): with `damp` it gives the update coefficient of `q` on the
    /// exterior rows.
    bk_e: Vec<f64>,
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
    /// of `G_L`, `G_R` taken off the end rows; the same in the patch solve's `slots`
    /// layout (one on the padding slots).
    base_p: Vec<f64>,
    base_t: Vec<f64>,
    /// The off-diagonal parts of `G_L`, `G_R` (`ny * ny`, zero diagonal; empty without that
    /// exterior).
    g_left: Vec<f64>,
    g_right: Vec<f64>,
    /// Fixed and moving stiffness on the patch rows; the moving one in `slots` layout.
    kc_fixed_p: Vec<f64>,
    kc_p: Vec<f64>,
    kc_t: Vec<f64>,
    /// The physics (for the consistent acceleration of a new state).
    phys: BeltPhysics,
    /// The strips' tridiagonal LDL^T: inverted pivots and `c` times them (`slots` layout).
    inv_t: Vec<f64>,
    cinv_t: Vec<f64>,
    /// One padded red-black row (even then odd colour) of one on the real slots and zero on
    /// the padding.
    real: Vec<f64>,
    /// The patch rows' damping diagonal `D` and update coefficient `4 M c_0 + 2 c_2 D`
    /// (`slots` layout, zero on the padding).
    pd: Vec<f64>,
    palpha: Vec<f64>,
    /// Contraction bound per sweep.
    theta: f64,
    /// The exterior's state, per mode, in rows of `sy` slots (`ny` rounded up to a multiple
    /// of four, whole vector registers; the slots past `ny` zero): node `(i, m)` at
    /// `i * sy + m`. `u` the displacement (the right-hand side and the forward recurrence
    /// during a step), `q = M (c_0 u + c_1 v + a) + D y` and `y = c_2 u + v` (module docs).
    /// Their patch rows are scratch: the rows `p0` and `p1 - 1` hold the patch's end rows in
    /// modes while a step reads them.
    sy: usize,
    u: Vec<f64>,
    q: Vec<f64>,
    y: Vec<f64>,
    /// The patch rows' state in `slots` layout: the displacement `px` (the iterate of the
    /// patch solve), `pq` and `py`; `py` with one more row before and after each colour's
    /// block, the exterior's neighbours of the patch in physical coordinates (zero past a belt
    /// end).
    px: Vec<f64>,
    pq: Vec<f64>,
    py: Vec<f64>,
    /// The patch rows' displacement, `(i - p0) * ny + j`.
    up: Vec<f64>,
    /// Zeros, a row of registers (the missing neighbour of a belt end row).
    zeros: Vec<f64>,
    /// Slots of one colour's row in the patch solve: `ny / 2 + 1` (at least one zero
    /// padding slot) rounded up to a multiple of four. The patch solve's arrays (`slots`
    /// layout) hold colour by colour (the even strips' rows, then the odd strips'), each row
    /// of a colour in `lanes` slots: strip `j` of patch row `r` at
    /// `(j % 2) np lanes + r lanes + j / 2`.
    lanes: usize,
    /// Scratch: the patch solve's right-hand side and forward sweep (`slots` layout), and
    /// two rows (modal, physical).
    pg: Vec<f64>,
    w: Vec<f64>,
    rows: Vec<f64>,
    refactorizations: usize,
    sweeps: usize,
    /// The vector extensions the step runs with.
    arch: pulp::Arch,
}

/// Relative bound on the patch solve's remaining error (max norm) at which the sweeps stop.
pub const TOLERANCE: f64 = 1e-15;

/// The largest contraction bound per sweep with which [`super::BeltSolver::Auto`] takes the
/// split path (at most about 25 sweeps a step to [`TOLERANCE`]).
pub const AUTO_MAX_CONTRACTION: f64 = 0.25;

/// Most sweeps of a patch solve before it is reported as not converging.
const MAX_SWEEPS: usize = 200;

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

/// Physical row `src` into one patch row's slots: the even strips into `even`, the odd ones
/// into `odd`.
#[inline(always)]
fn row_to_slots(src: &[f64], even: &mut [f64], odd: &mut [f64]) {
    let pairs = src.chunks_exact(2);
    if let &[last] = pairs.remainder() {
        even[src.len() / 2] = last;
    }
    for ((e, o), p) in even.iter_mut().zip(odd.iter_mut()).zip(pairs) {
        (*e, *o) = (p[0], p[1]);
    }
}

/// One patch row's slots (`even`, `odd`) into the physical row `dst`.
#[inline(always)]
fn row_from_slots(even: &[f64], odd: &[f64], dst: &mut [f64]) {
    let n = dst.len();
    let mut pairs = dst.chunks_exact_mut(2);
    for ((&e, &o), p) in even.iter().zip(odd).zip(&mut pairs) {
        (p[0], p[1]) = (e, o);
    }
    if let [last] = pairs.into_remainder() {
        *last = even[n / 2];
    }
}

/// Rows of `ny` physical values into a `slots` layout array of the two colours' blocks
/// (rows of `lanes` slots); the padding slots are left alone.
fn to_slots(src: &[f64], dst: &mut [f64], ny: usize, lanes: usize) {
    let (even, odd) = dst.split_at_mut(dst.len() / 2);
    let rows = src.chunks_exact(ny);
    for ((s, e), o) in rows
        .zip(even.chunks_exact_mut(lanes))
        .zip(odd.chunks_exact_mut(lanes))
    {
        row_to_slots(s, e, o);
    }
}

/// [`to_slots`] backwards.
fn from_slots(src: &[f64], dst: &mut [f64], ny: usize, lanes: usize) {
    let (even, odd) = src.split_at(src.len() / 2);
    let rows = dst.chunks_exact_mut(ny);
    for ((d, e), o) in rows
        .zip(even.chunks_exact(lanes))
        .zip(odd.chunks_exact(lanes))
    {
        row_from_slots(e, o, d);
    }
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

/// One exterior row of the forward recurrence [`forward_rows`]: `r` from the row's `q`, the
/// previous row's `r` and inverted pivot (`pr`, `pi`) and the `y` of the rows on either side.
#[inline(always)]
fn forward_row<S: Simd>(
    s: S,
    [bcx, c]: [S::f64s; 2],
    (r, q): (&mut [S::f64s], &[S::f64s]),
    (pr, pi): (&[S::f64s], &[S::f64s]),
    (yl, yr): (&[S::f64s], &[S::f64s]),
) {
    let ins = pr.iter().zip(pi).zip(yl.iter().zip(yr));
    for ((o, &q), ((&pr, &pi), (&yl, &yr))) in r.iter_mut().zip(q).zip(ins) {
        let along = s.mul_f64s(bcx, s.add_f64s(yl, yr));
        let swept = s.mul_f64s(s.mul_f64s(c, pi), pr);
        *o = s.add_f64s(s.sub_f64s(q, along), swept);
    }
}

/// A row of one exterior side in [`forward_rows`]: its `r` (written), `q` and inverted
/// pivots, and the `y` of the row and of the next one towards the patch.
type ForwardRow<'a, R> = (&'a mut R, (&'a R, &'a R), (&'a R, &'a R));

/// One exterior side's recurrence in [`forward_rows`] as it goes: the previous row's `r`
/// (carried), inverted pivots and `y`.
type ForwardState<'a, S, W> = (
    <W as Rows<<S as Simd>::f64s>>::Carry<'a>,
    &'a <W as Rows<<S as Simd>::f64s>>::Row,
    &'a <W as Rows<<S as Simd>::f64s>>::Row,
);

/// Advances one side of [`forward_rows`] by the row `row`.
#[inline(always)]
fn forward_step<'a, S: Simd, W: Rows<S::f64s>>(
    s: S,
    (k, w): ([S::f64s; 2], W),
    state: &mut ForwardState<'a, S, W>,
    (r, (q, inv), (y, next_y)): ForwardRow<'a, W::Row>,
) {
    let (pr, pi, py) = *state;
    let ins = (pr.as_ref(), pi.as_ref());
    forward_row(
        s,
        k,
        (r.as_mut(), q.as_ref()),
        ins,
        (py.as_ref(), next_y.as_ref()),
    );
    let r: &'a W::Row = r;
    *state = (w.carry(r), inv, y);
}

/// The exterior's right-hand side fused with the forward recurrence of its elimination, one
/// exterior row after the other from either belt end towards the patch, the two ends' rows
/// side by side (two independent chains):
/// `r_i = q_i - beta c_x (y_{i-1} + y_{i+1}) + (c / d_{i-1}) r_{i-1}`. `left`, `right` the
/// two sides' rows in that order ([`ForwardRow`], the last one's next `y` the patch's end
/// row in modes); the row before the first reads as zero.
#[inline(always)]
fn forward_rows<'a, S: Simd, W: Rows<S::f64s>>(
    s: S,
    (k, w): ([S::f64s; 2], W),
    zeros: &'a W::Row,
    mut left: impl ExactSizeIterator<Item = ForwardRow<'a, W::Row>>,
    mut right: impl ExactSizeIterator<Item = ForwardRow<'a, W::Row>>,
) {
    let start: ForwardState<'a, S, W> = (w.carry(zeros), zeros, zeros);
    let (mut a, mut b) = (start, start);
    let both = left.len().min(right.len());
    for (l, r) in left.by_ref().take(both).zip(right.by_ref().take(both)) {
        forward_step(s, (k, w), &mut a, l);
        forward_step(s, (k, w), &mut b, r);
    }
    for l in left {
        forward_step(s, (k, w), &mut a, l);
    }
    for r in right {
        forward_step(s, (k, w), &mut b, r);
    }
}

/// A row of one exterior side in [`back_rows`]: its `x` (the right-hand side `r` in, the
/// displacement out), `q`, `y`, its mass-proportional damping and its inverted pivots.
type BackRow<'a, R> = ((&'a mut R, &'a mut R, &'a mut R), (&'a f64, &'a R));

/// Advances one side of [`back_rows`] by the row `row` from the carried displacement of the
/// row before it, `next`.
#[inline(always)]
fn back_step<'a, S: Simd, W: Rows<S::f64s>>(
    s: S,
    (k, bk, w): (BackConstants<S>, &W::Row, W),
    (next, nan): (&mut W::Carry<'a>, &mut S::f64s),
    ((xr, qr, yr), (&damp, inv)): BackRow<'a, W::Row>,
) {
    let BackConstants {
        c,
        mc1,
        c2x2,
        alpha_mass,
        c2x2_damp,
    } = k;
    let damp = s.splat_f64s(damp);
    let ins = next.as_ref().iter().zip(bk.as_ref()).zip(inv.as_ref());
    let own = xr.as_mut().iter_mut().zip(qr.as_mut()).zip(yr.as_mut());
    // the row's own sum first, so that the sum carried from row to row waits on one addition
    // a row
    let mut row_nan = s.splat_f64s(0.0);
    for (((x, q), y), ((&xn, &bk), &iv)) in own.zip(ins) {
        // the update's coefficient 4 M c_0 + 2 c_2 D of this row and mode, D = damp + bk
        let al = s.add_f64s(alpha_mass, s.mul_f64s(c2x2_damp, s.add_f64s(damp, bk)));
        let xv = s.mul_f64s(s.add_f64s(*x, s.mul_f64s(c, xn)), iv);
        *q = s.sub_f64s(s.sub_f64s(s.mul_f64s(al, xv), *q), s.mul_f64s(mc1, *y));
        *y = s.sub_f64s(s.mul_f64s(c2x2, xv), *y);
        row_nan = s.add_f64s(row_nan, s.sub_f64s(xv, xv));
        *x = xv;
    }
    *nan = s.add_f64s(*nan, row_nan);
    let xr: &'a W::Row = xr;
    *next = w.carry(xr);
}

/// The constants of [`back_rows`], each in every lane: the coupling `c` along x, `M c_1`,
/// `2 c_2`, and the update coefficient's parts `4 M c_0` and `2 c_2`.
#[derive(Clone, Copy)]
struct BackConstants<S: Simd> {
    c: S::f64s,
    mc1: S::f64s,
    c2x2: S::f64s,
    alpha_mass: S::f64s,
    c2x2_damp: S::f64s,
}

/// The exterior's back recurrence from the patch outwards, `x_i = (r_i + c x_{i+1}) / d_i`,
/// and each row's update `q = alpha x - q - M c_1 y`, `y = 2 c_2 x - y` as soon as it is
/// solved, the two sides' rows side by side: `left`, `right` their rows from the patch
/// outwards ([`BackRow`]), `ends` the patch's end rows in modes beside them. The update's
/// coefficient `alpha = 4 M c_0 + 2 c_2 (damp_i + bk_m)` is formed from the row's damping and
/// the row `bk` of `beta K_0`'s modal diagonal rather than read from an array as long as the
/// exterior. `x - x` summed into `nan` (NaN from then on when a displacement is not finite).
#[inline(always)]
fn back_rows<'a, S: Simd, W: Rows<S::f64s>>(
    s: S,
    (k, bk, w): (BackConstants<S>, &W::Row, W),
    ends: (&'a W::Row, &'a W::Row),
    mut left: impl ExactSizeIterator<Item = BackRow<'a, W::Row>>,
    mut right: impl ExactSizeIterator<Item = BackRow<'a, W::Row>>,
    nan: &mut S::f64s,
) {
    let (mut a, mut b) = (w.carry(ends.0), w.carry(ends.1));
    let (mut na, mut nb) = (*nan, *nan);
    let both = left.len().min(right.len());
    for (l, r) in left.by_ref().take(both).zip(right.by_ref().take(both)) {
        back_step(s, (k, bk, w), (&mut a, &mut na), l);
        back_step(s, (k, bk, w), (&mut b, &mut nb), r);
    }
    for l in left {
        back_step(s, (k, bk, w), (&mut a, &mut na), l);
    }
    for r in right {
        back_step(s, (k, bk, w), (&mut b, &mut nb), r);
    }
    *nan = s.add_f64s(na, nb);
}

/// An interface of the patch with an exterior: the patch's end row there (belt row `own`,
/// patch row `r`) and the exterior row `ext` beside it.
#[derive(Clone, Copy)]
struct Interface {
    own: usize,
    ext: usize,
    r: usize,
}

/// `v`'s first `left` values, the `patch` after them and the rest up to `end`: the left
/// exterior, the patch rows and the right exterior.
fn exterior_sides<T>(
    v: &mut [T],
    (left, patch, end): (usize, usize, usize),
) -> (&mut [T], &mut [T], &mut [T]) {
    let (l, rest) = v[..end].split_at_mut(left);
    let (p, r) = rest.split_at_mut(patch);
    (l, p, r)
}

/// The forward elimination of one colour's strips in a patch sweep,
/// `w_r = g_r + c_y kappa (l_r + q_r) + (c / t_{r-1}) w_{r-1}` (`l`, `q` the neighbours across,
/// `ci` the previous rows' `c / t`), from the row after `prev` (carried).
#[inline(always)]
fn sweep_forward<'a, S: Simd, W: Rows<S::f64s>>(
    (s, w): (S, W),
    cyk: S::f64s,
    mut prev: W::Carry<'a>,
    rows: impl Iterator<Item = &'a mut W::Row>,
    ((g, l), (q, ci)): (
        (
            impl Iterator<Item = &'a W::Row>,
            impl Iterator<Item = &'a W::Row>,
        ),
        (
            impl Iterator<Item = &'a W::Row>,
            impl Iterator<Item = &'a W::Row>,
        ),
    ),
) {
    for (o, ((g, l), (q, ci))) in rows.zip(g.zip(l).zip(q.zip(ci))) {
        let ins = g.as_ref().iter().zip(l.as_ref());
        let ins = ins.zip(q.as_ref().iter().zip(ci.as_ref()));
        let own = o.as_mut().iter_mut().zip(prev.as_ref());
        for ((o, &p), ((&g, &l), (&q, &ci))) in own.zip(ins) {
            let x = s.add_f64s(g, s.mul_f64s(cyk, s.add_f64s(l, q)));
            *o = s.add_f64s(x, s.mul_f64s(ci, p));
        }
        let o: &'a W::Row = o;
        prev = w.carry(o);
    }
}

/// The back substitution of one colour's strips in a patch sweep,
/// `x_r = w_r / t_r + (c / t_r) x_{r+1}` from the last row (`next` the row after it, zero),
/// and the largest change and value into `change`, `size`.
#[inline(always)]
fn sweep_back<'a, S: Simd, W: Rows<S::f64s>>(
    (s, w): (S, W),
    next: &'a W::Row,
    x: impl Iterator<Item = &'a mut W::Row>,
    (inv, wr, ci): (
        impl Iterator<Item = &'a W::Row>,
        impl Iterator<Item = &'a W::Row>,
        impl Iterator<Item = &'a W::Row>,
    ),
    (change, size): (&mut S::f64s, &mut S::f64s),
) {
    let mut next = w.carry(next);
    for (xr, (inv, (wv, ci))) in x.zip(inv.zip(wr.zip(ci))) {
        let ins = inv.as_ref().iter().zip(wv.as_ref().iter().zip(ci.as_ref()));
        let own = xr.as_mut().iter_mut().zip(next.as_ref());
        for ((x, &xn), (&iv, (&wv, &ci))) in own.zip(ins) {
            let v = s.add_f64s(s.mul_f64s(iv, wv), s.mul_f64s(ci, xn));
            *change = s.max_f64s(s.abs_f64s(s.sub_f64s(v, *x)), *change);
            *size = s.max_f64s(s.abs_f64s(v), *size);
            *x = v;
        }
        let xr: &'a W::Row = xr;
        next = w.carry(xr);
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

/// `c_0 = 4/dt^2`, `c_1 = 4/dt`, `c_2 = 2/dt` of Newmark's average-acceleration scheme.
fn newmark_coefficients(dt: f64) -> (f64, f64, f64) {
    (4.0 / (dt * dt), 4.0 / dt, 2.0 / dt)
}

/// The patch rows' diagonal without the moving stiffness, `(i - p0) * ny + j`: `node(i, j)`
/// less the corners' diagonals on the end rows (an absent corner is empty).
fn patch_diagonal(
    (p0, p1, ny): (usize, usize, usize),
    (g_left, g_right): (&[f64], &[f64]),
    node: impl Fn(usize, usize) -> f64,
) -> Vec<f64> {
    let mut base = vec![0.0; (p1 - p0) * ny];
    for i in p0..p1 {
        for j in 0..ny {
            let k = (i - p0) * ny + j;
            base[k] = node(i, j);
            if i == p0 && !g_left.is_empty() {
                base[k] -= g_left[j * ny + j];
            }
            if i + 1 == p1 && !g_right.is_empty() {
                base[k] -= g_right[j * ny + j];
            }
        }
    }
    base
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
        let node = |i: usize, j: usize| {
            kscale * (2.0 * cx + cy * nbrs(j) + kw) + row_mass(i) + kc_fixed[i * ny + j]
        };
        let base_p = patch_diagonal((p0, p1, ny), (&g_left, &g_right), node);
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
        let (c0, _, c2) = newmark_coefficients(dt);
        let alpha_of = |d: f64| 4.0 * mass * c0 + 2.0 * c2 * d;
        let bk_modal: Vec<f64> = lambda
            .iter()
            .map(|l| phys.beta * (kw + l + 2.0 * cx))
            .collect();
        let bk_phys: Vec<f64> = (0..ny)
            .map(|j| phys.beta * (kw + 2.0 * cx + cy * nbrs(j)))
            .collect();
        let inv_e = strided(&inv_e, ny, sy);
        let ydiag = strided(
            &(0..nx * ny)
                .map(|k| damp[k / ny] + bk_modal[k % ny])
                .collect::<Vec<f64>>(),
            ny,
            sy,
        );
        let bk_e = strided(&bk_modal, ny, sy);
        // the patch's damping diagonal and update coefficient, and its base diagonal, in
        // the solve's layout
        let d_patch: Vec<f64> = (0..np * ny)
            .map(|k| damp[p0 + k / ny] + bk_phys[k % ny])
            .collect();
        let a_patch: Vec<f64> = d_patch.iter().map(|&d| alpha_of(d)).collect();
        let slots_of = |v: &[f64], pad: f64| {
            let mut out = vec![pad; np * width];
            to_slots(v, &mut out, ny, lanes);
            out
        };
        let mut belt = Self {
            grid,
            p0,
            p1,
            phi,
            mass,
            beta: phys.beta,
            dt,
            bk_phys,
            ydiag,
            bk_e,
            damp,
            bcx: phys.beta * cx,
            bcy: phys.beta * cy,
            c,
            cyk: kscale * cy,
            inv_e,
            base_t: slots_of(&base_p, 1.0),
            base_p,
            g_left,
            g_right,
            kc_fixed_p: kc_fixed[p0 * ny..p1 * ny].to_vec(),
            kc_p: vec![0.0; np * ny],
            kc_t: vec![0.0; np * width],
            phys: phys.clone(),
            inv_t: vec![0.0; np * width],
            cinv_t: vec![0.0; np * width],
            real: (0..width)
                .map(|q| if perm.contains(&q) { 1.0 } else { 0.0 })
                .collect(),
            pd: slots_of(&d_patch, 0.0),
            palpha: slots_of(&a_patch, 0.0),
            theta,
            sy,
            u: vec![0.0; n],
            q: vec![0.0; n],
            y: vec![0.0; n],
            px: vec![0.0; np * width],
            pq: vec![0.0; np * width],
            py: vec![0.0; (np + 2) * width],
            up: vec![0.0; np * ny],
            zeros: vec![0.0; sy.max(width)],
            lanes,
            pg: vec![0.0; np * width],
            w: vec![0.0; np * width],
            rows: vec![0.0; 2 * sy],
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
    /// at a time, row after row of each colour (the padding slots with the pivot one, their
    /// inverse then zeroed by `real`); the scalar pass below names the strip when a pivot
    /// is not positive.
    #[inline(always)]
    fn factor_strips<S: pulp::Simd>(&mut self, s: S) -> Result<(), FdError> {
        let np = self.p1 - self.p0;
        let nb = self.lanes / lanes::lanes::<S>();
        let m = np * nb;
        let (c, c2) = (s.splat_f64s(self.c), s.splat_f64s(self.c * self.c));
        let (zero, one, inf) = (
            s.splat_f64s(0.0),
            s.splat_f64s(1.0),
            s.splat_f64s(f64::INFINITY),
        );
        let (base4, kc4) = (
            S::as_simd_f64s(&self.base_t).0,
            S::as_simd_f64s(&self.kc_t).0,
        );
        let real4 = S::as_simd_f64s(&self.real).0;
        let zeros = &S::as_simd_f64s(&self.zeros).0[..nb];
        let inv4 = S::as_mut_simd_f64s(&mut self.inv_t).0;
        let cinv4 = S::as_mut_simd_f64s(&mut self.cinv_t).0;
        let mut bad = zero;
        for col in 0..2 {
            let blk = col * m..(col + 1) * m;
            let real = &real4[col * nb..(col + 1) * nb];
            let rows = inv4[blk.clone()]
                .chunks_exact_mut(nb)
                .zip(cinv4[blk.clone()].chunks_exact_mut(nb))
                .zip(
                    base4[blk.clone()]
                        .chunks_exact(nb)
                        .zip(kc4[blk].chunks_exact(nb)),
                );
            let mut prev: &[S::f64s] = zeros;
            for ((inv, cinv), (base, kc)) in rows {
                let ins = base.iter().zip(kc).zip(prev.iter().zip(real));
                for ((i, ci), ((&b, &k), (&pv, &re))) in inv.iter_mut().zip(cinv).zip(ins) {
                    let p = s.sub_f64s(s.add_f64s(b, k), s.mul_f64s(c2, pv));
                    let ok = s.and_m64s(s.greater_than_f64s(p, zero), s.less_than_f64s(p, inf));
                    bad = s.add_f64s(bad, s.select_f64s(ok, zero, inf));
                    *i = s.mul_f64s(s.div_f64s(one, p), re);
                    *ci = s.mul_f64s(c, *i);
                }
                prev = inv;
            }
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
        let (ny, lanes, np) = (self.grid.ny, self.lanes, self.p1 - self.p0);
        let c2 = self.c * self.c;
        for r in 0..np {
            let k = r * ny;
            for j in 0..ny {
                let q = (j % 2) * np * lanes + r * lanes + j / 2;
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
            to_slots(&self.kc_p, &mut self.kc_t, self.grid.ny, self.lanes);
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
        let (nx, ny, p0, p1) = (self.grid.nx, self.grid.ny, self.p0, self.p1);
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
        let (c0, c1, c2) = newmark_coefficients(self.dt);
        let mass = self.mass;
        let state = |u: f64, v: f64, a: f64, d: f64| {
            let y = c2 * u + v;
            (mass * (c0 * u + c1 * v + a) + d * y, y)
        };
        let sy = self.sy;
        let (mut uh, mut vh, mut ah) = (vec![0.0; ny], vec![0.0; ny], vec![0.0; ny]);
        let (mut qp, mut yp) = (vec![0.0; (p1 - p0) * ny], vec![0.0; (p1 - p0) * ny]);
        for i in 0..nx {
            let r = i * ny..(i + 1) * ny;
            let rs = i * sy..i * sy + ny;
            self.u[rs.clone()].fill(0.0);
            if self.is_exterior(i) {
                to_modes(&self.phi, &u[r.clone()], &mut uh);
                to_modes(&self.phi, &v[r.clone()], &mut vh);
                to_modes(&self.phi, &acc[r], &mut ah);
                for (m, k) in rs.enumerate() {
                    (self.q[k], self.y[k]) = state(uh[m], vh[m], ah[m], self.ydiag[k]);
                    self.u[k] = uh[m];
                }
            } else {
                for j in 0..ny {
                    let (k, kp) = (i * ny + j, (i - p0) * ny + j);
                    let d = self.damp[i] + self.bk_phys[j];
                    (qp[kp], yp[kp]) = state(u[k], v[k], acc[k], d);
                }
            }
        }
        let (lanes, width) = (self.lanes, 2 * self.lanes);
        self.up.copy_from_slice(&u[p0 * ny..p1 * ny]);
        to_slots(&self.up, &mut self.px, ny, lanes);
        to_slots(&qp, &mut self.pq, ny, lanes);
        // py's rows after its first (the halo row before the patch)
        let h = (p1 - p0 + 2) * lanes;
        let (even, odd) = self.py.split_at_mut(h);
        let rows = yp.chunks_exact(ny);
        let halves = even[lanes..].chunks_exact_mut(lanes);
        for ((s, e), o) in rows.zip(halves).zip(odd[lanes..].chunks_exact_mut(lanes)) {
            row_to_slots(s, e, o);
        }
        debug_assert_eq!(self.py.len(), (p1 - p0 + 2) * width);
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
        if f_p.len() != (self.p1 - self.p0) * self.grid.ny {
            return Err(FdError::InvalidParameter {
                name: "load",
                value: f_p.len() as f64,
                reason: "length does not match the patch rows",
            });
        }
        self.update_kc(simd, kc)?;
        self.interfaces_in();
        self.exterior_forward(simd);
        self.patch_rhs(simd, f_p);
        self.swept_loads();
        self.predict(simd);
        self.sweeps += self.solve_patch(simd)?;
        let mut finite = self.patch_update(simd);
        from_slots(&self.px, &mut self.up, self.grid.ny, self.lanes);
        self.interfaces_out();
        finite &= self.exterior_back(simd);
        self.check_finite(finite)
    }

    /// `Ok` when the step left every displacement finite, else the first that is not (the
    /// patch rows' first, by node; then the exterior's, by mode).
    fn check_finite(&self, finite: bool) -> Result<(), FdError> {
        if finite {
            return Ok(());
        }
        if let Some(k) = self.up.iter().position(|v| !v.is_finite()) {
            return Err(FdError::NonFinite {
                what: "belt displacement",
                index: self.p0 * self.grid.ny + k,
            });
        }
        lanes::finite_displacement(false, &self.u, (self.sy, self.grid.ny))
    }

    /// The patch's interfaces with an exterior: on the left unless the patch starts at the
    /// belt's first row, on the right unless it ends at the last.
    fn interfaces(&self) -> [Option<Interface>; 2] {
        let (nx, p0, p1) = (self.grid.nx, self.p0, self.p1);
        [
            (p0 > 0).then(|| Interface {
                own: p0,
                ext: p0 - 1,
                r: 0,
            }),
            (p1 < nx).then(|| Interface {
                own: p1 - 1,
                ext: p1,
                r: p1 - p0 - 1,
            }),
        ]
    }

    /// The rows on either side of the patch's interfaces in the other side's coordinates,
    /// for the right-hand sides: the patch's end rows' `y` in modes (into the rows `p0`,
    /// `p1 - 1` of the exterior's `y`), the exterior's neighbours of the patch in physical
    /// coordinates (into `py`'s rows before and after the patch).
    fn interfaces_in(&mut self) {
        let (ny, sy, lanes) = (self.grid.ny, self.sy, self.lanes);
        let h = (self.p1 - self.p0 + 2) * lanes;
        let sides = self.interfaces();
        let phys = &mut self.rows[..ny];
        for Interface { own, ext, r } in sides.into_iter().flatten() {
            // `py`'s rows count from the one before the patch: the patch row's is `r + 1`,
            // the exterior neighbour's the one before it or after it
            let own_py = r + 1;
            let ext_py = if ext < own { r } else { r + 2 };
            let (ko, ke) = (own_py * lanes, ext_py * lanes);
            row_from_slots(
                &self.py[ko..ko + lanes],
                &self.py[h + ko..h + ko + lanes],
                phys,
            );
            to_modes(&self.phi, phys, &mut self.y[own * sy..own * sy + ny]);
            to_phys(&self.phi, &self.y[ext * sy..ext * sy + ny], phys);
            let (even, odd) = self.py.split_at_mut(h);
            row_to_slots(phys, &mut even[ke..ke + lanes], &mut odd[ke..ke + lanes]);
        }
    }

    /// The patch's end rows' new displacement in modes, into the rows `p0`, `p1 - 1` of the
    /// exterior's `u` (where the back recurrences start).
    fn interfaces_out(&mut self) {
        let (ny, sy, lanes) = (self.grid.ny, self.sy, self.lanes);
        let np = self.p1 - self.p0;
        let sides = self.interfaces();
        let phys = &mut self.rows[..ny];
        for Interface { own, r, .. } in sides.into_iter().flatten() {
            let k = r * lanes;
            let odd = np * lanes + k;
            row_from_slots(&self.px[k..k + lanes], &self.px[odd..odd + lanes], phys);
            to_modes(&self.phi, phys, &mut self.u[own * sy..own * sy + ny]);
        }
    }

    /// The exterior rows' right-hand side fused with the forward recurrences of their
    /// elimination from either belt end towards the patch ([`forward_rows`]), into `u`.
    #[inline(always)]
    fn exterior_forward<S: pulp::Simd>(&mut self, s: S) {
        match self.sy / lanes::lanes::<S>() {
            4 => self.exterior_forward_in(s, Fixed::<4>),
            2 => self.exterior_forward_in(s, Fixed::<2>),
            1 => self.exterior_forward_in(s, Fixed::<1>),
            n => self.exterior_forward_in(s, Dyn(n)),
        }
    }

    /// [`Self::exterior_forward`] over rows cut by `rows`.
    #[inline(always)]
    fn exterior_forward_in<S: pulp::Simd, R: Rows<S::f64s>>(&mut self, s: S, rows: R) {
        let (nx, p0, p1) = (self.grid.nx, self.p0, self.p1);
        let sr = self.sy / lanes::lanes::<S>();
        let k = [s.splat_f64s(self.bcx), s.splat_f64s(self.c)];
        let Some(zeros) = rows.rows(S::as_simd_f64s(&self.zeros).0).next() else {
            return;
        };
        let u4 = S::as_mut_simd_f64s(&mut self.u).0;
        let (q4, y4, e4) = (
            S::as_simd_f64s(&self.q).0,
            S::as_simd_f64s(&self.y).0,
            S::as_simd_f64s(&self.inv_e).0,
        );
        let (left_r, _, right_r) = exterior_sides(u4, (p0 * sr, (p1 - p0) * sr, nx * sr));
        // from the left end: rows 0 .. p0, their `y` and the next row's up to the patch's first
        let (own, y) = (..p0 * sr, &y4[..(p0 + 1) * sr]);
        let ins = rows.rows(&q4[own]).zip(rows.rows(&e4[own]));
        let ys = rows.rows(y).zip(rows.rows(y).skip(1));
        let left = rows.rows_mut(left_r).zip(ins).zip(ys);
        // from the right end: rows nx - 1 down to p1, and the patch's last row's `y`
        let (own, y) = (p1 * sr..nx * sr, &y4[(p1 - 1) * sr..nx * sr]);
        let ins = rows.rows(&q4[own.clone()]).zip(rows.rows(&e4[own])).rev();
        let ys = rows.rows(y).skip(1).rev().zip(rows.rows(y).rev().skip(1));
        let right = rows.rows_mut(right_r).rev().zip(ins).zip(ys);
        let flat = |((r, qi), yn)| (r, qi, yn);
        forward_rows(s, (k, rows), zeros, left.map(flat), right.map(flat));
    }

    /// The patch rows' right-hand side in the solve's layout, into `pg`: the load, `q` and
    /// the couplings of `y` along x (`py`'s rows before and after) and across (the other
    /// colour's block at two shifts, as in [`Self::solve_patch`]).
    #[inline(always)]
    fn patch_rhs<S: pulp::Simd>(&mut self, s: S, f_p: &[f64]) {
        let (np, lanes) = (self.p1 - self.p0, self.lanes);
        to_slots(f_p, &mut self.pg, self.grid.ny, lanes);
        let nb = lanes / lanes::lanes::<S>();
        let m = np * nb;
        let (bcx, bcy) = (s.splat_f64s(self.bcx), s.splat_f64s(self.bcy));
        let h = (np + 2) * lanes;
        for col in 0..2 {
            let g4 = &mut S::as_mut_simd_f64s(&mut self.pg).0[col * m..(col + 1) * m];
            let q4 = &S::as_simd_f64s(&self.pq).0[col * m..(col + 1) * m];
            let own = S::as_simd_f64s(&self.py[col * h..]).0;
            let along = own[..m].iter().zip(&own[2 * nb..2 * nb + m]);
            // the other colour's first patch row, less one slot for the even strips
            let off = (1 - col) * h + lanes - (1 - col);
            let l4 = &S::as_simd_f64s(&self.py[off..]).0[..m];
            let r4 = &S::as_simd_f64s(&self.py[off + 1..]).0[..m];
            for ((g, &q), ((&yp, &yn), (&l, &r))) in
                g4.iter_mut().zip(q4).zip(along.zip(l4.iter().zip(r4)))
            {
                let x = s.sub_f64s(s.add_f64s(*g, q), s.mul_f64s(bcx, s.add_f64s(yp, yn)));
                *g = s.sub_f64s(x, s.mul_f64s(bcy, s.add_f64s(l, r)));
            }
        }
    }

    /// The exteriors' swept loads onto the patch's end rows, added to `pg`:
    /// `c Phi^T (r_i / d_i)` of the exterior row `i` beside the patch.
    fn swept_loads(&mut self) {
        let (ny, sy, lanes) = (self.grid.ny, self.sy, self.lanes);
        let np = self.p1 - self.p0;
        let sides = self.interfaces();
        let (modal, phys) = self.rows.split_at_mut(sy);
        let phys = &mut phys[..ny];
        for Interface { ext, r, .. } in sides.into_iter().flatten() {
            let k = ext * sy;
            for m in 0..ny {
                modal[m] = self.c * self.u[k + m] * self.inv_e[k + m];
            }
            to_phys(&self.phi, &modal[..ny], phys);
            let (even, odd) = self.pg.split_at_mut(np * lanes);
            let (even, odd) = (&mut even[r * lanes..], &mut odd[r * lanes..]);
            for (j, &v) in phys.iter().enumerate() {
                let slot = if j % 2 == 0 {
                    &mut even[j / 2]
                } else {
                    &mut odd[j / 2]
                };
                *slot += v;
            }
        }
    }

    /// The start of the patch solve, Newmark's predictor of the new displacement
    /// `u + dt v + (dt^2/4) a = (q - D y) / (M c_0)`, into `px`.
    #[inline(always)]
    fn predict<S: pulp::Simd>(&mut self, s: S) {
        let (np, lanes) = (self.p1 - self.p0, self.lanes);
        let nb = lanes / lanes::lanes::<S>();
        let m = np * nb;
        let (c0, _, _) = newmark_coefficients(self.dt);
        let inv = s.splat_f64s(1.0 / (self.mass * c0));
        let h = (np + 2) * nb;
        let (q4, d4) = (S::as_simd_f64s(&self.pq).0, S::as_simd_f64s(&self.pd).0);
        let y4 = S::as_simd_f64s(&self.py).0;
        let x4 = S::as_mut_simd_f64s(&mut self.px).0;
        for col in 0..2 {
            let blk = col * m..(col + 1) * m;
            let y = &y4[col * h + nb..col * h + nb + m];
            let ins = q4[blk.clone()].iter().zip(&d4[blk.clone()]).zip(y);
            for (x, ((&q, &d), &y)) in x4[blk].iter_mut().zip(ins) {
                *x = s.mul_f64s(s.sub_f64s(q, s.mul_f64s(d, y)), inv);
            }
        }
    }

    /// Newmark's update of the patch rows' `q` and `y` to the solved displacement `px`;
    /// false when a displacement is not finite.
    #[inline(always)]
    fn patch_update<S: pulp::Simd>(&mut self, s: S) -> bool {
        let (np, lanes) = (self.p1 - self.p0, self.lanes);
        let nb = lanes / lanes::lanes::<S>();
        let m = np * nb;
        let (_, c1, c2) = newmark_coefficients(self.dt);
        let (mc1, c2x2) = (s.splat_f64s(self.mass * c1), s.splat_f64s(2.0 * c2));
        let h = (np + 2) * nb;
        let (x4, a4) = (S::as_simd_f64s(&self.px).0, S::as_simd_f64s(&self.palpha).0);
        let q4 = S::as_mut_simd_f64s(&mut self.pq).0;
        let y4 = S::as_mut_simd_f64s(&mut self.py).0;
        let mut nan = s.splat_f64s(0.0);
        for col in 0..2 {
            let blk = col * m..(col + 1) * m;
            let y = &mut y4[col * h + nb..col * h + nb + m];
            let ins = x4[blk.clone()].iter().zip(&a4[blk.clone()]);
            for ((q, y), (&x, &al)) in q4[blk].iter_mut().zip(y).zip(ins) {
                *q = s.sub_f64s(s.sub_f64s(s.mul_f64s(al, x), *q), s.mul_f64s(mc1, *y));
                *y = s.sub_f64s(s.mul_f64s(c2x2, x), *y);
                nan = s.add_f64s(nan, s.sub_f64s(x, x));
            }
        }
        s.reduce_sum_f64s(nan).is_finite()
    }

    /// The exteriors' back recurrences outwards from the patch's solved end rows
    /// ([`back_rows`]), each row's update as soon as it is solved; false when a
    /// displacement is not finite.
    #[inline(always)]
    fn exterior_back<S: pulp::Simd>(&mut self, s: S) -> bool {
        match self.sy / lanes::lanes::<S>() {
            4 => self.exterior_back_in(s, Fixed::<4>),
            2 => self.exterior_back_in(s, Fixed::<2>),
            1 => self.exterior_back_in(s, Fixed::<1>),
            n => self.exterior_back_in(s, Dyn(n)),
        }
    }

    /// [`Self::exterior_back`] over rows cut by `rows`.
    #[inline(always)]
    fn exterior_back_in<S: pulp::Simd, R: Rows<S::f64s>>(&mut self, s: S, rows: R) -> bool {
        let (nx, p0, p1) = (self.grid.nx, self.p0, self.p1);
        let sr = self.sy / lanes::lanes::<S>();
        let (c0, c1, c2) = newmark_coefficients(self.dt);
        let k = BackConstants::<S> {
            c: s.splat_f64s(self.c),
            mc1: s.splat_f64s(self.mass * c1),
            c2x2: s.splat_f64s(2.0 * c2),
            alpha_mass: s.splat_f64s(4.0 * self.mass * c0),
            c2x2_damp: s.splat_f64s(2.0 * c2),
        };
        let Some(bk) = rows.rows(S::as_simd_f64s(&self.bk_e).0).next() else {
            return true;
        };
        let cut = (p0 * sr, (p1 - p0) * sr, nx * sr);
        let (ul, patch, ur) = exterior_sides(S::as_mut_simd_f64s(&mut self.u).0, cut);
        let (ql, _, qr) = exterior_sides(S::as_mut_simd_f64s(&mut self.q).0, cut);
        let (yl, _, yr) = exterior_sides(S::as_mut_simd_f64s(&mut self.y).0, cut);
        let e4 = S::as_simd_f64s(&self.inv_e).0;
        let patch: &[S::f64s] = patch;
        let (Some(first), Some(last)) = (rows.rows(patch).next(), rows.rows(patch).next_back())
        else {
            return true;
        };
        // to the left end: rows p0 - 1 down to 0
        let own = ..p0 * sr;
        let xqy = rows
            .rows_mut(ul)
            .zip(rows.rows_mut(ql))
            .zip(rows.rows_mut(yl));
        let de = self.damp[..p0].iter().zip(rows.rows(&e4[own]));
        let left = xqy.zip(de).rev();
        // to the right end: rows p1 up to nx - 1
        let own = p1 * sr..nx * sr;
        let xqy = rows
            .rows_mut(ur)
            .zip(rows.rows_mut(qr))
            .zip(rows.rows_mut(yr));
        let de = self.damp[p1..nx].iter().zip(rows.rows(&e4[own]));
        let right = xqy.zip(de);
        let flat = |(((x, q), y), ae)| ((x, q, y), ae);
        let mut nan = s.splat_f64s(0.0);
        back_rows(
            s,
            (k, bk, rows),
            (first, last),
            left.map(flat),
            right.map(flat),
            &mut nan,
        );
        s.reduce_sum_f64s(nan).is_finite()
    }

    /// Adds a corner's off-diagonal part times row `r` of the iterate `px` (read in the
    /// padded red-black order of one row: its even strips' slots, then its odd strips') onto
    /// the registers `out` of the colour from slot `lo`: the corner is symmetric, so its
    /// column `b` on this colour's slots is row `b`'s, and the product is a sum of those
    /// columns times the row's values, whole registers at a time.
    #[inline(always)]
    fn corner_coupling<S: pulp::Simd>(
        &self,
        simd: S,
        corner: &[f64],
        (px, r): (&[f64], usize),
        lo: usize,
        out: &mut [S::f64s],
    ) {
        let (lanes, np) = (self.lanes, self.p1 - self.p0);
        let width = 2 * lanes;
        let (even, odd) = (r * lanes, (np + r) * lanes);
        let xr = px[even..even + lanes].iter().chain(&px[odd..odd + lanes]);
        for (b, &x) in xr.enumerate() {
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
    /// strips, `g` in `pg`, from the start in `px` (module docs); returns the sweeps taken.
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
    fn solve_patch<S: pulp::Simd>(&mut self, simd: S) -> Result<usize, FdError> {
        match self.lanes / lanes::lanes::<S>() {
            2 => self.solve_patch_in(simd, Fixed::<2>),
            1 => self.solve_patch_in(simd, Fixed::<1>),
            4 => self.solve_patch_in(simd, Fixed::<4>),
            n => self.solve_patch_in(simd, Dyn(n)),
        }
    }

    /// [`Self::solve_patch`] over rows cut by `rows` (one colour's row of a patch row).
    #[inline(always)]
    fn solve_patch_in<S: pulp::Simd, R: Rows<S::f64s>>(
        &mut self,
        simd: S,
        rows: R,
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
        // registers of one colour's row (`lanes` is a multiple of four: whole registers)
        let nb = lanes / lanes::lanes::<S>();
        let m = np * nb;
        let (pg, mut px, mut w) = (
            std::mem::take(&mut self.pg),
            std::mem::take(&mut self.px),
            std::mem::take(&mut self.w),
        );
        let colours: &[(usize, usize)] = if ny > 1 {
            &[(0, lanes - 1), (lanes, 0)]
        } else {
            &[(0, lanes - 1)]
        };
        let zeros = &S::as_simd_f64s(&self.zeros).0[..nb];
        let mut converged = None;
        for sweep in 1..=MAX_SWEEPS {
            let mut change = simd.splat_f64s(0.0);
            let mut size = simd.splat_f64s(0.0);
            for &(lo, shift) in colours {
                let col = lo / lanes;
                // this colour's block (elements, registers) and the other colour's
                let (cb, cr) = (col * np * lanes, col * np * nb);
                let ob = (1 - col) * np * lanes;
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
                    let mut w_rows = rows.rows_mut(w4);
                    let Some(first) = w_rows.next() else {
                        break;
                    };
                    // the first row, then its corner; the rows after it from their previous
                    let ins = g4.iter().zip(l4.iter().zip(q4));
                    for (o, (&g, (&l, &q))) in first.as_mut().iter_mut().zip(ins) {
                        *o = simd.add_f64s(g, simd.mul_f64s(cyk, simd.add_f64s(l, q)));
                    }
                    if !self.g_left.is_empty() {
                        let g = &self.g_left;
                        self.corner_coupling(simd, g, (&px, 0), lo, first.as_mut());
                    }
                    let gl = (rows.rows(g4).skip(1), rows.rows(l4).skip(1));
                    let qc = (rows.rows(q4).skip(1), rows.rows(ci4));
                    let first: &R::Row = first;
                    sweep_forward((simd, rows), cyk, rows.carry(first), w_rows, (gl, qc));
                }
                if !self.g_right.is_empty() {
                    let k = cb + (np - 1) * lanes;
                    let w4 = S::as_mut_simd_f64s(&mut w[k..k + lanes]).0;
                    self.corner_coupling(simd, &self.g_right, (&px, np - 1), lo, w4);
                }
                // Back: x_r = inv_r w_r + c inv_r x_{r+1}, and the size of the change; the
                // last row first.
                let inv4 = &S::as_simd_f64s(&self.inv_t).0[cr..cr + m];
                let w4 = &S::as_simd_f64s(&w).0[cr..cr + m];
                let x4 = &mut S::as_mut_simd_f64s(&mut px).0[cr..cr + m];
                let Some(zeros) = rows.rows(zeros).next() else {
                    break;
                };
                let ins = (
                    rows.rows(inv4).rev(),
                    rows.rows(w4).rev(),
                    rows.rows(ci4).rev(),
                );
                let x = rows.rows_mut(x4).rev();
                sweep_back((simd, rows), zeros, x, ins, (&mut change, &mut size));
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
        (self.pg, self.px, self.w) = (pg, px, w);
        converged.ok_or_else(|| {
            FdError::Solver(format!(
                "split belt: the patch solve did not converge in {MAX_SWEEPS} sweeps (contraction bound {theta:e}); use the block solver"
            ))
        })
    }

    /// Physical displacement of row `i` into `out` (`ny` values).
    pub fn displacement_row(&self, i: usize, out: &mut [f64]) {
        let (ny, sy) = (self.grid.ny, self.sy);
        if self.is_exterior(i) {
            to_phys(&self.phi, &self.u[i * sy..i * sy + ny], out);
        } else {
            let r = (i - self.p0) * ny;
            out.copy_from_slice(&self.up[r..r + ny]);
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
            let r = (i - self.p0) * ny;
            self.up[r..r + ny].iter().sum()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::DynamicsParams;
    use contact_mech::TyreParams;

    /// The step gives the same numbers, bit for bit, in the CPU's vector registers and
    /// without them (`pulp`'s scalar path: every row cut at run time, each recurrence
    /// carrying a reference to the row before instead of its values): the default tyre with
    /// its sponges on a 1 mm grid, a contact set and load changing every step, for belts whose
    /// rows are one, two, four and six registers wide with AVX2, and patches at either belt
    /// end and of one row. On a CPU without AVX2 both runs are scalar.
    #[test]
    fn vector_and_scalar_steps_are_the_same_numbers() {
        let tyre = TyreParams::default();
        let params = DynamicsParams::default();
        for (ny, (p0, p1)) in [
            (14usize, (200usize, 260usize)),
            (5, (200, 260)),
            (24, (200, 260)),
            (2, (0, 40)),
            (14, (420, 481)),
            (9, (230, 231)),
        ] {
            let nx = 481;
            let x: Vec<f64> = (0..nx).map(|i| (i as f64 - 240.0) * 1e-3).collect();
            let phys = BeltPhysics::of(&tyre, &params, &x);
            let grid = BeltGrid {
                nx,
                ny,
                dx: 1e-3,
                dy: tyre.strip_width,
            };
            let np = (p1 - p0) * ny;
            let kd = vec![0.0; grid.len()];
            let dt = 1e-3 / 13.9;
            let mut vector = SplitBelt::new(grid, &phys, dt, &kd, (p0, p1)).unwrap();
            let mut scalar = vector.clone();
            scalar.arch = pulp::Arch::Scalar;
            // a load and contact set that change every step (a fixed hash of cell and step)
            let mut f = vec![0.0; np];
            let mut k = vec![0.0; np];
            for step in 0..40usize {
                for (cell, (f, k)) in f.iter_mut().zip(&mut k).enumerate() {
                    let h = (cell * 2_654_435_761 + step * 40_503) % 1000;
                    let on = h < 400;
                    *f = if on { 1e3 * h as f64 } else { 0.0 };
                    *k = if on { 3e9 } else { 0.0 };
                }
                vector.step(&f, Some(&k)).unwrap();
                scalar.step(&f, Some(&k)).unwrap();
                let (a, b) = (vector.displacement(), scalar.displacement());
                assert!(a.iter().any(|&v| v != 0.0));
                let same = a.iter().zip(&b).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "ny = {ny}, patch {p0}..{p1}, step {step}");
            }
            assert_eq!(vector.sweeps(), scalar.sweeps());
        }
    }
}
