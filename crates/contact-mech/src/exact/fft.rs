//! Convolution of a grid with a real, even kernel by real-to-complex FFTs.
//!
//! Rows are transformed real-to-complex along `x` (`nx / 2 + 1` coefficients each), the
//! spectrum is transposed so that every `x` frequency is a contiguous column, and the
//! columns are transformed along `y`. The kernel is held in that transposed layout, so a
//! convolution is: rows forward, transpose, per column forward / multiply / inverse,
//! transpose back, rows inverse. Every row and every column is an independent task; with
//! rayon they run in parallel and give the same bits as the serial loop.

use std::sync::Arc;

use profile_core::Parallelism;
use rayon::prelude::*;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

/// Columns (or rows) moved together by the blocked transposes.
const BLOCK: usize = 8;

/// Runs `f(state, index, chunk)` on consecutive chunks of `data`, in parallel with rayon or
/// in order; `init` makes the per-task scratch state.
pub(crate) fn for_each_chunk<T, S>(
    par: Parallelism,
    data: &mut [T],
    chunk: usize,
    init: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, &mut [T]) + Sync + Send,
) where
    T: Send,
{
    if par.is_rayon() {
        data.par_chunks_mut(chunk)
            .enumerate()
            .for_each_init(&init, |s, (i, c)| f(s, i, c));
    } else {
        let mut s = init();
        for (i, c) in data.chunks_mut(chunk).enumerate() {
            f(&mut s, i, c);
        }
    }
}

/// Sums `K` per-row quantities: each row's partial sums are computed alone (in parallel or
/// not) and then added in row order, so the result does not depend on the thread count.
pub(crate) fn row_sums<const K: usize>(
    par: Parallelism,
    rows: usize,
    f: impl Fn(usize) -> [f64; K] + Sync + Send,
) -> [f64; K] {
    let partial: Vec<[f64; K]> = par.map_range(rows, f);
    let mut total = [0.0; K];
    for p in &partial {
        for k in 0..K {
            total[k] += p[k];
        }
    }
    total
}

/// Convolution on a transform grid of `nx` by `ny` cells with a domain of `dom_nx` by
/// `dom_ny` cells in its corner (the rest is zero padding; equal sizes for a periodic grid).
pub(crate) struct Convolver {
    nx: usize,
    ny: usize,
    nh: usize,
    dom_nx: usize,
    dom_ny: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    col_fwd: Arc<dyn Fft<f64>>,
    col_inv: Arc<dyn Fft<f64>>,
    /// Kernel spectrum, column-major (`[kx * ny + ky]`), divided by `nx * ny`.
    kernel: Vec<f64>,
    rows: Vec<Complex<f64>>,
    cols: Vec<Complex<f64>>,
    par: Parallelism,
}

impl Convolver {
    /// Plans the transforms; the kernel is set by [`Convolver::set_kernel_spectrum`] or
    /// [`Convolver::set_kernel_real`].
    pub(crate) fn new(
        nx: usize,
        ny: usize,
        dom_nx: usize,
        dom_ny: usize,
        par: Parallelism,
    ) -> Self {
        let mut real = RealFftPlanner::<f64>::new();
        let mut complex = FftPlanner::<f64>::new();
        let nh = nx / 2 + 1;
        Self {
            nx,
            ny,
            nh,
            dom_nx,
            dom_ny,
            r2c: real.plan_fft_forward(nx),
            c2r: real.plan_fft_inverse(nx),
            col_fwd: complex.plan_fft_forward(ny),
            col_inv: complex.plan_fft_inverse(ny),
            kernel: vec![0.0; nh * ny],
            rows: vec![Complex::new(0.0, 0.0); nh * ny],
            cols: vec![Complex::new(0.0, 0.0); nh * ny],
            par,
        }
    }

    /// Transform grid `(nx, ny)`.
    pub(crate) fn grid(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Sets the kernel from its spectrum `k(kx, ky)` (`kx` in `0..=nx/2`, `ky` in `0..ny`,
    /// unwrapped by the caller); the normalisation of the inverse FFT is added here.
    pub(crate) fn set_kernel_spectrum(&mut self, k: impl Fn(usize, usize) -> f64 + Sync) {
        let scale = 1.0 / (self.nx as f64 * self.ny as f64);
        let ny = self.ny;
        for_each_chunk(
            self.par,
            &mut self.kernel,
            ny,
            || (),
            |_, kx, col| {
                for (ky, v) in col.iter_mut().enumerate() {
                    *v = k(kx, ky) * scale;
                }
            },
        );
    }

    /// Sets the kernel from its values on the whole transform grid (row-major, `ny` rows of
    /// `nx`); the kernel must be even (`g(-x, -y) = g(x, y)` on the periodic grid), so its
    /// spectrum is real.
    pub(crate) fn set_kernel_real(&mut self, g: &[f64]) {
        debug_assert_eq!(g.len(), self.nx * self.ny);
        self.forward(g, self.nx, self.ny);
        let scale = 1.0 / (self.nx as f64 * self.ny as f64);
        for (k, c) in self.kernel.iter_mut().zip(&self.cols) {
            *k = c.re * scale;
        }
    }

    /// Forward 2-D transform of the `src_ny` rows of `src_nx` values in `src` (zero beyond),
    /// into the column-major spectrum `self.cols`.
    fn forward(&mut self, src: &[f64], src_nx: usize, src_ny: usize) {
        let (nx, nh, ny) = (self.nx, self.nh, self.ny);
        let r2c = &self.r2c;
        for_each_chunk(
            self.par,
            &mut self.rows,
            nh,
            || (vec![0.0; nx], r2c.make_scratch_vec()),
            |(buf, scratch), j, out| {
                if j >= src_ny {
                    out.fill(Complex::new(0.0, 0.0));
                    return;
                }
                buf[..src_nx].copy_from_slice(&src[j * src_nx..(j + 1) * src_nx]);
                buf[src_nx..].fill(0.0);
                r2c.process_with_scratch(buf, out, scratch)
                    .expect("buffer lengths come from the plan");
            },
        );
        let rows = &self.rows;
        for_each_chunk(
            self.par,
            &mut self.cols,
            BLOCK * ny,
            || (),
            |_, b, block| {
                let kx0 = b * BLOCK;
                let width = block.len() / ny;
                for ky in 0..ny {
                    let row = &rows[ky * nh + kx0..ky * nh + kx0 + width];
                    for (c, v) in row.iter().enumerate() {
                        block[c * ny + ky] = *v;
                    }
                }
            },
        );
        let fwd = &self.col_fwd;
        for_each_chunk(
            self.par,
            &mut self.cols,
            ny,
            || vec![Complex::new(0.0, 0.0); fwd.get_inplace_scratch_len()],
            |scratch, _, col| fwd.process_with_scratch(col, scratch),
        );
    }

    /// `out = g * src` on the domain: `src` and `out` hold `dom_ny` rows of `dom_nx`.
    pub(crate) fn apply(&mut self, src: &[f64], out: &mut [f64]) {
        let (nx, nh, ny) = (self.nx, self.nh, self.ny);
        let (dom_nx, dom_ny) = (self.dom_nx, self.dom_ny);
        debug_assert_eq!(src.len(), dom_nx * dom_ny);
        debug_assert_eq!(out.len(), dom_nx * dom_ny);
        let (r2c, c2r) = (&self.r2c, &self.c2r);
        let (fwd, inv) = (&self.col_fwd, &self.col_inv);
        // Rows forward.
        for_each_chunk(
            self.par,
            &mut self.rows[..nh * dom_ny],
            nh,
            || (vec![0.0; nx], r2c.make_scratch_vec()),
            |(buf, scratch), j, row_out| {
                buf[..dom_nx].copy_from_slice(&src[j * dom_nx..(j + 1) * dom_nx]);
                buf[dom_nx..].fill(0.0);
                r2c.process_with_scratch(buf, row_out, scratch)
                    .expect("buffer lengths come from the plan");
            },
        );
        // Transpose (the padding rows are zero) and transform the columns.
        let rows = &self.rows;
        let kernel = &self.kernel;
        for_each_chunk(
            self.par,
            &mut self.cols,
            BLOCK * ny,
            || vec![Complex::new(0.0, 0.0); fwd.get_inplace_scratch_len()],
            |scratch, b, block| {
                let kx0 = b * BLOCK;
                let width = block.len() / ny;
                for ky in 0..dom_ny {
                    let row = &rows[ky * nh + kx0..ky * nh + kx0 + width];
                    for (c, v) in row.iter().enumerate() {
                        block[c * ny + ky] = *v;
                    }
                }
                for c in 0..width {
                    let col = &mut block[c * ny..(c + 1) * ny];
                    col[dom_ny..].fill(Complex::new(0.0, 0.0));
                    fwd.process_with_scratch(col, scratch);
                    let k = &kernel[(kx0 + c) * ny..(kx0 + c + 1) * ny];
                    for (v, g) in col.iter_mut().zip(k) {
                        *v *= *g;
                    }
                    inv.process_with_scratch(col, scratch);
                }
            },
        );
        // Transpose the domain rows back and transform them to real values.
        let cols = &self.cols;
        let even = nx % 2 == 0;
        for_each_chunk(
            self.par,
            out,
            BLOCK * dom_nx,
            || {
                (
                    vec![Complex::new(0.0, 0.0); BLOCK * nh],
                    vec![0.0; nx],
                    c2r.make_scratch_vec(),
                )
            },
            |(spec, buf, scratch), b, block| {
                let j0 = b * BLOCK;
                let height = block.len() / dom_nx;
                for kx in 0..nh {
                    let col = &cols[kx * ny + j0..kx * ny + j0 + height];
                    for (r, v) in col.iter().enumerate() {
                        spec[r * nh + kx] = *v;
                    }
                }
                for r in 0..height {
                    let row = &mut spec[r * nh..(r + 1) * nh];
                    // The spectrum of a real row has real coefficients at zero and (even
                    // length) Nyquist frequency; drop the round-off in their imaginary parts.
                    row[0].im = 0.0;
                    if even {
                        row[nh - 1].im = 0.0;
                    }
                    c2r.process_with_scratch(row, buf, scratch)
                        .expect("buffer lengths come from the plan");
                    block[r * dom_nx..(r + 1) * dom_nx].copy_from_slice(&buf[..dom_nx]);
                }
            },
        );
    }
}
