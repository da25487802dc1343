//! The exact contact solver on a seeded 512 x 512 particulate surface at 0.2 mm (102.4 mm
//! square): one load (2e5 Pa, from a uniform start) and the 7-pressure curve 1e4..2e6 Pa
//! (warm-started). Run: `cargo bench -p contact-mech --bench exact_contact`.

use contact_mech::exact::{ExactParams, ExactSolver};
use criterion::{Criterion, criterion_group, criterion_main};
use profile_core::Parallelism;
use profile_core::synth::{ParticulateParams, particulate_surface};
use std::hint::black_box;

const PRESSURES: [f64; 7] = [1e4, 3e4, 1e5, 2e5, 5e5, 1e6, 2e6];

fn surface() -> profile_core::Surface {
    particulate_surface(&ParticulateParams {
        length: 512.0 * 0.2e-3,
        width: 512.0 * 0.2e-3,
        dx: 0.2e-3,
        dy: 0.2e-3,
        seed: 2024,
        ..ParticulateParams::default()
    })
    .expect("valid parameters")
}

fn bench(c: &mut Criterion) {
    let s = surface();
    let mut group = c.benchmark_group("exact_contact_512x512_0.2mm");
    group.sample_size(10);
    for (name, parallel) in [
        ("rayon", Parallelism::Rayon),
        ("serial", Parallelism::Serial),
    ] {
        let params = ExactParams {
            parallel,
            ..ExactParams::default()
        };
        let mut solver = ExactSolver::new(&s, params).expect("valid grid");
        group.bench_function(format!("one_load_2e5_{name}"), |b| {
            b.iter(|| black_box(solver.solve(black_box(2e5)).expect("converges")))
        });
        group.bench_function(format!("curve_7_pressures_{name}"), |b| {
            b.iter(|| black_box(solver.curve(black_box(&PRESSURES)).expect("converges")))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
