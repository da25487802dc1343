//! Per-register kernels of the split belt's step, in the CPU's vector registers.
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
