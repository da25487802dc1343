//! Element-wise row kernels in groups of four lanes.
//!
//! The belt's rows are short (one value per strip or mode, 14 on the default grid), too
//! short for the compiler's loop vectoriser, whose unrolled body covers 16 values. These
//! helpers split each row into arrays of four (one AVX2 register of `f64`) and a scalar
//! tail and apply the same per-element operation to both, so the array part is vectorised
//! by the compiler's straight-line (SLP) vectoriser inside `pulp`'s runtime dispatch. The
//! operations and their order per element are those of the scalar loop: the results do not
//! depend on the vector width.

use pulp::{as_arrays, as_arrays_mut};

/// `f(o[k], a[k], b[k])` for every `k` (the slices of one length).
#[inline(always)]
pub(crate) fn zip2(o: &mut [f64], a: &[f64], b: &[f64], mut f: impl FnMut(&mut f64, f64, f64)) {
    let (o4, o1) = as_arrays_mut::<4, f64>(o);
    let (a4, a1) = as_arrays::<4, f64>(a);
    let (b4, b1) = as_arrays::<4, f64>(b);
    for ((o, a), b) in o4.iter_mut().zip(a4).zip(b4) {
        for t in 0..4 {
            f(&mut o[t], a[t], b[t]);
        }
    }
    for ((o, &a), &b) in o1.iter_mut().zip(a1).zip(b1) {
        f(o, a, b);
    }
}

/// Newmark's update of one row fused with the solve that gives its new displacement:
/// `x = solve(o[k], a_k, b_k)` from the row's right-hand side `o` and two inputs, stored in
/// `o`, then the update of displacement `u`, velocity `v` and acceleration `acc` to it
/// (`cs` = 4/dt^2, 4/dt, 2/dt), and `x - x` added to `nan` (NaN from then on when a new
/// displacement is not finite).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(crate) fn solve_newmark(
    o: &mut [f64],
    (a, b): (&[f64], &[f64]),
    (u, v, acc): (&mut [f64], &mut [f64], &mut [f64]),
    cs: (f64, f64, f64),
    nan: &mut [f64; 4],
    solve: impl Fn(f64, f64, f64) -> f64,
) {
    let (c0, c1, c2) = cs;
    let one =
        |o: &mut f64, a: f64, b: f64, u: &mut f64, v: &mut f64, acc: &mut f64, s: &mut f64| {
            let x = solve(*o, a, b);
            *o = x;
            let du = x - *u;
            let an = c0 * du - c1 * *v - *acc;
            *v = c2 * du - *v;
            *acc = an;
            *u = x;
            *s += x - x;
        };
    let (o4, o1) = as_arrays_mut::<4, f64>(o);
    let (a4, a1) = as_arrays::<4, f64>(a);
    let (b4, b1) = as_arrays::<4, f64>(b);
    let (u4, u1) = as_arrays_mut::<4, f64>(u);
    let (v4, v1) = as_arrays_mut::<4, f64>(v);
    let (w4, w1) = as_arrays_mut::<4, f64>(acc);
    for (((((o, a), b), u), v), w) in o4
        .iter_mut()
        .zip(a4)
        .zip(b4)
        .zip(u4.iter_mut())
        .zip(v4.iter_mut())
        .zip(w4.iter_mut())
    {
        for t in 0..4 {
            one(
                &mut o[t],
                a[t],
                b[t],
                &mut u[t],
                &mut v[t],
                &mut w[t],
                &mut nan[t],
            );
        }
    }
    for (t, (((((o, &a), &b), u), v), w)) in o1
        .iter_mut()
        .zip(a1)
        .zip(b1)
        .zip(u1.iter_mut())
        .zip(v1.iter_mut())
        .zip(w1.iter_mut())
        .enumerate()
    {
        one(o, a, b, u, v, w, &mut nan[t]);
    }
}
