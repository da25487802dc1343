//! Strip profiles across a tyre width on the embedded default surface (4000 x 600 cells):
//! 14 triple / full strips of 10 mm across 0.14 m, rayon against serial, and the generation
//! of the default surface itself.
//!
//! Run: `cargo bench -p profile-core --bench strips`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use profile_core::Parallelism;
use profile_core::strip::{StripVariant, strips_across};
use profile_core::synth::{ParticulateParams, default_surface, particulate_surface};

fn bench(c: &mut Criterion) {
    let s = default_surface();
    let mut g = c.benchmark_group("strips_4000x600_b0.14_D0.01");
    for v in [StripVariant::Triple, StripVariant::Full] {
        g.bench_function(format!("{v}_parallel"), |b| {
            b.iter(|| strips_across(black_box(&s), 0.14, 0.01, v, Parallelism::Rayon).unwrap())
        });
        g.bench_function(format!("{v}_serial"), |b| {
            b.iter(|| strips_across(black_box(&s), 0.14, 0.01, v, Parallelism::Serial).unwrap())
        });
    }
    g.finish();
    let mut g = c.benchmark_group("particulate_default_4000x600");
    g.sample_size(10);
    g.bench_function("generate", |b| {
        b.iter(|| particulate_surface(black_box(&ParticulateParams::default())).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
