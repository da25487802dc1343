//! CPU time and wall time of the decomposition against its floors, for a loaded machine
//! where criterion's wall times scatter: the bench's profile and parameters (12 levels at
//! 0.1 mm). CPU time is the process's user + system time from `/proc/self/stat` (Linux,
//! 10 ms ticks, so many calls; every thread's, since a profile of more than 2^20 samples is
//! walked in parallel), summed over the calls, page faults included; wall time beside it.
//!
//! `cargo run --profile bench -p envelope --example cpu_time -- SAMPLES CALLS`
//! (default 10^7 samples, 10 calls).

use envelope::{decompose, decompose_owned};
use std::hint::black_box;
use std::time::Instant;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{params, profile, vector_max, vector_max_parallel};

/// User + system CPU seconds of this process.
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").expect("Linux /proc");
    let f: Vec<&str> = s.rsplit(')').next().unwrap().split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
}

fn main() {
    let arg = |i: usize, default: usize| {
        std::env::args()
            .nth(i)
            .map(|s| s.parse().expect("a whole number"))
            .unwrap_or(default)
    };
    let (n, reps) = (arg(1, 10_000_000), arg(2, 10));
    let p = profile(n);
    let params = params();
    // CPU and wall seconds of: decompose, a clone and decompose_owned, a clone, vector_max,
    // vector_max_parallel
    let mut t = [[0.0f64; 2]; 5];
    let mut x = 0usize;
    let mut time = |i: usize, t: &mut [[f64; 2]; 5], f: &mut dyn FnMut() -> usize| {
        let (c, w) = (cpu(), Instant::now());
        x += f();
        t[i][0] += cpu() - c;
        t[i][1] += w.elapsed().as_secs_f64();
    };
    for _ in 0..reps {
        time(0, &mut t, &mut || {
            decompose(black_box(&p), &params).unwrap().levels.len()
        });
        time(1, &mut t, &mut || {
            let q = black_box(p.clone());
            decompose_owned(q, &params).unwrap().levels.len()
        });
        time(2, &mut t, &mut || black_box(p.clone()).z.len());
        time(3, &mut t, &mut || {
            (0..10)
                .map(|_| vector_max(black_box(&p.z)) as usize)
                .sum::<usize>()
                / 10
        });
        time(4, &mut t, &mut || {
            (0..10)
                .map(|_| vector_max_parallel(black_box(&p.z)) as usize)
                .sum::<usize>()
                / 10
        });
    }
    // the maxima ran ten times a call
    for v in t[3..].iter_mut().flatten() {
        *v /= 10.0;
    }
    let ms = |v: f64| v * 1e3 / reps as f64;
    // decompose_owned's figure is that of a clone and the call, less that of a clone alone
    for (what, j) in [("CPU", 0), ("wall", 1)] {
        let owned = t[1][j] - t[2][j];
        println!(
            "{n} samples, {what} ms a call: decompose {:.1}, decompose_owned {:.1}, copy {:.1}, vector_max {:.2}, vector_max_parallel {:.2}; decompose / vector_max {:.1}, decompose_owned / vector_max {:.1}, decompose_owned / vector_max_parallel {:.1}",
            ms(t[0][j]),
            ms(owned),
            ms(t[2][j]),
            ms(t[3][j]),
            ms(t[4][j]),
            t[0][j] / t[3][j],
            owned / t[3][j],
            owned / t[4][j]
        );
    }
    println!("(check {x})");
}
