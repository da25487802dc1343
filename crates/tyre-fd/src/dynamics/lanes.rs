//! The split and the modal belt's steps in the CPU's vector registers: per-register
//! kernels of the modal belt, and the cutting of both belts' arrays into rows of registers
//! ([`Rows`]).
//!
//! The belt's rows are short (one value per strip or mode, 14 on the default grid): too
//! short for the compiler's loop vectoriser, which either leaves them scalar or vectorises
//! across rows with shuffles. The split belt therefore holds its rows in whole registers
//! (padded to a multiple of four slots) and writes its loops over `pulp`'s registers
//! (four `f64` with AVX2). A [`Kernel`] is a trait method, not a closure: a closure is
//! compiled as a function of its own, without the vector extensions of the code it is
//! called from, where a trait method marked `#[inline(always)]` is always inlined into it.
//! Every operation is a plain IEEE add, multiply or max per lane in the order written, so
//! the results do not depend on the vector width.

use pulp::Simd;
use pulp::bytemuck::Pod;

use crate::error::FdError;

/// The `f64` lanes of one of `S`'s registers.
#[inline(always)]
pub(crate) fn lanes<S: Simd>() -> usize {
    std::mem::size_of::<S::f64s>() / std::mem::size_of::<f64>()
}

/// `Ok` when the step left every displacement finite (`finite`), else the first that is not,
/// by its index in the unpadded `ny` cells a row (`u` holds rows of `sy` slots).
pub(crate) fn finite_displacement(
    finite: bool,
    u: &[f64],
    (sy, ny): (usize, usize),
) -> Result<(), FdError> {
    match (!finite)
        .then(|| u.iter().position(|v| !v.is_finite()))
        .flatten()
    {
        Some(k) => Err(FdError::NonFinite {
            what: "belt displacement",
            index: k / sy * ny + k % sy,
        }),
        None => Ok(()),
    }
}

/// A per-register operation: the new values of `O` outputs from `I` inputs and the
/// outputs' old values.
pub(crate) trait Kernel<S: Simd, const I: usize, const O: usize> {
    fn apply(&mut self, simd: S, ins: [S::f64s; I], outs: [S::f64s; O]) -> [S::f64s; O];
}

/// The largest lane of `a`.
#[inline(always)]
pub(crate) fn max_lane<S: Simd>(simd: S, a: S::f64s) -> f64 {
    simd.reduce_max_f64s(a)
}

/// A register of the back recurrence of a tridiagonal LDL^T solve along x,
/// `x = (o + c x_next) / d` (from the inverted pivot `iv`), and Newmark's update of its
/// displacement, velocity and acceleration (`cs` = 4/dt^2, 4/dt, 2/dt); `x - x` summed into
/// `nan` (NaN from then on when a displacement is not finite).
pub(crate) struct BackNewmark<S: pulp::Simd> {
    pub(crate) c: S::f64s,
    pub(crate) cs: [S::f64s; 3],
    pub(crate) nan: S::f64s,
}

impl<S: pulp::Simd> Kernel<S, 2, 4> for BackNewmark<S> {
    #[inline(always)]
    fn apply(&mut self, s: S, [x, iv]: [S::f64s; 2], [o, u, v, a]: [S::f64s; 4]) -> [S::f64s; 4] {
        let [c0, c1, c2] = self.cs;
        let x = s.mul_f64s(s.add_f64s(o, s.mul_f64s(self.c, x)), iv);
        let du = s.sub_f64s(x, u);
        let an = s.sub_f64s(s.sub_f64s(s.mul_f64s(c0, du), s.mul_f64s(c1, v)), a);
        let vn = s.sub_f64s(s.mul_f64s(c2, du), v);
        self.nan = s.add_f64s(self.nan, s.sub_f64s(x, x));
        [x, x, vn, an]
    }
}

/// The right-hand side of one register of a row,
/// `M (c0 u + c1 v + a) + d y - beta c_x (y_{i-1} + y_{i+1})` with `y = c2 u + v`
/// (`k = [M c0, M c1, M, beta c_x, c2]`, `d` the row's damping and contact diagonal), from the row's `u`, `v`,
/// `a` and its neighbours' `u`, `v`.
#[inline(always)]
pub(crate) fn rhs_register<S: pulp::Simd>(
    s: S,
    k: [S::f64s; 5],
    [u, v, a, d]: [S::f64s; 4],
    [lu, lv, ru, rv]: [S::f64s; 4],
) -> S::f64s {
    let [mc0, mc1, mass, bcx, c2] = k;
    let y = s.add_f64s(s.mul_f64s(c2, u), v);
    let left = s.add_f64s(s.mul_f64s(c2, lu), lv);
    let right = s.add_f64s(s.mul_f64s(c2, ru), rv);
    let x = s.add_f64s(
        s.add_f64s(s.mul_f64s(mc0, u), s.mul_f64s(mc1, v)),
        s.mul_f64s(mass, a),
    );
    s.sub_f64s(
        s.add_f64s(x, s.mul_f64s(d, y)),
        s.mul_f64s(bcx, s.add_f64s(left, right)),
    )
}

/// How a step's arrays are cut into rows of registers: rows whose length is known at compile
/// time ([`Fixed`]: the loops over a row are unrolled, no index is checked) or only at run
/// time ([`Dyn`]).
pub(crate) trait Rows<T: 'static>: Copy + 'static {
    type Row: ?Sized + AsRef<[T]> + AsMut<[T]> + 'static;
    /// A row's values as a recurrence carries them to the next row: a copy where the row's
    /// length is known at compile time (held in registers, so that the next row does not
    /// wait on its store being forwarded to the load), else the row itself.
    type Carry<'a>: AsRef<[T]> + Copy;
    /// The carry of `row`.
    fn carry(self, row: &Self::Row) -> Self::Carry<'_>;
    /// `v` cut into whole rows.
    fn rows(
        self,
        v: &[T],
    ) -> impl DoubleEndedIterator<Item = &Self::Row> + ExactSizeIterator + Clone;
    /// `v` cut into whole rows, mutable.
    fn rows_mut(
        self,
        v: &mut [T],
    ) -> impl DoubleEndedIterator<Item = &mut Self::Row> + ExactSizeIterator;
}

/// Rows of `N` registers.
#[derive(Clone, Copy)]
pub(crate) struct Fixed<const N: usize>;

impl<T: Pod, const N: usize> Rows<T> for Fixed<N>
where
    [T; N]: Pod,
{
    type Row = [T; N];
    type Carry<'a> = [T; N];
    #[inline(always)]
    fn carry(self, row: &[T; N]) -> [T; N] {
        *row
    }
    #[inline(always)]
    fn rows(self, v: &[T]) -> impl DoubleEndedIterator<Item = &[T; N]> + ExactSizeIterator + Clone {
        // (the arrays' lengths are whole rows: the cast does not fail)
        pulp::bytemuck::try_cast_slice(v).unwrap_or(&[]).iter()
    }
    #[inline(always)]
    fn rows_mut(
        self,
        v: &mut [T],
    ) -> impl DoubleEndedIterator<Item = &mut [T; N]> + ExactSizeIterator {
        pulp::bytemuck::try_cast_slice_mut(v)
            .unwrap_or(&mut [])
            .iter_mut()
    }
}

/// Rows of a length known at run time.
#[derive(Clone, Copy)]
pub(crate) struct Dyn(pub(crate) usize);

impl<T: 'static> Rows<T> for Dyn {
    type Row = [T];
    type Carry<'a> = &'a [T];
    #[inline(always)]
    fn carry(self, row: &[T]) -> &[T] {
        row
    }
    #[inline(always)]
    fn rows(self, v: &[T]) -> impl DoubleEndedIterator<Item = &[T]> + ExactSizeIterator + Clone {
        v.chunks_exact(self.0)
    }
    #[inline(always)]
    fn rows_mut(
        self,
        v: &mut [T],
    ) -> impl DoubleEndedIterator<Item = &mut [T]> + ExactSizeIterator {
        v.chunks_exact_mut(self.0)
    }
}
