//! Element-wise row kernels in the CPU's vector registers.
//!
//! The belt's rows are short (one value per strip or mode, 14 on the default grid): too
//! short for the compiler's loop vectoriser, which either leaves them scalar or vectorises
//! across rows with shuffles. [`map`] runs one [`Kernel`] over rows explicitly in `pulp`'s
//! registers (four `f64` with AVX2), the tail by a partial load and store. Kernels are
//! trait methods, not closures, so that they are always inlined into the code compiled for
//! the vector extensions. Every operation is a plain IEEE add, multiply or max per lane in
//! the order written, so the results do not depend on the vector width.

use pulp::Simd;

/// A per-register operation of [`map`]: the new outputs from `I` inputs and the `O`
/// outputs' old values.
pub(crate) trait Kernel<S: Simd, const I: usize, const O: usize> {
    fn apply(&mut self, simd: S, ins: [S::f64s; I], outs: [S::f64s; O]) -> [S::f64s; O];
}

/// The largest lane of `a`.
#[inline(always)]
pub(crate) fn max_lane<S: Simd>(simd: S, a: S::f64s) -> f64 {
    simd.reduce_max_f64s(a)
}
