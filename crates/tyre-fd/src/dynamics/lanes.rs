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

/// `outs = kernel(ins, outs)` register by register over slices of one length (the tail's
/// missing lanes read as zero and are not stored).
#[inline(always)]
pub(crate) fn map<S: Simd, const I: usize, const O: usize>(
    simd: S,
    outs: [&mut [f64]; O],
    ins: [&[f64]; I],
    kernel: &mut impl Kernel<S, I, O>,
) {
    let n = outs[0].len();
    let mut heads: [&[S::f64s]; I] = [&[]; I];
    let mut tails: [&[f64]; I] = [&[]; I];
    for i in 0..I {
        (heads[i], tails[i]) = S::as_simd_f64s(&ins[i][..n]);
    }
    let zero = simd.splat_f64s(0.0);
    let mut outs_split = outs;
    let mut m = usize::MAX;
    let mut tail = false;
    // each output split into registers and a tail, in place
    let mut oh: [&mut [S::f64s]; O] = [(); O].map(|_| <&mut [S::f64s]>::default());
    let mut ot: [&mut [f64]; O] = [(); O].map(|_| <&mut [f64]>::default());
    for (o, s) in outs_split.iter_mut().enumerate() {
        let s = std::mem::take(s);
        let (h, t) = S::as_mut_simd_f64s(&mut s[..n]);
        m = h.len();
        tail = !t.is_empty();
        (oh[o], ot[o]) = (h, t);
    }
    // one call of the kernel per register, the tail as the last one
    for q in 0..m + tail as usize {
        let mut x = [zero; I];
        for i in 0..I {
            x[i] = match heads[i].get(q) {
                Some(&v) => v,
                None => simd.partial_load_f64s(tails[i]),
            };
        }
        let mut y = [zero; O];
        for o in 0..O {
            y[o] = match oh[o].get(q) {
                Some(&v) => v,
                None => simd.partial_load_f64s(ot[o]),
            };
        }
        let r = kernel.apply(simd, x, y);
        for o in 0..O {
            match oh[o].get_mut(q) {
                Some(v) => *v = r[o],
                None => simd.partial_store_f64s(ot[o], r[o]),
            }
        }
    }
}

/// The largest lane of `a`.
#[inline(always)]
pub(crate) fn max_lane<S: Simd>(simd: S, a: S::f64s) -> f64 {
    simd.reduce_max_f64s(a)
}
