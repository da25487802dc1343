//! The whole chain on a 1 m profile at 0.1 mm (10^4 samples): decomposition, contact
//! curve, operating point and both fits. Run: `cargo bench -p contact-mech --bench chain`.

use contact_mech::{Eq13Fit, Eq15Fit, TyreParams, contact_curve};
use criterion::{Criterion, criterion_group, criterion_main};
use envelope::{EnvelopeParams, decompose};
use profile_core::Profile;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn profile() -> Profile {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut v: f64 = 0.0;
    let z = (0..10_000)
        .map(|_| {
            v = 0.9 * v + rng.random_range(-1e-3..1e-3);
            v
        })
        .collect();
    Profile::new(1e-4, z).unwrap()
}

fn bench(c: &mut Criterion) {
    let p = profile();
    let env = EnvelopeParams::default();
    let tyre = TyreParams::default();
    c.bench_function("chain_1m_0.1mm", |b| {
        b.iter(|| {
            let d = decompose(black_box(&p), &env).unwrap();
            let curve = contact_curve(&d.levels, &tyre).unwrap();
            let w = curve.max_pressure().min(2e5);
            let op = curve.operating_point(w).unwrap();
            let f13 = Eq13Fit::fit(&curve, None).unwrap();
            let f15 = Eq15Fit::fit(&curve, None, None).unwrap();
            black_box((op, f13, f15))
        })
    });
    let d = decompose(&p, &env).unwrap();
    c.bench_function("curve_and_fits_only", |b| {
        b.iter(|| {
            let curve = contact_curve(black_box(&d.levels), &tyre).unwrap();
            let f13 = Eq13Fit::fit(&curve, None).unwrap();
            let f15 = Eq15Fit::fit(&curve, None, None).unwrap();
            black_box((f13, f15))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
