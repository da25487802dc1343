//! CPU time (not wall time) of the decomposition against its floors, for a loaded machine
//! where criterion's wall times scatter: the bench's profile and parameters (12 levels at
//! 0.1 mm), the thread's user + system time from `/proc/thread-self/stat` (Linux, 10 ms
//! ticks, so many calls) summed over the calls, page faults included.
//!
//! `cargo run --profile bench -p envelope --example cpu_time -- SAMPLES CALLS`
//! (default 10^7 samples, 10 calls).

use envelope::{decompose, decompose_owned};
use std::hint::black_box;

#[path = "../benches/common/mod.rs"]
mod common;
use common::{params, profile, vector_max};

/// User + system CPU seconds of this thread.
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/stat").expect("Linux /proc");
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
    let mut t = [0.0f64; 4];
    let mut x = 0usize;
    for _ in 0..reps {
        let c = cpu();
        x += decompose(black_box(&p), &params).unwrap().levels.len();
        t[0] += cpu() - c;
        let c = cpu();
        let q = black_box(p.clone());
        x += decompose_owned(q, &params).unwrap().levels.len();
        t[1] += cpu() - c;
        let c = cpu();
        x += black_box(p.clone()).z.len();
        t[2] += cpu() - c;
        let c = cpu();
        for _ in 0..10 {
            x += vector_max(black_box(&p.z)) as usize;
        }
        t[3] += (cpu() - c) / 10.0;
    }
    let ms = |v: f64| v * 1e3 / reps as f64;
    // decompose_owned's figure is that of a clone and the call, less that of a clone alone
    println!(
        "{n} samples, CPU ms a call: decompose {:.1}, decompose_owned {:.1}, copy {:.1}, vector_max {:.2}; decompose / vector_max {:.1}, decompose_owned / vector_max {:.1} (check {x})",
        ms(t[0]),
        ms(t[1] - t[2]),
        ms(t[2]),
        ms(t[3]),
        t[0] / t[3],
        (t[1] - t[2]) / t[3]
    );
}
